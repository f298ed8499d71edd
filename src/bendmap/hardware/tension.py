"""Closed-loop tension control: drive the T_s guide until the force sensor reads a target.

A proportional loop on the guide position: each step reads T_s, moves the guide by
``gain_mm_per_g * error`` (at most ``max_step_mm``) and stops once the reading is within
``tolerance_g`` of the target. It works with any :class:`TendonActuator` and
:class:`TensionSensor`; it never moves outside the guide's soft limits (the guide refuses).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.protocols import TendonActuator, TensionSensor
from bendmap.hardware.samples import TensionSample

__all__ = ["TensionLoop"]


@dataclass
class TensionLoop:
    """Proportional position loop from a tension target [gf] to guide moves [mm].

    Attributes
    ----------
    actuator, sensor
        The guide and the force sensor on the same tendon.
    gain_mm_per_g : float
        Guide travel per gram-force of error [mm/gf] (about 1 / tendon stiffness).
    tolerance_g : float
        Accepted |reading - target| [gf].
    max_step_mm : float
        Largest single correction [mm].
    max_iterations : int
        Corrections tried before the loop gives up with a :class:`DeviceError`.
    """

    actuator: TendonActuator
    sensor: TensionSensor
    gain_mm_per_g: float = 0.01
    tolerance_g: float = 2.0
    max_step_mm: float = 1.0
    max_iterations: int = 50

    def __post_init__(self) -> None:
        for name in ("gain_mm_per_g", "tolerance_g", "max_step_mm"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise DataError(f"TensionLoop.{name} must be > 0, got {v!r}")
        if self.max_iterations < 1:
            raise DataError(f"TensionLoop.max_iterations must be >= 1, got {self.max_iterations}")

    def pull_to(self, target_g: float) -> TensionSample:
        """Move the guide until T_s is within tolerance of ``target_g`` [gf]; the last reading.

        Raises :class:`DeviceError` when it cannot get there (sensor or guide fault, soft limit,
        no convergence).
        """
        if not (math.isfinite(target_g) and target_g >= 0):
            raise DataError(f"tension target must be a finite value >= 0 g, got {target_g!r}")
        for _ in range(self.max_iterations):
            sample = self.sensor.read()
            error = target_g - sample.ts_g
            if abs(error) <= self.tolerance_g:
                return sample
            step = max(-self.max_step_mm, min(self.max_step_mm, self.gain_mm_per_g * error))
            pos = self.actuator.status().position_mm
            lo, hi = self.actuator.travel_mm
            step = min(max(step, lo - pos), hi - pos)  # stay inside the soft limits
            if abs(step) < 1e-9:
                raise DeviceError(f"T_s cannot reach {target_g:.1f} g (reading {sample.ts_g:.1f} g): "
                                  f"the guide is at its soft limit {pos:.3f} mm")
            self.actuator.jog(step)
        pos = self.actuator.status().position_mm
        raise DeviceError(f"T_s did not reach {target_g:.1f} g (+/- {self.tolerance_g:g} g) in "
                          f"{self.max_iterations} corrections; last reading {sample.ts_g:.1f} g, "
                          f"guide at {pos:.3f} mm: tendon slipped, or sensor not on this tendon?")
