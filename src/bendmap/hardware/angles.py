"""Planar bending angles from tracker poses.

A unit's bending angle is a joint angle (``docs/conventions.md``): the rotation of the unit's
sensor relative to the sensor below it (the next unit toward the base; for the proximal unit
the ``base`` reference sensor, or the tracker frame when there is none, since the field
generator is fixed to the apparatus), projected on the bending plane.

With ``q_rel = conj(q_below) * q_unit`` (quaternions scalar first) and ``q_rel0`` its value when
the robot is straight, the deviation ``d = conj(q_rel0) * q_rel`` is the bend expressed in the
unit's straight frame. Its *twist* about the bending-plane normal ``n`` (swing-twist
decomposition, :mod:`bendmap.hardware.quaternions`) is ``2 atan2(v . n, w)``; out-of-plane
rotation does not enter it. ``q_rel0``, ``n`` and a scale factor per unit are the calibration
(:mod:`bendmap.hardware.angle_calibration`, whose names are re-exported here).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bendmap.hardware.angle_calibration import (
    BASE_SENSOR,
    CALIBRATION_SCHEMA,
    SCALE_RANGE,
    AngleCalibration,
    UnitCalibration,
    calibration_from_frames,
    chain_below,
    load_calibration,
    quat_from_frame,
    save_calibration,
)
from bendmap.hardware.quaternions import quat_conjugate, quat_multiply, twist_deg_from_quat
from bendmap.hardware.samples import TrackerFrame

__all__ = [
    "AngleReading",
    "theta_from_frame",
    # re-exported from bendmap.hardware.angle_calibration
    "BASE_SENSOR",
    "CALIBRATION_SCHEMA",
    "SCALE_RANGE",
    "UnitCalibration",
    "AngleCalibration",
    "chain_below",
    "calibration_from_frames",
    "save_calibration",
    "load_calibration",
]


@dataclass(frozen=True)
class AngleReading:
    """Bending angles of one tracker frame.

    ``theta_deg`` holds only the units whose pose (and the pose below) was usable; the others
    are listed in ``missing`` (sensor not seen) or ``rejected`` (quality worse than the
    threshold), with the reason.
    """

    host_time_s: float
    frame_number: int
    theta_deg: Mapping[str, float]
    missing: tuple[str, ...] = ()
    rejected: tuple[str, ...] = ()

    @property
    def complete(self) -> bool:
        """True when every unit has an angle."""
        return not self.missing and not self.rejected


def theta_from_frame(frame: TrackerFrame, calibration: AngleCalibration, *,
                     max_quality: float = math.inf) -> AngleReading:
    """Bending angle [deg] of every calibrated unit in one frame.

    A unit whose sensor, or the sensor below it, is missing is listed in ``missing``; one
    whose pose quality (error indicator) exceeds ``max_quality`` in ``rejected``. Neither gets
    an angle: nothing is filled in.
    """
    theta: dict[str, float] = {}
    missing: list[str] = []
    rejected: list[str] = []
    for name, u in calibration.units.items():
        names = [u.sensor] + ([u.below] if u.below is not None else [])
        poses = [frame.pose(n) for n in names]
        if any(p.missing for p in poses):
            missing.append(name)
            continue
        if any(p.quality > max_quality for p in poses):
            rejected.append(name)
            continue
        q_below, q_unit = quat_from_frame(frame, u.below), quat_from_frame(frame, u.sensor)
        if q_below is None or q_unit is None:  # pragma: no cover - excluded as missing above
            missing.append(name)
            continue
        q_rel = quat_multiply(quat_conjugate(q_below), q_unit)
        d = quat_multiply(quat_conjugate(np.asarray(u.zero_wxyz)), q_rel)
        theta[name] = float(u.scale * twist_deg_from_quat(d, u.axis))
    return AngleReading(host_time_s=frame.host_time_s, frame_number=frame.frame_number,
                        theta_deg=theta, missing=tuple(missing), rejected=tuple(rejected))
