"""Which interpolation over T_l the data justify: the paper's per-level curves or a surface.

For each (n_units, unit, branch) two candidates predict ``T_s(theta, T_l)`` between levels:

- ``levels``: the paper's method, the per-level fitted curves of a
  :class:`bendmap.statics.map.StaticsMap` blended linearly over T_l (:class:`LevelsBranch`);
- ``surface``: one smooth surface over (theta, T_l) (:class:`bendmap.hysteresis.surface.SurfaceFit`).

Both are scored the same way, by leave-one-level-out over the interior levels: each interior
level's branch samples (:func:`bendmap.sweeps.branches.branch_points`) are predicted from the other
levels only (for ``levels`` the two neighbours, whose curves never saw it; the surface is
refitted without it, at its selected orders), on the angles both neighbours cover. Each T_s
residual is turned into the angle error it causes, residual / (dT_s/dtheta) with the slope of
the neighbours' blended curves (floored at ``SLOPE_FLOOR_G_PER_DEG``): a T_s error where the
curve is flat (a soft unit, low angles) costs more angle than the same error where it is steep,
and the angle is what a user commands. The surface replaces the paper's curves only when its
angle RMS [deg] is at least ``SURFACE_MARGIN`` (10 %) below theirs: with five held-out levels the
scores scatter by several per cent, so a smaller gain is no evidence. The T_s RMS [gf] is
reported beside it.
:func:`select_branch_models` returns the map with the chosen models and the scores.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from bendmap._compiled import compiled
from bendmap.errors import DataError
from bendmap.hysteresis._halving import HALVINGS
from bendmap.hysteresis.branchmap import HysteresisMap
from bendmap.hysteresis.points import BranchPoints, points_for
from bendmap.hysteresis.surface import SurfaceFit, _design, lsq_coef, theta_by_bisection
from bendmap.statics.kernel import LevelKernel
from bendmap.statics.map import StaticsMap
from bendmap.sweeps.branches import BranchSettings
from bendmap.sweeps.table import Sweeps

__all__ = ["LevelsBranch", "select_branch_models", "levels_lolo_rms", "SLOPE_FLOOR_G_PER_DEG",
           "SURFACE_MARGIN"]

#: Smallest dT_s/dtheta used to turn a T_s residual into an angle error [gf/deg].
SLOPE_FLOOR_G_PER_DEG = 5.0
#: Relative gain in leave-one-level-out angle RMS the surface needs to replace the paper's curves.
SURFACE_MARGIN = 0.10


@dataclass(frozen=True)
class LevelsBranch:
    """The paper's interpolation as a branch model: ``StaticsMap`` curves of one unit/branch.

    ``statics`` is a :class:`bendmap.statics.map.StaticsMap`; evaluation extrapolates the curves
    (feasibility is the commander's job, on the hysteresis map's ranges).
    """

    statics: Any
    n_units: int
    unit: str
    direction: str
    cv_rms_g: float = float("nan")

    def ts_g(self, theta_deg: Any, tl_g: Any) -> np.ndarray:
        """``T_s`` [gf] at ``theta_deg`` [deg], ``tl_g`` [gf] (broadcast shapes)."""
        return np.asarray(self.statics.ts_from_theta(
            theta_deg, tl_g, n_units=self.n_units, unit=self.unit, direction=self.direction,
            extrapolate=True), dtype=float)

    def theta_from_ts(self, tl_g: Any, ts_g: Any, lo_deg: Any, hi_deg: Any, *,
                      halvings: int = HALVINGS) -> np.ndarray:
        """Angle on this branch at ``(tl_g, ts_g)`` within ``[lo_deg, hi_deg]`` [deg].

        One query on a :class:`~bendmap.statics.map.StaticsMap` bisects the unit's level
        kernel directly (its interval over T_l found once, not at every halving): the same
        numbers as :func:`theta_by_bisection` over :meth:`ts_g`, for any ``halvings``."""
        if isinstance(self.statics, StaticsMap) and all(
                np.ndim(a) == 0 for a in (tl_g, ts_g, lo_deg, hi_deg)):
            t, s, a, b = (float(v) for v in (tl_g, ts_g, lo_deg, hi_deg))
            if math.isfinite(t) and math.isfinite(a) and math.isfinite(b):
                kernel = self.statics.unit_map(self.n_units, self.unit, self.direction).kernel
                return _bisect_kernel(kernel, t, s, a, b, halvings)
        return theta_by_bisection(self.ts_g, tl_g, ts_g, lo_deg, hi_deg, halvings=halvings)

    def to_dict(self) -> dict[str, Any]:
        """Not serialisable on its own: the curves belong to the statics map."""
        raise DataError(f"n_units={self.n_units}, unit={self.unit}, {self.direction}: a "
                        "branch on the paper's per-level curves is saved with its statics map "
                        "(bendmap fit), not in a hysteresis map")


def _bisect_kernel(kernel: LevelKernel, tl: float, ts: float, lo: float, hi: float,
                   halvings: int = HALVINGS) -> np.ndarray:
    """:func:`theta_by_bisection`'s ``halvings`` scalar halvings on ``kernel.blend_ts_scalar`` at ``tl``:
    the bits of ``StaticsMap.ts_from_theta(..., extrapolate=True)`` at every halving (compiled
    with numba when ``bendmap._compiled.backend`` says so: the same operations)."""
    j, w = kernel.interval_scalar(tl)
    if compiled():
        from bendmap.hysteresis._numba_surface import bisect_levels

        return np.float64(bisect_levels(kernel.coef, kernel.cen, kernel.scl, kernel.brk, j, w,
                                        ts, lo, hi, halvings))  # type: ignore[return-value]
    blend = kernel.blend_ts_scalar
    for _ in range(halvings):
        m = 0.5 * (lo + hi)
        if blend(j, w, m) < ts:
            lo = m
        else:
            hi = m
    return np.float64(0.5 * (lo + hi))  # type: ignore[return-value]


def _held_out(statics: Any, n: int, unit: str, direction: str, th: np.ndarray,
              tl: np.ndarray) -> list[tuple[int, np.ndarray]]:
    um = statics.unit_map(n, unit, direction)
    out = []
    for i in range(1, um.levels_g.size - 1):
        a, b = um.curves[i - 1], um.curves[i + 1]
        lo = max(a.theta_min_deg, b.theta_min_deg)
        hi = min(a.theta_max_deg, b.theta_max_deg)
        sel = np.flatnonzero((tl == um.levels_g[i]) & (th >= lo) & (th <= hi))
        out.append((i, sel))
    return out


def _blend(statics: Any, n: int, unit: str, direction: str, i: int, th: np.ndarray,
           fn: Any) -> np.ndarray:
    """``fn`` (a curve function) of level ``i``'s neighbours, blended linearly over T_l."""
    um = statics.unit_map(n, unit, direction)
    w = (um.levels_g[i] - um.levels_g[i - 1]) / (um.levels_g[i + 1] - um.levels_g[i - 1])
    return (1 - w) * fn(um.curves[i - 1], th) + w * fn(um.curves[i + 1], th)


def _rms(err: list[np.ndarray]) -> float:
    e = np.concatenate(err) if err else np.zeros(0)
    return float(np.sqrt(np.mean(e ** 2))) if e.size else float("nan")


def _per_deg(statics: Any, n: int, unit: str, direction: str, i: int,
             th: np.ndarray) -> np.ndarray:
    """1 / (dT_s/dtheta) of the blended neighbour curves [deg/gf] (slope floored)."""
    from bendmap.statics.curve import dts_dtheta_from_curve

    slope = _blend(statics, n, unit, direction, i, th, dts_dtheta_from_curve)
    return 1.0 / np.maximum(slope, SLOPE_FLOOR_G_PER_DEG)


def levels_lolo_rms(statics: Any, n: int, unit: str, direction: str, th: np.ndarray,
                    tl: np.ndarray, ts: np.ndarray, *, in_deg: bool = False) -> float:
    """Leave-one-level-out RMS of the paper's interpolation (neighbour curves only), of T_s
    [gf], or with ``in_deg`` of the angle error it causes [deg] (see the module docstring)."""
    err = _lolo_errors(statics, None, n, unit, direction, th, tl, ts)["levels"]
    return _rms([e * w for e, w in err] if in_deg else [e for e, _ in err])


def _lolo_errors(statics: Any, fit: SurfaceFit | None, n: int, unit: str, direction: str,
                 th: np.ndarray, tl: np.ndarray, ts: np.ndarray
                 ) -> dict[str, list[tuple[np.ndarray, np.ndarray]]]:
    """Per held-out level, the T_s errors [gf] of the paper's interpolation (``levels``) and,
    given ``fit``, of the surface refitted without the level (``surface``), each with the
    1 / slope [deg/gf] that turns them into angle errors (:func:`_per_deg`); computed once
    for both scores."""
    from bendmap.statics.curve import ts_from_curve

    out: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {"levels": [], "surface": []}
    for i, sel in _held_out(statics, n, unit, direction, th, tl):
        per_deg = _per_deg(statics, n, unit, direction, i, th[sel])
        e = _blend(statics, n, unit, direction, i, th[sel], ts_from_curve) - ts[sel]
        out["levels"].append((e, per_deg))
        if fit is not None:
            p, q = fit.theta_order, fit.tl_order
            rest = tl != statics.unit_map(n, unit, direction).levels_g[i]
            coef = lsq_coef(_design(th[rest], tl[rest], p, q), ts[rest])
            out["surface"].append((_design(th[sel], tl[sel], p, q) @ coef - ts[sel], per_deg))
    return out


def _scores(statics: Any, fit: SurfaceFit, n: int, unit: str, direction: str, th: np.ndarray,
            tl: np.ndarray, ts: np.ndarray) -> dict[str, float]:
    """Both models' leave-one-level-out RMS in T_s [gf] and in angle [deg]."""
    err = _lolo_errors(statics, fit, n, unit, direction, th, tl, ts)
    out = {}
    for model in ("surface", "levels"):
        out[f"{model}_lolo_rms_g"] = _rms([e for e, _ in err[model]])
        out[f"{model}_lolo_rms_deg"] = _rms([e * w for e, w in err[model]])
    return out


def select_branch_models(hmap: HysteresisMap, statics: Any, sweeps: Sweeps,
                         settings: BranchSettings | None = None, *,
                         points: BranchPoints | None = None
                         ) -> tuple[HysteresisMap, dict[str, dict[str, Any]]]:
    """Keep, per unit and branch, the paper's interpolation unless the surface's leave-one-level-out
    angle RMS is clearly (``SURFACE_MARGIN``) smaller.

    Parameters
    ----------
    hmap : HysteresisMap
        Surfaces fitted to ``sweeps`` (:func:`bendmap.hysteresis.branchmap.hysteresis_map_from_sweeps`).
    statics : StaticsMap
        The paper's per-level map of the same sweeps (``bendmap.statics.map.map_from_sweeps``);
        branches it lacks (no release curves) keep the surface.
    sweeps : Sweeps
    points : BranchPoints, optional
        The branch samples of ``sweeps`` the surfaces were fitted to (cut once for both).

    Returns
    -------
    (HysteresisMap, dict)
        The map with the chosen models, and per ``"n:unit:branch"`` the scores in angle [deg]
        (``surface_lolo_rms_deg``, ``levels_lolo_rms_deg``; these decide) and in T_s [gf]
        (``surface_lolo_rms_g``, ``levels_lolo_rms_g``), and ``chosen``.
    """
    settings = settings or hmap.settings
    pts = points_for(points, sweeps, settings)
    units = {}
    report: dict[str, dict[str, Any]] = {}
    for (n, unit), br in hmap.units.items():
        chosen: dict[str, LevelsBranch] = {}
        for direction in ("bend", "release"):
            fit = br.bend if direction == "bend" else br.release
            entry: dict[str, Any] = {"surface_lolo_rms_g": float("nan"),
                                     "levels_lolo_rms_g": float("nan"), "chosen": "surface"}
            if isinstance(fit, SurfaceFit) and direction in statics.directions(n):
                th, tl, ts = pts(n, unit, direction)
                entry.update(_scores(statics, fit, n, unit, direction, th, tl, ts))
                if not entry["surface_lolo_rms_deg"] < (1.0 - SURFACE_MARGIN) * \
                        entry["levels_lolo_rms_deg"]:
                    entry["chosen"] = "levels"
                    chosen[direction] = LevelsBranch(statics, n, unit, direction,
                                                     entry["levels_lolo_rms_g"])
            report[f"{n}:{unit}:{direction}"] = entry
        units[(n, unit)] = replace(br, bend=chosen.get("bend", br.bend),
                                   release=chosen.get("release", br.release))
    return HysteresisMap(units=units, settings=hmap.settings), report
