"""Unit geometry and planar chain kinematics (the Table 7 convention of ``docs/conventions.md``).

A chain of ``n`` units is listed **distal first**, as everywhere in bendmap: ``theta_deg[..., 0]``
is the distal unit's joint angle and ``theta_deg[..., n - 1]`` the proximal one's. A unit pivots
about its base (the joint sits exactly on the unit boundary); joint angles are relative and add
up from the proximal joint outward. Every function is vectorised over leading axes ``...`` (many
configurations at once).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields

import numpy as np

from bendmap.errors import DataError

__all__ = [
    "UnitGeometry",
    "PAPER_UNIT",
    "SAMPLES_PER_UNIT",
    "check_theta_deg",
    "heading_deg_from_theta",
    "joint_xy_from_theta",
    "sample_xy_from_theta",
    "sample_fractions",
    "POSITION_TOL_MM",
    "joint_s_mm_from_depth",
    "sample_s_mm_from_depth",
    "n_outside_from_depth",
    "insertion_sample_xy_from_theta",
]

#: Positions closer than this to the origin count as *at* the origin [mm].
POSITION_TOL_MM = 1e-9

#: Sample points per unit, at 1/4, 2/4, 3/4 and 4/4 of its height from its base.
SAMPLES_PER_UNIT = 4


@dataclass(frozen=True)
class UnitGeometry:
    """The dimensions of one unit (defaults: the paper's unit, Section 2.1).

    Parameters
    ----------
    diameter_mm : float
        Outer diameter of a unit [mm].
    height_mm : float
        Height of a unit, joint to joint [mm].
    neck_mm : float
        Neck length between the ball and the socket [mm].
    ball_radius_mm : float
        Radius of the ball-socket joint [mm].
    max_bend_deg : float
        Mechanical stop of a joint [deg], in (0, 90).
    friction : float
        Coefficient of friction between tendon and rod holes [-], in [0, 1].
    rod_diameter_mm : float
        Diameter of the tendon (rod) [mm].
    rod_clearance_mm : float
        Clearance between the rod and its hole [mm], >= 0.
    """

    diameter_mm: float = 20.0
    height_mm: float = 17.5
    neck_mm: float = 2.4
    ball_radius_mm: float = 7.8
    max_bend_deg: float = 19.1
    friction: float = 0.28
    rod_diameter_mm: float = 0.89
    rod_clearance_mm: float = 0.31

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value):
                raise DataError(f"UnitGeometry.{f.name} must be a finite number, got {value!r}")
            object.__setattr__(self, f.name, float(value))
        for name in ("diameter_mm", "height_mm", "neck_mm", "ball_radius_mm", "rod_diameter_mm"):
            if getattr(self, name) <= 0:
                raise DataError(f"UnitGeometry.{name} must be > 0, got {getattr(self, name)!r}")
        if not 0 < self.max_bend_deg < 90:
            raise DataError(
                f"UnitGeometry.max_bend_deg must be in (0, 90) deg, got {self.max_bend_deg!r}")
        if not 0 <= self.friction <= 1:
            raise DataError(f"UnitGeometry.friction must be in [0, 1], got {self.friction!r}")
        if self.rod_clearance_mm < 0:
            raise DataError(
                f"UnitGeometry.rod_clearance_mm must be >= 0, got {self.rod_clearance_mm!r}")
        if 2 * self.ball_radius_mm >= self.diameter_mm:
            raise DataError(
                f"UnitGeometry.ball_radius_mm must be < diameter_mm / 2 = {self.diameter_mm / 2}, "
                f"got {self.ball_radius_mm!r}")
        if self.rod_diameter_mm + self.rod_clearance_mm >= self.diameter_mm / 2:
            raise DataError(
                "UnitGeometry.rod_diameter_mm + rod_clearance_mm must be < diameter_mm / 2 = "
                f"{self.diameter_mm / 2}, got {self.rod_diameter_mm + self.rod_clearance_mm!r}")


#: The paper's unit.
PAPER_UNIT = UnitGeometry()


def sample_fractions() -> np.ndarray:
    """Fractions of the unit height at which a unit's sample points sit: ``[0.25, 0.5, 0.75, 1]``."""
    return np.arange(1, SAMPLES_PER_UNIT + 1) / SAMPLES_PER_UNIT


def check_theta_deg(theta_deg: object, n_units: int | None = None) -> np.ndarray:
    """Clean an array of joint angles ``(..., n)`` [deg]: finite floats, at least 1-D.

    Raises :class:`~bendmap.errors.DataError` on NaN/inf, on a 0-d input, or when the last axis
    is not ``n_units`` long.
    """
    theta = np.asarray(theta_deg, dtype=float)
    if theta.ndim == 0:
        raise DataError("theta_deg must have a last axis of one angle per unit, got a scalar")
    if n_units is not None and theta.shape[-1] != n_units:
        raise DataError(f"theta_deg must have {n_units} angles per configuration (distal first), "
                        f"got {theta.shape[-1]}")
    if not np.all(np.isfinite(theta)):
        raise DataError("theta_deg must be finite (no NaN or inf)")
    return theta


def heading_deg_from_theta(theta_deg: object, base_heading_deg: float = 0.0) -> np.ndarray:
    """Absolute heading of every unit [deg], shape ``(..., n)``, distal first.

    The heading of unit k is ``base_heading_deg`` plus the sum of the joint angles from the
    proximal joint out to joint k.
    """
    theta = check_theta_deg(theta_deg)
    return base_heading_deg + np.flip(np.cumsum(np.flip(theta, -1), axis=-1), -1)


def joint_xy_from_theta(theta_deg: object, *, unit: UnitGeometry = PAPER_UNIT,
                        base_xy_mm: tuple[float, float] = (0.0, 0.0),
                        base_heading_deg: float = 0.0) -> np.ndarray:
    """Positions of the tip and of every joint [mm], shape ``(..., n + 1, 2)``, distal first.

    Row 0 is the distal tip and row ``k + 1`` the joint at the base of unit ``k`` (distal first),
    so row ``n`` is the proximal joint, at ``base_xy_mm``. ``base_heading_deg`` is the heading of
    the fixed base (0: along +x).
    """
    theta = check_theta_deg(theta_deg)
    heading = np.deg2rad(heading_deg_from_theta(theta, base_heading_deg))
    step = unit.height_mm * np.stack([np.cos(heading), np.sin(heading)], axis=-1)  # (..., n, 2)
    # cumulative from the base outward: base of unit k = base + sum of steps of units below k
    from_base = np.cumsum(np.flip(step, -2), axis=-2)  # (..., n, 2): top of proximal .. tip
    base = np.broadcast_to(np.asarray(base_xy_mm, dtype=float), from_base.shape[:-2] + (1, 2))
    chain = np.concatenate([base, base + from_base], axis=-2)  # base joint .. tip
    return np.flip(chain, -2)


def sample_xy_from_theta(theta_deg: object, *, unit: UnitGeometry = PAPER_UNIT,
                         base_xy_mm: tuple[float, float] = (0.0, 0.0),
                         base_heading_deg: float = 0.0) -> np.ndarray:
    """The four sample points of every unit [mm], shape ``(..., n, 4, 2)``, distal first.

    ``out[..., k, q]`` is the point of unit k at ``(q + 1) / 4`` of its height from its base.
    """
    theta = check_theta_deg(theta_deg)
    joints = joint_xy_from_theta(theta, unit=unit, base_xy_mm=base_xy_mm,
                                 base_heading_deg=base_heading_deg)
    heading = np.deg2rad(heading_deg_from_theta(theta, base_heading_deg))
    direction = np.stack([np.cos(heading), np.sin(heading)], axis=-1)  # (..., n, 2)
    frac = sample_fractions()[:, None] * unit.height_mm  # (4, 1)
    bases = joints[..., 1:, :]  # base joint of each unit, distal first
    return bases[..., :, None, :] + frac * direction[..., :, None, :]


def joint_s_mm_from_depth(depth_mm: float, n_units: int, *,
                          unit: UnitGeometry = PAPER_UNIT) -> np.ndarray:
    """Arc-length coordinate of the base joint of every unit at insertion depth ``depth_mm``.

    Shape ``(n_units,)``, distal first [mm]; positive beyond the origin (outside the channel),
    negative inside. At depth ``d`` the (straight) distal tip is at ``d``.
    """
    return float(depth_mm) - unit.height_mm * np.arange(1, n_units + 1)


def sample_s_mm_from_depth(depth_mm: float, n_units: int, *,
                           unit: UnitGeometry = PAPER_UNIT) -> np.ndarray:
    """Arc-length coordinate of every sample point, shape ``(n_units, 4)`` [mm], distal first."""
    base = joint_s_mm_from_depth(depth_mm, n_units, unit=unit)
    return base[:, None] + sample_fractions()[None, :] * unit.height_mm


def n_outside_from_depth(depth_mm: float, n_units: int, *, unit: UnitGeometry = PAPER_UNIT) -> int:
    """How many units have their base joint at or beyond the origin (and so can bend)."""
    return int(np.count_nonzero(joint_s_mm_from_depth(depth_mm, n_units, unit=unit)
                                >= -POSITION_TOL_MM))


def insertion_sample_xy_from_theta(theta_deg: object, depth_mm: float, *,
                                   unit: UnitGeometry = PAPER_UNIT) -> np.ndarray:
    """Sample points of a chain inserted to ``depth_mm`` along +x from the origin [mm].

    What is still inside the channel is straight on the x axis; only joints at or beyond the
    origin bend, so the joint angles of units whose base is inside must be 0.

    Parameters
    ----------
    theta_deg : array_like, shape (..., n)
        Joint angles [deg], distal first (physical units, not the Table 7 columns).
    depth_mm : float
        Insertion depth [mm]: the arc length of the straight tip beyond the origin.

    Returns
    -------
    ndarray, shape (..., n, 4, 2)
        Sample points; pair them with ``sample_s_mm_from_depth`` (only ``s > 0`` counts).
    """
    theta = check_theta_deg(theta_deg)
    n = theta.shape[-1]
    inside = joint_s_mm_from_depth(depth_mm, n, unit=unit) < -POSITION_TOL_MM
    if np.any(theta[..., inside] != 0):
        names = ", ".join(str(k) for k in np.flatnonzero(inside))
        raise DataError(f"at depth {depth_mm} mm the joints of units {names} (distal first, "
                        "0-based) are inside the channel and cannot bend; their theta_deg must be 0")
    base_x = float(depth_mm) - n * unit.height_mm
    return sample_xy_from_theta(theta, unit=unit, base_xy_mm=(base_x, 0.0))
