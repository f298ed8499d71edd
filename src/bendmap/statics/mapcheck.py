"""Plausibility checks of a loaded map: every number finite and physical before the map is used.

A map file can parse and still be nonsense (hand-edited, corrupted, written by another tool):
coefficients of 1e300 or negated answer T_s = 5e299 gf or a negative tension. The loaders of
:mod:`bendmap.statics.io`, :mod:`~bendmap.statics.io_hysteresis` and
:mod:`~bendmap.statics.io_sections` call these checks on every map they rebuild; each raises a
one-line :class:`~bendmap.errors.DataError` naming the file, the field, the value and the valid
range.

What is checked, per (n_units, unit, direction):

- unit and direction names (:mod:`bendmap.naming`);
- T_l levels and onset tensions in ``0 .. MAX_TENSION_G`` gf, angles in ``-MAX_ANGLE_DEG ..
  MAX_ANGLE_DEG`` deg;
- every curve: its range inside the angle limits, its pieces covering it (two pieces meet at
  the breakpoint), ``n_samples >= 1``, ``r2 <= 1``, ``rmse_g >= 0``, ``f_test_p`` in [0, 1];
  T_s evaluated on a 513-point grid over the level's and the curve's range finite and in
  ``0 .. MAX_TENSION_G``; and, where the file says ``monotone: true``, dT_s/dtheta > 0 there;
- hysteresis maps: the same limits for levels and angle ranges, and both surfaces finite and in
  ``0 .. MAX_TENSION_G`` on their calibrated ranges.
"""

from __future__ import annotations

import numpy as np

from bendmap.errors import DataError
from bendmap.hysteresis.branchmap import RANGE_FIELDS, UnitBranches
from bendmap.hysteresis.surface import SurfaceFit
from bendmap.statics.curve import CurveFit, dts_dtheta_from_curve, ts_from_curve
from bendmap.statics.fit_settings import CRITERIA
from bendmap.statics.unitmap import UnitMap

__all__ = ["MAX_TENSION_G", "MAX_ANGLE_DEG", "check_unit_map", "check_unit_branches"]

#: Largest tension a map may hold or answer [gf] (100 kgf: far above any tendon's rating).
MAX_TENSION_G = 1e5
#: Largest joint angle a map may hold [deg] (a ball-socket joint bends far less).
MAX_ANGLE_DEG = 90.0
_GRID = 513
_TOL_DEG = 1e-9


def _fail(source: str, where: str, msg: str) -> DataError:
    return DataError(f"{source}: field {where!r}: {msg}")


def _in_range(source: str, where: str, values: np.ndarray, lo: float, hi: float,
              unit: str) -> None:
    bad = ~((values >= lo) & (values <= hi))
    if np.any(bad):
        k = int(np.argmax(bad))
        at = f"[{k}]" if values.ndim else ""
        raise _fail(source, f"{where}{at}",
                    f"{float(values.flat[k])!r} {unit} is outside the valid range {lo:g}..{hi:g}")


def check_unit_map(um: UnitMap, source: str, where: str) -> UnitMap:
    """Check one loaded :class:`UnitMap` (``where`` = its JSON path); return it."""
    levels = f"{where}.levels"
    for name, key, lo, hi, unit in (
            ("levels_g", "tl_g", 0.0, MAX_TENSION_G, "gf"),
            ("ts_onset_g", "ts_onset_g", 0.0, MAX_TENSION_G, "gf"),
            ("theta_onset_deg", "theta_onset_deg", -MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg"),
            ("theta_max_deg", "theta_max_deg", -MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg"),
            ("theta_rest_deg", "theta_rest_deg", -MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg")):
        values = getattr(um, name)
        bad = ~((values >= lo) & (values <= hi))
        if np.any(bad):
            j = int(np.argmax(bad))
            raise _fail(source, f"{levels}[{j}].{key}", f"{float(values[j])!r} {unit} is "
                        f"outside the valid range {lo:g}..{hi:g}")
    for j, curve in enumerate(um.curves):
        _check_curve(curve, source, f"{levels}[{j}].curve",
                     (float(um.theta_onset_deg[j]), float(um.theta_max_deg[j])))
    return um


def _check_curve(c: CurveFit, source: str, w: str, level_range: tuple[float, float]) -> None:
    for key in ("theta_min_deg", "theta_max_deg"):
        _in_range(source, f"{w}.{key}", np.asarray(getattr(c, key)), -MAX_ANGLE_DEG,
                  MAX_ANGLE_DEG, "deg")
    if not c.theta_max_deg > c.theta_min_deg:
        raise _fail(source, w, f"theta_max_deg {c.theta_max_deg!r} must exceed theta_min_deg "
                               f"{c.theta_min_deg!r}")
    if c.n_samples < 1:
        raise _fail(source, f"{w}.n_samples", f"{c.n_samples!r}; expected an integer >= 1")
    if not c.r2 <= 1.0:
        raise _fail(source, f"{w}.r2", f"{c.r2!r}; a coefficient of determination is <= 1")
    if not c.rmse_g >= 0.0:
        raise _fail(source, f"{w}.rmse_g", f"{c.rmse_g!r} gf; expected >= 0")
    if c.f_test_p is not None and not 0.0 <= c.f_test_p <= 1.0:
        raise _fail(source, f"{w}.f_test_p", f"{c.f_test_p!r}; a p-value is in 0..1")
    if c.criterion not in CRITERIA:
        raise _fail(source, f"{w}.criterion", f"unknown criterion {c.criterion!r}; valid: "
                                               f"{', '.join(CRITERIA)}")
    _check_pieces(c, source, w)
    lo = min(c.theta_min_deg, level_range[0])
    hi = max(c.theta_max_deg, level_range[1])
    grid = np.linspace(lo, hi, _GRID)
    if c.breakpoint_deg is not None:
        grid = np.union1d(grid, [c.breakpoint_deg])
    with np.errstate(all="ignore"):
        ts = ts_from_curve(c, grid)
        slope = dts_dtheta_from_curve(c, grid)
    bad = ~((ts >= 0.0) & (ts <= MAX_TENSION_G))
    if np.any(bad):
        k = int(np.argmax(bad))
        raise _fail(source, f"{w}.pieces", f"the curve answers T_s = {float(ts[k]):.4g} gf at "
                    f"theta = {grid[k]:.3g} deg; valid: 0..{MAX_TENSION_G:g} gf")
    if c.monotone and not np.all(slope > 0.0):
        k = int(np.argmin(np.where(np.isfinite(slope), slope, -np.inf)))
        raise _fail(source, f"{w}.monotone", f"true, but dT_s/dtheta = {float(slope[k]):.4g} "
                    f"gf/deg at theta = {grid[k]:.3g} deg (expected > 0 on the range)")


def _check_pieces(c: CurveFit, source: str, w: str) -> None:
    pieces = c.pieces
    for i, p in enumerate(pieces):
        _in_range(source, f"{w}.pieces[{i}].theta_lo_deg", np.asarray(p.theta_lo_deg),
                  -MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg")
        _in_range(source, f"{w}.pieces[{i}].theta_hi_deg", np.asarray(p.theta_hi_deg),
                  -MAX_ANGLE_DEG, MAX_ANGLE_DEG, "deg")
    if (pieces[0].theta_lo_deg > c.theta_min_deg + _TOL_DEG
            or pieces[-1].theta_hi_deg < c.theta_max_deg - _TOL_DEG):
        raise _fail(source, f"{w}.pieces", f"the pieces cover {pieces[0].theta_lo_deg:g}.."
                    f"{pieces[-1].theta_hi_deg:g} deg, not the curve's range "
                    f"{c.theta_min_deg:g}..{c.theta_max_deg:g} deg")
    if len(pieces) == 2:
        bp = c.breakpoint_deg
        if bp is None or not (c.theta_min_deg < bp < c.theta_max_deg
                and abs(pieces[0].theta_hi_deg - bp) <= _TOL_DEG
                and abs(pieces[1].theta_lo_deg - bp) <= _TOL_DEG):
            raise _fail(source, f"{w}.breakpoint_deg",
                        f"{bp!r} deg must lie inside the curve's range and be where the two "
                        f"pieces meet")


def check_unit_branches(ub: UnitBranches, source: str, where: str) -> UnitBranches:
    """Check one loaded hysteresis-map unit (``where`` = its JSON path); return it."""
    levels = ub.levels_g
    if levels.ndim != 1 or levels.size < 2:
        raise _fail(source, f"{where}.levels_g", f"{levels.size} level(s); at least 2 are needed")
    _in_range(source, f"{where}.levels_g", levels, 0.0, MAX_TENSION_G, "gf")
    if np.any(np.diff(levels) <= 0):
        raise _fail(source, f"{where}.levels_g", f"must be strictly ascending, got "
                                                 f"{levels.tolist()}")
    for name in RANGE_FIELDS:
        _in_range(source, f"{where}.{name}", getattr(ub, name), -MAX_ANGLE_DEG, MAX_ANGLE_DEG,
                  "deg")
    for direction in ("bend", "release"):
        lo = getattr(ub, f"{direction}_theta_onset_deg")
        hi = getattr(ub, f"{direction}_theta_max_deg")
        if np.any(hi <= lo):
            j = int(np.argmax(hi <= lo))
            raise _fail(source, f"{where}.{direction}_theta_max_deg[{j}]",
                        f"{float(hi[j])!r} deg must exceed {direction}_theta_onset_deg "
                        f"{float(lo[j])!r} deg")
        surf = getattr(ub, direction)
        if isinstance(surf, SurfaceFit):
            _check_surface(surf, source, f"{where}.{direction}", levels, lo, hi)
    return ub


def _check_surface(s: SurfaceFit, source: str, w: str, levels: np.ndarray, lo: np.ndarray,
                   hi: np.ndarray) -> None:
    if not 1 <= s.theta_order <= 7 or not 0 <= s.tl_order <= 3:
        raise _fail(source, w, f"orders ({s.theta_order}, {s.tl_order}) out of range: theta "
                               f"order 1..7, T_l order 0..3")
    if not np.all(np.isfinite(s.coef)):
        raise _fail(source, f"{w}.coef", "expected finite numbers")
    if s.n_samples < 1:
        raise _fail(source, f"{w}.n_samples", f"{s.n_samples!r}; expected an integer >= 1")
    grid = np.linspace(0.0, 1.0, 129)[:, None] * (hi - lo) + lo
    with np.errstate(all="ignore"):
        ts = s.ts_g(grid, np.broadcast_to(levels, grid.shape))
    bad = ~((ts >= 0.0) & (ts <= MAX_TENSION_G))
    if np.any(bad):
        i, j = np.unravel_index(int(np.argmax(bad)), bad.shape)
        raise _fail(source, f"{w}.coef", f"the surface answers T_s = {float(ts[i, j]):.4g} gf "
                    f"at theta = {grid[i, j]:.3g} deg, T_l = {levels[j]:g} gf; valid: "
                    f"0..{MAX_TENSION_G:g} gf")
