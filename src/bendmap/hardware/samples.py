"""The readings the bench's devices return, and a force channel's calibration.

Every reading is a small frozen sample that carries both ``host_time_s`` (the host's monotonic
clock when the reading arrived) and the device's own frame or sequence number: a tracker's
:class:`TrackerFrame` of :class:`SensorPose` (a sensor it cannot see is a missing pose, never
zeros), the force sensor's :class:`TensionSample`, the linear guide's :class:`ActuatorStatus`.
:class:`ForceCalibration` turns a raw force reading into T_s [gf]. The device kinds that return
them are in :mod:`bendmap.hardware.protocols`. Conventions (quaternions scalar first, positions
in mm, tensions in gram-force): ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from bendmap.errors import DataError
from bendmap.naming import N_PER_G

__all__ = [
    "SensorPose",
    "TrackerFrame",
    "TensionSample",
    "ActuatorStatus",
    "ForceCalibration",
    "GF_PER_UNIT",
]

#: Gram-force per unit of the force units a sensor may report in.
GF_PER_UNIT: dict[str, float] = {
    "gf": 1.0,
    "g": 1.0,
    "kgf": 1000.0,
    "N": 1.0 / N_PER_G,
    "lbf": 453.59237,
}


@dataclass(frozen=True)
class SensorPose:
    """The pose of one tracked sensor in one tracker frame.

    Attributes
    ----------
    name : str
        The sensor's name in the bench configuration (e.g. ``"distal"``, ``"base"``).
    quat_wxyz : tuple of 4 float, or None
        Orientation, unit quaternion scalar first ``(w, x, y, z)``; ``None`` when missing.
    position_mm : tuple of 3 float, or None
        Position in the tracker frame [mm]; ``None`` when missing.
    quality : float
        The tracker's error indicator (lower is better); NaN when missing.
    """

    name: str
    quat_wxyz: tuple[float, float, float, float] | None
    position_mm: tuple[float, float, float] | None
    quality: float = math.nan

    def __post_init__(self) -> None:
        if (self.quat_wxyz is None) != (self.position_mm is None):
            raise DataError(f"sensor {self.name!r}: quaternion and position must both be given "
                            "or both be missing")
        if self.quat_wxyz is not None:
            q = tuple(float(v) for v in self.quat_wxyz)
            p = tuple(float(v) for v in self.position_mm or ())
            if len(q) != 4 or len(p) != 3:
                raise DataError(f"sensor {self.name!r}: quaternion needs 4 values and position 3, "
                                f"got {len(q)} and {len(p)}")
            if not all(math.isfinite(v) for v in q + p):
                raise DataError(f"sensor {self.name!r}: a present pose must be finite; report a "
                                "sensor the tracker cannot see as missing")
            norm = math.sqrt(sum(v * v for v in q))
            if abs(norm - 1.0) > 1e-3:
                raise DataError(f"sensor {self.name!r}: quaternion norm {norm:.6f} is not 1")
            object.__setattr__(self, "quat_wxyz", tuple(v / norm for v in q))
            object.__setattr__(self, "position_mm", p)

    @property
    def missing(self) -> bool:
        """True when the tracker did not see this sensor in this frame."""
        return self.quat_wxyz is None

    @classmethod
    def missing_pose(cls, name: str) -> SensorPose:
        """A pose for a sensor that is not seen in this frame."""
        return cls(name=name, quat_wxyz=None, position_mm=None, quality=math.nan)


@dataclass(frozen=True)
class TrackerFrame:
    """One frame of a tracker: every configured sensor's pose at one instant.

    Attributes
    ----------
    host_time_s : float
        Host monotonic clock when the frame arrived [s].
    frame_number : int
        The tracker's own frame counter (the time base to trust, 60 Hz on an Aurora).
    poses : tuple of SensorPose
        One per configured sensor, in configuration order.
    """

    host_time_s: float
    frame_number: int
    poses: tuple[SensorPose, ...]

    def pose(self, name: str) -> SensorPose:
        """The pose of the sensor called ``name``."""
        for p in self.poses:
            if p.name == name:
                return p
        raise DataError(f"no sensor {name!r} in tracker frame; sensors: "
                        f"{', '.join(p.name for p in self.poses)}")

    @property
    def missing(self) -> tuple[str, ...]:
        """Names of the sensors missing from this frame."""
        return tuple(p.name for p in self.poses if p.missing)


@dataclass(frozen=True)
class TensionSample:
    """One reading of the T_s force sensor.

    Attributes
    ----------
    host_time_s : float
        Host monotonic clock when the reading arrived [s].
    sequence : int
        The sensor's own sequence number (Net F/T: ``ft_sequence``; a gauge: a line counter).
    ts_g : float
        Tension after calibration and tare [gf].
    raw : float
        The raw reading in the device's units (counts, or the gauge's unit).
    """

    host_time_s: float
    sequence: int
    ts_g: float
    raw: float


@dataclass(frozen=True)
class ActuatorStatus:
    """The state of the linear guide.

    Attributes
    ----------
    host_time_s : float
        Host monotonic clock when the status arrived [s].
    state : str
        Controller state, e.g. ``Idle``, ``Run``, ``Jog``, ``Hold:0``, ``Alarm``.
    position_mm : float
        Position of the pulling axis [mm].
    sequence : int
        Count of status reports received since :meth:`TendonActuator.open`.
    """

    host_time_s: float
    state: str
    position_mm: float
    sequence: int

    @property
    def idle(self) -> bool:
        """True when the guide stands still and accepts motion."""
        return self.state == "Idle"

    @property
    def alarm(self) -> bool:
        """True when the controller is in an alarm state (motion locked)."""
        return self.state.startswith("Alarm")


@dataclass(frozen=True)
class ForceCalibration:
    """Calibration of a force sensor channel: ``ts_g = sign * raw / counts_per_unit * gf - tare``.

    Attributes
    ----------
    counts_per_unit : float
        Raw counts per force unit (Net F/T: its ``counts per force``; a gauge reporting in its
        unit: 1).
    unit : str
        The force unit after dividing by ``counts_per_unit``: one of :data:`GF_PER_UNIT`.
    sign : float
        +1 or -1, so that pulling the tendon gives a positive tension.
    tare_g : float
        Reading subtracted after scaling [gf] (set by :meth:`TensionSensor.tare`).
    """

    counts_per_unit: float = 1.0
    unit: str = "gf"
    sign: float = 1.0
    tare_g: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.counts_per_unit) and self.counts_per_unit > 0):
            raise DataError(f"counts_per_unit must be a positive number, got {self.counts_per_unit!r}")
        if self.unit not in GF_PER_UNIT:
            raise DataError(f"unknown force unit {self.unit!r}; valid: {', '.join(GF_PER_UNIT)}")
        if self.sign not in (1.0, -1.0):
            raise DataError(f"sign must be +1 or -1, got {self.sign!r}")
        if not math.isfinite(self.tare_g):
            raise DataError(f"tare_g must be finite, got {self.tare_g!r}")

    def untared_g(self, raw: float) -> float:
        """Tension [gf] of a raw reading before the tare is removed."""
        return self.sign * raw / self.counts_per_unit * GF_PER_UNIT[self.unit]

    def ts_g(self, raw: float) -> float:
        """Tension [gf] of a raw reading."""
        return self.untared_g(raw) - self.tare_g
