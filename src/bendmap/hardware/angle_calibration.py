"""The tracker calibration of a chain's bending angles, fitted from frames of the straight robot
and at known bends and saved as JSON: what :func:`bendmap.hardware.angles.theta_from_frame`
needs to turn poses into angles.

Each unit is measured against the sensor below it (:func:`chain_below`: the next unit toward
the base; for the proximal unit the ``base`` reference sensor, or the tracker frame when there
is none). :func:`calibration_from_frames` takes, per unit, ``q_rel0`` (the relative rotation
``conj(q_below) * q_unit`` of the straight robot), the bending-plane normal ``n`` from frames at
a known bend (for instance every unit on its 19.1 deg stop) and a scale factor (least squares
through zero over the known bends) correcting a systematic gain; a scale outside
:data:`SCALE_RANGE` is refused. :func:`save_calibration` writes it (atomically, schema
:data:`CALIBRATION_SCHEMA`), :func:`load_calibration` reads it back.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json
from bendmap.hardware.quaternions import (
    quat_conjugate,
    quat_mean,
    quat_multiply,
    swing_deg_from_quat,
    twist_deg_from_quat,
)
from bendmap.hardware.samples import TrackerFrame

__all__ = [
    "BASE_SENSOR",
    "CALIBRATION_SCHEMA",
    "SCALE_RANGE",
    "UnitCalibration",
    "AngleCalibration",
    "chain_below",
    "quat_from_frame",
    "calibration_from_frames",
    "save_calibration",
    "load_calibration",
]

#: Name of the optional reference sensor on the fixed base unit.
BASE_SENSOR = "base"
CALIBRATION_SCHEMA = "bendmap.tracker_calibration/1"
#: Plausible scale factors of a calibration (known / measured bend); see calibration_from_frames.
SCALE_RANGE: tuple[float, float] = (0.8, 1.25)


@dataclass(frozen=True)
class UnitCalibration:
    """Calibration of one unit's angle.

    Attributes
    ----------
    sensor, below : str
        The unit's sensor and the sensor below it (``None``: the tracker frame).
    zero_wxyz : tuple of 4 float
        ``q_rel`` of the straight robot.
    axis : tuple of 3 float
        Unit normal of the bending plane, in the unit's straight frame.
    scale : float
        Factor from the measured twist to the bending angle.
    out_of_plane_deg : float
        Largest out-of-plane rotation seen in the calibration frames [deg] (a diagnostic).
    """

    sensor: str
    below: str | None
    zero_wxyz: tuple[float, float, float, float]
    axis: tuple[float, float, float]
    scale: float
    out_of_plane_deg: float = 0.0


@dataclass(frozen=True)
class AngleCalibration:
    """Calibration of every unit of a chain, keyed by unit name (distal first)."""

    units: Mapping[str, UnitCalibration]
    known_deg: tuple[float, ...] = ()
    note: str = ""
    _order: tuple[str, ...] = field(default=(), repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "units", dict(self.units))
        object.__setattr__(self, "_order", tuple(self.units))

    @property
    def unit_names(self) -> tuple[str, ...]:
        """The calibrated units, distal first."""
        return self._order

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form (schema :data:`CALIBRATION_SCHEMA`)."""
        return {
            "schema": CALIBRATION_SCHEMA,
            "known_deg": list(self.known_deg),
            "note": self.note,
            "units": [{"unit": name, "sensor": u.sensor, "below": u.below,
                       "zero_wxyz": list(u.zero_wxyz), "axis": list(u.axis), "scale": u.scale,
                       "out_of_plane_deg": u.out_of_plane_deg}
                      for name, u in self.units.items()],
        }

    @classmethod
    def from_dict(cls, data: Any, source: str = "<memory>") -> AngleCalibration:
        """Inverse of :meth:`to_dict`; raises :class:`DataError` naming the bad field."""
        if not isinstance(data, dict) or data.get("schema") != CALIBRATION_SCHEMA:
            got = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise DataError(f"{source}: not a tracker calibration (schema {got!r}; expected "
                            f"{CALIBRATION_SCHEMA!r})")
        units: dict[str, UnitCalibration] = {}
        for i, u in enumerate(data.get("units") or []):
            try:
                zero = tuple(float(v) for v in u["zero_wxyz"])
                axis = tuple(float(v) for v in u["axis"])
                scale = float(u["scale"])
                uc = UnitCalibration(sensor=str(u["sensor"]), below=u["below"],
                                     zero_wxyz=zero, axis=axis, scale=scale,  # type: ignore[arg-type]
                                     out_of_plane_deg=float(u.get("out_of_plane_deg", 0.0)))
            except (KeyError, TypeError, ValueError) as exc:
                raise DataError(f"{source}: units[{i}]: missing or malformed field ({exc})") from None
            if len(zero) != 4 or len(axis) != 3 or not math.isfinite(scale) or scale <= 0:
                raise DataError(f"{source}: units[{i}]: zero_wxyz needs 4 values, axis 3, "
                                f"scale > 0; got {len(zero)}, {len(axis)}, {scale!r}")
            units[str(u["unit"])] = uc
        if not units:
            raise DataError(f"{source}: no units in tracker calibration")
        return cls(units=units, known_deg=tuple(float(v) for v in data.get("known_deg", ())),
                   note=str(data.get("note", "")))


def chain_below(unit_names: Sequence[str], sensors: Sequence[str]) -> dict[str, str | None]:
    """For each unit (distal first), the sensor below it: the next unit, then ``base`` or None."""
    out: dict[str, str | None] = {}
    for i, name in enumerate(unit_names):
        if i + 1 < len(unit_names):
            out[name] = unit_names[i + 1]
        else:
            out[name] = BASE_SENSOR if BASE_SENSOR in sensors else None
    return out


def quat_from_frame(frame: TrackerFrame, name: str | None) -> np.ndarray | None:
    """Orientation (w, x, y, z) of sensor ``name`` in ``frame``: the identity for ``None`` (the
    tracker frame), None where the sensor is missing."""
    if name is None:
        return np.array([1.0, 0.0, 0.0, 0.0])
    pose = frame.pose(name)
    return None if pose.quat_wxyz is None else np.asarray(pose.quat_wxyz)


def _relative(frames: Sequence[TrackerFrame], unit: str, below: str | None) -> np.ndarray:
    rows = []
    for f in frames:
        qu, qb = quat_from_frame(f, unit), quat_from_frame(f, below)
        if qu is None or qb is None:
            raise DataError(f"calibration frame {f.frame_number}: sensor "
                            f"{unit if qu is None else below!r} is missing; hold the robot in "
                            "the field of view and record again")
        rows.append(quat_multiply(quat_conjugate(qb), qu))
    return np.asarray(rows)


def calibration_from_frames(unit_names: Sequence[str], straight: Sequence[TrackerFrame],
                            bends: Sequence[tuple[float, Sequence[TrackerFrame]]], *,
                            min_bend_deg: float = 2.0,
                            scale_range: tuple[float, float] = SCALE_RANGE,
                            note: str = "") -> AngleCalibration:
    """Calibrate every unit from frames of the straight robot and frames at known bends.

    Parameters
    ----------
    unit_names : sequence of str
        The units, distal first; each unit's sensor carries its name.
    straight : sequence of TrackerFrame
        Frames with every unit straight (joint angle 0).
    bends : sequence of (known_deg, frames)
        Frames with every unit bent by ``known_deg`` [deg] (> 0, toward the T_s tendon).
    min_bend_deg : float
        A known bend that measures less than this [deg] is an error (sensor loose?).
    scale_range : (float, float)
        Plausible scale factors (known / measured bend). A healthy unit on its stop measures
        within a few percent of the known angle (scale near 1); a scale outside this range
        means a joint jammed or short of its stop, a sensor slipped, or a wrong known angle,
        and the calibration is refused (it would multiply every later angle by it).
    """
    if not straight:
        raise DataError("tracker calibration needs frames of the straight robot")
    if not bends:
        raise DataError("tracker calibration needs frames at a known bend (e.g. the 19.1 deg stop)")
    known = [float(k) for k, _ in bends]
    if any(not (k > 0 and math.isfinite(k)) for k in known):
        raise DataError(f"known bend angles must be > 0 deg, got {known}")
    sensors = tuple(p.name for p in straight[0].poses)
    below = chain_below(unit_names, sensors)
    units: dict[str, UnitCalibration] = {}
    biggest = int(np.argmax(known))
    for name in unit_names:
        zero = quat_mean(_relative(straight, name, below[name]))
        devs = []
        for _, frames in bends:
            d = quat_multiply(quat_conjugate(zero), quat_mean(_relative(frames, name, below[name])))
            devs.append(d if d[0] >= 0 else -d)
        v = devs[biggest][1:]
        total_deg = math.degrees(2 * math.atan2(float(np.linalg.norm(v)), float(devs[biggest][0])))
        if total_deg < min_bend_deg:
            raise DataError(f"unit {name!r}: the known bend of {known[biggest]:g} deg measured only "
                            f"{total_deg:.2f} deg; is the sensor attached to the unit?")
        axis = v / np.linalg.norm(v)
        phi = np.array([float(twist_deg_from_quat(d, axis)) for d in devs])
        scale = float(np.dot(phi, known) / np.dot(phi, phi))
        lo, hi = scale_range
        if not lo <= scale <= hi:
            raise DataError(
                f"unit {name!r}: the known bend of {known[biggest]:g} deg measured "
                f"{phi[biggest]:.2f} deg (scale {scale:.2f}, plausible {lo:g} .. {hi:g}): a joint "
                "jammed or short of its stop, a sensor slipped, or the wrong known_bend_deg; "
                "calibration refused, fix the bench and calibrate again")
        out = max(float(swing_deg_from_quat(d, axis)) for d in devs)
        units[name] = UnitCalibration(sensor=name, below=below[name],
                                      zero_wxyz=tuple(float(x) for x in zero),  # type: ignore[arg-type]
                                      axis=tuple(float(x) for x in axis),  # type: ignore[arg-type]
                                      scale=scale, out_of_plane_deg=out)
    return AngleCalibration(units=units, known_deg=tuple(known), note=note)


def save_calibration(path: str | os.PathLike[str], calibration: AngleCalibration) -> None:
    """Write a calibration as JSON, atomically."""
    atomic_write_json(path, calibration.to_dict(), indent=2)


def load_calibration(path: str | os.PathLike[str]) -> AngleCalibration:
    """Read a calibration written by :func:`save_calibration`."""
    from bendmap.fileio import json_from_file

    data = json_from_file(path, "tracker calibration")
    return AngleCalibration.from_dict(data, source=str(Path(path)))
