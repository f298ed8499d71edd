"""Reference paths, each parameterised by arc length ``s_mm`` from the insertion point.

Every path starts at the origin (the insertion point) and leaves it along +x
(``docs/conventions.md``). ``xy_from_s(s_mm)`` is vectorised and raises outside ``[0, length]``.
Kinds: piecewise arcs (:func:`arc_path`, :func:`s_curve_path`), a polyline through points and a
smooth cubic spline through points (:func:`polyline_path`, :func:`spline_path`,
:func:`read_path_csv`). Self-intersecting paths are allowed.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from bendmap.errors import DataError
from bendmap.fileio import finite_cell, read_numbered_rows

__all__ = [
    "ReferencePath",
    "ArcsPath",
    "PolylinePath",
    "SplinePath",
    "arc_path",
    "s_curve_path",
    "polyline_path",
    "spline_path",
    "read_path_csv",
    "PATH_KINDS",
]

#: Consecutive points closer than this are duplicates [mm].
DUPLICATE_TOL_MM = 1e-9
#: The first point must be this close to the origin [mm].
ORIGIN_TOL_MM = 1e-6
#: The first segment must head within this angle of +x [deg].
START_HEADING_TOL_DEG = 45.0
#: Arc-length queries may overshoot the ends by this much (rounding) [mm].
S_TOL_MM = 1e-9


@runtime_checkable
class ReferencePath(Protocol):
    """A planar path from the origin, parameterised by arc length."""

    @property
    def length_mm(self) -> float:
        """Total arc length [mm]."""
        ...

    def xy_from_s(self, s_mm: object) -> np.ndarray:
        """Points at arc lengths ``s_mm`` (any shape ``S``) -> shape ``S + (2,)`` [mm]."""
        ...


def _check_s(s_mm: object, length_mm: float) -> np.ndarray:
    s = np.asarray(s_mm, dtype=float)
    if not np.all(np.isfinite(s)):
        raise DataError("s_mm must be finite")
    if s.size and (s.min() < -S_TOL_MM or s.max() > length_mm + S_TOL_MM):
        raise DataError(f"the path is {length_mm:.6g} mm long; s_mm must be in [0, "
                        f"{length_mm:.6g}], got {s.min():.6g} .. {s.max():.6g}")
    return np.clip(s, 0.0, length_mm)


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class ArcsPath:
    """Consecutive circular arcs (or straight pieces), tangent-continuous, from the origin.

    Parameters
    ----------
    lengths_mm : sequence of float, shape (k,)
        Arc length of each piece [mm], > 0.
    curvatures_per_mm : sequence of float, shape (k,)
        Signed curvature of each piece [1/mm]; positive turns toward +y, 0 is straight.
    """

    lengths_mm: np.ndarray
    curvatures_per_mm: np.ndarray
    _s0: np.ndarray = field(init=False, repr=False, compare=False)
    _xy0: np.ndarray = field(init=False, repr=False, compare=False)
    _h0: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        lengths = np.atleast_1d(np.asarray(self.lengths_mm, dtype=float))
        kappa = np.atleast_1d(np.asarray(self.curvatures_per_mm, dtype=float))
        if lengths.ndim != 1 or lengths.shape != kappa.shape or lengths.size == 0:
            raise DataError("ArcsPath needs one curvature per length (at least one piece)")
        if not (np.all(np.isfinite(lengths)) and np.all(np.isfinite(kappa))):
            raise DataError("ArcsPath lengths and curvatures must be finite")
        if np.any(lengths <= 0):
            raise DataError(f"every piece of a path must have length > 0 mm (zero-length path); "
                            f"got lengths_mm {lengths.tolist()}")
        object.__setattr__(self, "lengths_mm", _readonly(lengths))
        object.__setattr__(self, "curvatures_per_mm", _readonly(kappa))
        s0 = np.concatenate([[0.0], np.cumsum(lengths)[:-1]])
        h0 = np.concatenate([[0.0], np.cumsum(lengths * kappa)[:-1]])
        xy0 = np.zeros((lengths.size, 2))
        for k in range(1, lengths.size):
            xy0[k] = xy0[k - 1] + _piece_xy(lengths[k - 1], kappa[k - 1], h0[k - 1])
        object.__setattr__(self, "_s0", _readonly(s0))
        object.__setattr__(self, "_h0", _readonly(h0))
        object.__setattr__(self, "_xy0", _readonly(xy0))

    @property
    def length_mm(self) -> float:
        """Total arc length [mm]."""
        return float(self.lengths_mm.sum())

    def xy_from_s(self, s_mm: object) -> np.ndarray:
        """Points at arc lengths ``s_mm`` [mm], shape ``S + (2,)``."""
        s = _check_s(s_mm, self.length_mm)
        k = np.clip(np.searchsorted(self._s0, s, side="right") - 1, 0, self._s0.size - 1)
        return self._xy0[k] + _piece_xy(s - self._s0[k], self.curvatures_per_mm[k], self._h0[k])


def _piece_xy(ds: np.ndarray | float, kappa: np.ndarray | float,
              heading0: np.ndarray | float) -> np.ndarray:
    """Displacement along an arc of length ``ds``, curvature ``kappa``, start heading [rad]."""
    ds, kappa, heading0 = np.broadcast_arrays(*(np.asarray(v, dtype=float)
                                                for v in (ds, kappa, heading0)))
    dphi = ds * kappa
    # chord length 2 sin(dphi/2)/kappa, written stably for small curvature
    chord = ds * np.sinc(dphi / (2 * np.pi))
    mid = heading0 + dphi / 2
    return np.stack([chord * np.cos(mid), chord * np.sin(mid)], axis=-1)


def arc_path(radius_mm: float, angle_deg: float) -> ArcsPath:
    """A circular arc tangent to +x at the origin [mm, deg]; positive angles turn toward +y."""
    radius, angle = float(radius_mm), float(angle_deg)
    if not (math.isfinite(radius) and radius > 0):
        raise DataError(f"arc radius must be a finite number > 0 mm, got {radius_mm!r}")
    if not (math.isfinite(angle) and 0 < abs(angle) <= 360):
        raise DataError(f"arc angle must be in (0, 360] deg in magnitude (zero-length path "
                        f"otherwise), got {angle_deg!r}")
    return ArcsPath(np.array([radius * math.radians(abs(angle))]),
                    np.array([math.copysign(1 / radius, angle)]))


def s_curve_path(radius_mm: float, angle_deg: float,
                 second_radius_mm: float | None = None) -> ArcsPath:
    """An S-curve: an arc of ``angle_deg`` toward +y, then one of the same angle back [mm, deg]."""
    first = arc_path(radius_mm, angle_deg)
    second = arc_path(radius_mm if second_radius_mm is None else second_radius_mm, -angle_deg)
    return ArcsPath(np.concatenate([first.lengths_mm, second.lengths_mm]),
                    np.concatenate([first.curvatures_per_mm, second.curvatures_per_mm]))


def _check_points(points_mm: object, *, min_points: int, what: str,
                  lines: list[int] | None = None, source: str = "") -> np.ndarray:
    pts = np.asarray(points_mm, dtype=float)
    where = f"{source}: " if source else ""
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise DataError(f"{where}{what} points must have shape (n, 2) (x_mm, y_mm), "
                        f"got {pts.shape}")
    if len(pts) < min_points:
        raise DataError(f"{where}{what} needs at least {min_points} points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        raise DataError(f"{where}{what} points must be finite")

    def at(i: int) -> str:
        return f"line {lines[i]}" if lines else f"point {i}"

    if np.hypot(*pts[0]) > ORIGIN_TOL_MM:
        raise DataError(f"{where}{at(0)}: a path must start at the insertion point (0, 0), "
                        f"got ({pts[0, 0]:g}, {pts[0, 1]:g})")
    seg = np.diff(pts, axis=0)
    seg_len = np.hypot(seg[:, 0], seg[:, 1])
    dup = np.flatnonzero(seg_len <= DUPLICATE_TOL_MM)
    if dup.size:
        i = int(dup[0]) + 1
        raise DataError(f"{where}{at(i)}: duplicated consecutive point ({pts[i, 0]:g}, "
                        f"{pts[i, 1]:g}) (same as the previous one)")
    heading = math.degrees(math.atan2(seg[0, 1], seg[0, 0]))
    if abs(heading) > START_HEADING_TOL_DEG:
        raise DataError(f"{where}{at(1)}: a path must leave the origin along +x; the first "
                        f"segment heads {heading:.3g} deg, allowed -{START_HEADING_TOL_DEG:g}"
                        f"..{START_HEADING_TOL_DEG:g} deg")
    return pts


@dataclass(frozen=True)
class PolylinePath:
    """Straight segments through points ``(k, 2)`` [mm], the first at the origin."""

    points_mm: np.ndarray
    _s: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pts = _check_points(self.points_mm, min_points=2, what="a polyline")
        object.__setattr__(self, "points_mm", _readonly(pts))
        seg = np.hypot(*np.diff(pts, axis=0).T)
        object.__setattr__(self, "_s", _readonly(np.concatenate([[0.0], np.cumsum(seg)])))

    @property
    def length_mm(self) -> float:
        """Total arc length [mm]."""
        return float(self._s[-1])

    def xy_from_s(self, s_mm: object) -> np.ndarray:
        """Points at arc lengths ``s_mm`` [mm], shape ``S + (2,)``."""
        s = _check_s(s_mm, self.length_mm)
        return np.stack([np.interp(s, self._s, self.points_mm[:, 0]),
                         np.interp(s, self._s, self.points_mm[:, 1])], axis=-1)


#: Quadrature points per spline interval for the arc-length table.
_SPLINE_SUBDIV = 256


@dataclass(frozen=True)
class SplinePath:
    """A smooth cubic spline through points ``(k, 2)`` [mm], tangent to +x at the origin.

    The spline is parameterised by chord length, clamped to the unit tangent +x at the start and
    natural at the end, then re-parameterised by its true arc length (numerically, to ~1e-6 mm).
    """

    points_mm: np.ndarray
    _spline: object = field(init=False, repr=False, compare=False)
    _u: np.ndarray = field(init=False, repr=False, compare=False)
    _s: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        from scipy.interpolate import CubicSpline

        pts = _check_points(self.points_mm, min_points=3, what="a smooth curve")
        object.__setattr__(self, "points_mm", _readonly(pts))
        knots = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))])
        spline = CubicSpline(knots, pts, axis=0,
                             bc_type=((1, np.array([1.0, 0.0])), (2, np.zeros(2))))
        u = np.concatenate([np.linspace(a, b, _SPLINE_SUBDIV, endpoint=False)
                            for a, b in zip(knots[:-1], knots[1:], strict=True)] + [knots[-1:]])
        speed = np.hypot(*spline(u, 1).T)
        s = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(u))])
        object.__setattr__(self, "_spline", spline)
        object.__setattr__(self, "_u", _readonly(u))
        object.__setattr__(self, "_s", _readonly(s))

    @property
    def length_mm(self) -> float:
        """Total arc length [mm]."""
        return float(self._s[-1])

    def xy_from_s(self, s_mm: object) -> np.ndarray:
        """Points at arc lengths ``s_mm`` [mm], shape ``S + (2,)``."""
        s = _check_s(s_mm, self.length_mm)
        return np.asarray(self._spline(np.interp(s, self._s, self._u)))  # type: ignore[operator]


def polyline_path(points_mm: object) -> PolylinePath:
    """A polyline through ``points_mm`` ``(k, 2)`` [mm] (k >= 2, the first at the origin)."""
    return PolylinePath(np.asarray(points_mm, dtype=float))


def spline_path(points_mm: object) -> SplinePath:
    """A smooth cubic spline through ``points_mm`` ``(k, 2)`` [mm] (k >= 3, first at origin)."""
    return SplinePath(np.asarray(points_mm, dtype=float))


#: Kinds of path :func:`read_path_csv` builds.
PATH_KINDS = ("polyline", "spline")


def read_path_csv(path: str | os.PathLike[str], *, kind: str = "polyline") -> PolylinePath | SplinePath:
    """Read points (columns ``x_mm, y_mm``; ``#`` lines are comments) into a path.

    ``kind`` is ``polyline`` or ``spline``. Errors name the file, line, column and value.
    """
    if kind not in PATH_KINDS:
        raise DataError(f"unknown path kind {kind!r}; valid: {', '.join(PATH_KINDS)}")
    name, header_line, header, rows = read_numbered_rows(
        path, what="path file", empty_hint="; expected a header x_mm,y_mm and points")
    if sorted(header) != ["x_mm", "y_mm"]:
        raise DataError(f"{name}: line {header_line}: columns must be x_mm, y_mm, got "
                        f"{', '.join(header)}")
    pts, lines = [], []
    for lineno, row in rows:
        if len(row) != 2:
            raise DataError(f"{name}: line {lineno}: expected 2 fields (x_mm, y_mm), got {len(row)}")
        point = {col: finite_cell(name, lineno, col, raw)
                 for col, raw in zip(header, row, strict=True)}
        pts.append((point["x_mm"], point["y_mm"]))
        lines.append(lineno)
    arr = np.asarray(pts, dtype=float).reshape(-1, 2)
    min_points = 2 if kind == "polyline" else 3
    _check_points(arr, min_points=min_points, what=f"a {kind}", lines=lines, source=name)
    return polyline_path(arr) if kind == "polyline" else spline_path(arr)
