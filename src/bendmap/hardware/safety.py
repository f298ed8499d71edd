"""Run settings and safety limits of an acquisition, and the fault report.

:class:`RunSettings` holds what shapes a sweep (ramp rate, sampling period, the angle at which
a unit counts as at its maximum) and the limits that protect the robot (tension limit, angle
limit with its margin, the largest jump between the commanded and measured T_s, how many bad
tracker frames in a row are tolerated). A fault ends in :class:`AcquisitionFault`, a
:class:`~bendmap.errors.DeviceError` whose ``report`` says what happened, what was done to
make the bench safe, and how many samples are safe on disk.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from bendmap.errors import DataError, DeviceError

__all__ = ["RunSettings", "FaultReport", "AcquisitionFault"]


@dataclass(frozen=True)
class RunSettings:
    """Settings and limits of an acquisition (units in the names).

    Attributes
    ----------
    ramp_rate_g_per_s : float
        Rate at which T_s rises and falls [gf/s].
    sample_period_s : float
        Time between samples [s]; the T_s step per sample is ``ramp_rate * period``.
    stop_angle_deg : float
        A unit whose angle reaches this has reached its maximum [deg].
    ts_max_g : float
        A sweep stops rising at this T_s even if some unit is not at its maximum [gf].
    angle_limit_deg : float
        Any angle beyond ``[-angle_limit_deg, angle_limit_deg]`` is a fault [deg]; the margin
        above the mechanical stop absorbs noise.
    ts_jump_g : float
        Largest accepted |measured - commanded| T_s after the tension loop [gf].
    max_bad_frames : int
        Tracker frames in a row with a missing or rejected pose before the run faults.
    max_quality : float
        Poses with a worse (larger) error indicator are rejected.
    max_ramp_rate_g_per_s : float
        The fastest ramp the bench allows [gf/s] (a configuration check).
    realtime : bool
        Pace the samples by the wall clock (real bench); False runs as fast as it can (sim).
    """

    ramp_rate_g_per_s: float = 5.0
    sample_period_s: float = 1.0
    stop_angle_deg: float = 18.8
    ts_max_g: float = 5000.0
    angle_limit_deg: float = 22.0
    ts_jump_g: float = 50.0
    max_bad_frames: int = 5
    max_quality: float = math.inf
    max_ramp_rate_g_per_s: float = 50.0
    realtime: bool = True

    def __post_init__(self) -> None:
        def positive(name: str) -> None:
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise DataError(f"{name} must be a number > 0, got {v!r}")

        for name in ("ramp_rate_g_per_s", "sample_period_s", "stop_angle_deg", "ts_max_g",
                     "angle_limit_deg", "ts_jump_g", "max_ramp_rate_g_per_s"):
            positive(name)
        if not (isinstance(self.max_quality, (int, float)) and self.max_quality > 0):
            raise DataError(f"max_quality must be > 0, got {self.max_quality!r}")
        if self.ramp_rate_g_per_s > self.max_ramp_rate_g_per_s:
            raise DataError(f"ramp_rate_g_per_s = {self.ramp_rate_g_per_s:g} exceeds the bench's "
                            f"max_ramp_rate_g_per_s = {self.max_ramp_rate_g_per_s:g}")
        if self.stop_angle_deg >= self.angle_limit_deg:
            raise DataError(f"stop_angle_deg = {self.stop_angle_deg:g} must be below "
                            f"angle_limit_deg = {self.angle_limit_deg:g}")
        if not (isinstance(self.max_bad_frames, int) and self.max_bad_frames >= 1):
            raise DataError(f"max_bad_frames must be an integer >= 1, got {self.max_bad_frames!r}")

    @property
    def step_g(self) -> float:
        """T_s step between samples [gf]."""
        return self.ramp_rate_g_per_s * self.sample_period_s

    def plan_settings(self) -> dict[str, Any]:
        """The settings that shape the recorded data (stored in the file's plan)."""
        d = asdict(self)
        d["max_quality"] = None if math.isinf(self.max_quality) else self.max_quality
        return d


@dataclass(frozen=True)
class FaultReport:
    """What happened when an acquisition stopped on a fault."""

    cause: str
    sweep_id: int | None = None
    n_units: int | None = None
    tl_g: float | None = None
    sample: int | None = None
    last_ts_g: float | None = None
    actions: tuple[str, ...] = ()
    safe: bool = False
    samples_synced: int = 0
    path: str = ""

    def summary(self) -> str:
        """One line for a person."""
        where = ""
        if self.sweep_id is not None:
            where = (f" during sweep {self.sweep_id} (n_units={self.n_units}, T_l={self.tl_g:g} g) "
                     f"at sample {self.sample}")
        state = "bench in a safe state" if self.safe else "BENCH NOT SAFE, release the T_s tendon by hand"
        return (f"acquisition stopped{where}: {self.cause}; {'; '.join(self.actions)}; {state}; "
                f"{self.samples_synced} samples are safe in {self.path or 'the output file'}; "
                "fix the cause and run again with --resume")


class AcquisitionFault(DeviceError):
    """A device fault or safety limit stopped the acquisition; ``report`` says what happened."""

    def __init__(self, report: FaultReport) -> None:
        super().__init__(report.summary())
        self.report = report
