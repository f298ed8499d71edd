"""The bench of one robot size: its devices (tracker, T_s sensor, linear guide, T_l source), the
tension loop on the guide, the tracker calibration and the guide's safe position.

Built from a configuration by :mod:`bendmap.hardware.lab` (real) or
:mod:`bendmap.hardware.build` / :mod:`bendmap.hardware.sim_bench` (simulated); driven by the
experiment runner (:mod:`bendmap.hardware.runner`) and as a robot by
:mod:`bendmap.hardware.bench_robot`.
"""

from __future__ import annotations

from dataclasses import dataclass

from bendmap.errors import DataError
from bendmap.hardware.angle_calibration import AngleCalibration
from bendmap.hardware.protocols import TendonActuator, TensionSensor, TlSource, Tracker
from bendmap.hardware.tension import TensionLoop
from bendmap.naming import unit_names

__all__ = ["Bench"]


@dataclass
class Bench:
    """The devices of one robot size, their calibration and the guide's safe position [mm]."""

    n_units: int
    tracker: Tracker
    sensor: TensionSensor
    actuator: TendonActuator
    tl_source: TlSource
    loop: TensionLoop
    calibration: AngleCalibration
    safe_position_mm: float

    def __post_init__(self) -> None:
        names = unit_names(self.n_units)
        if self.calibration.unit_names != names:
            raise DataError(f"tracker calibration is for units {self.calibration.unit_names}, the "
                            f"robot has {names}; calibrate the tracker for n_units={self.n_units}")

    def open(self) -> None:
        """Open every device (tracker, sensor, guide, T_l source)."""
        for d in (self.tracker, self.sensor, self.actuator, self.tl_source):
            d.open()

    def close(self) -> None:
        """Close every device, last opened first."""
        for d in (self.tl_source, self.actuator, self.sensor, self.tracker):
            d.close()
