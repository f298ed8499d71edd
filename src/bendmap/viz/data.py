"""Adapters: the plain data the figures and the report take, computed from the package's models
(statics map, plans, validation results, geometry).

Every function returns plain values (dicts of arrays, point arrays), so :mod:`bendmap.viz.sweeps`,
:mod:`bendmap.viz.results` and :mod:`bendmap.report.sections` never depend on the models'
classes.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bendmap import published
from bendmap.naming import unit_names

__all__ = [
    "fits_from_map",
    "onsets_from_map",
    "onset_tables_from_map",
    "fit_rows_from_map",
    "inverse_at_paper_points",
    "plan_points",
    "shapes_from_tensions",
    "validation_columns",
]

_FIT_POINTS = 120


def fits_from_map(statics_map: Any, *, direction: str = "bend") -> dict[int, dict[str, Any]]:
    """Fitted curves ``{n_units: {unit: {tl_g: (theta_deg, ts_g)}}}`` over each fit's range."""
    from bendmap.statics.curve import ts_from_curve

    out: dict[int, dict[str, Any]] = {}
    for um in statics_map.unit_maps:
        if um.direction != direction:
            continue
        curves = {}
        for tl, fit in zip(um.levels_g, um.curves, strict=True):
            th = np.linspace(fit.theta_min_deg, fit.theta_max_deg, _FIT_POINTS)
            curves[float(tl)] = (th, np.asarray(ts_from_curve(fit, th)))
        out.setdefault(um.n_units, {})[um.unit] = curves
    return out


def onsets_from_map(statics_map: Any) -> dict[int, dict[str, Any]]:
    """Onsets ``{n_units: {unit: {tl_g: (ts_onset_g, theta_after_deg)}}}`` (bending branch)."""
    out: dict[int, dict[str, Any]] = {}
    for um in statics_map.unit_maps:
        if um.direction == "bend":
            out.setdefault(um.n_units, {})[um.unit] = {
                float(t): (float(s), float(a))
                for t, s, a in zip(um.levels_g, um.ts_onset_g, um.theta_onset_deg, strict=True)}
    return out


def onset_tables_from_map(statics_map: Any) -> dict[int, dict[str, np.ndarray]]:
    """Tables 1-3 analogues per robot size, columns as :func:`bendmap.published.onset_table`."""
    out: dict[int, dict[str, np.ndarray]] = {}
    for n, units in onsets_from_map(statics_map).items():
        rows = [(tl, u, ts, th) for u in unit_names(n) if u in units
                for tl, (ts, th) in units[u].items()]
        rows.sort(key=lambda r: (r[0], unit_names(n).index(r[1])))
        out[n] = {"tl_g": np.array([r[0] for r in rows]), "unit": np.array([r[1] for r in rows]),
                  "ts_onset_g": np.array([r[2] for r in rows]),
                  "theta_after_deg": np.array([r[3] for r in rows])}
    return out


def _model(fit: Any) -> str:
    orders = "+".join(f"poly{o}" for o in fit.orders)
    if fit.breakpoint_deg is not None and len(fit.pieces) == 2:
        return f"{orders} @ {fit.breakpoint_deg:.1f} deg"
    return orders


def fit_rows_from_map(statics_map: Any) -> list[dict[str, Any]]:
    """One row per fitted curve: ``n_units, unit, direction, tl_g, model, r2, monotone``."""
    return [{"n_units": um.n_units, "unit": um.unit, "direction": um.direction,
             "tl_g": float(tl), "model": _model(fit), "r2": float(fit.r2),
             "monotone": bool(fit.monotone)}
            for um in statics_map.unit_maps for tl, fit in zip(um.levels_g, um.curves, strict=True)]


def inverse_at_paper_points(statics_map: Any) -> dict[int, np.ndarray]:
    """The map's T_s [gf] at every row of Tables 4-6 (NaN where infeasible), per robot size."""
    out = {}
    for n in statics_map.sizes():
        if n not in (1, 2, 3):
            continue
        pub = published.inverse_statics_table(n)
        ts = np.full(len(pub["ts_g"]), np.nan)
        for u in np.unique(pub["unit"]):
            m = pub["unit"] == u
            ts[m] = statics_map.ts_from_theta(pub["theta_target_deg"][m], pub["tl_g"][m],
                                              n_units=n, unit=str(u), errors="nan")
        out[n] = ts
    return out


def _chain_points(theta_columns: Sequence[float], n_outside: int, depth_mm: float,
                  n_units: int) -> np.ndarray:
    from bendmap.geometry import PAPER_UNIT, insertion_sample_xy_from_theta
    from bendmap.planning.insertion import theta_from_columns

    theta = theta_from_columns(np.asarray(theta_columns, dtype=float), n_outside)
    pts = insertion_sample_xy_from_theta(theta, depth_mm)  # (n, 4, 2), distal first
    base = np.array([[depth_mm - n_units * PAPER_UNIT.height_mm, 0.0]])
    return np.concatenate([base, pts[::-1].reshape(-1, 2)])


def plan_points(plan: Any, path: Any) -> tuple[np.ndarray, dict[int, np.ndarray],
                                                dict[int, np.ndarray] | None]:
    """``(path_xy, planned, reached)`` for :func:`bendmap.viz.results.plot_plan`.

    ``planned[k]`` / ``reached[k]`` are the robot's base point and sample points (base to tip)
    at step ``k`` [mm]; ``reached`` is None when the plan was not verified on a robot.
    """
    s = np.linspace(0.0, path.length_mm, 300)
    path_xy = np.asarray(path.xy_from_s(s))
    planned = {ps.step: _chain_points(ps.theta_deg, ps.n_outside, ps.depth_mm, plan.n_units)
               for ps in plan.steps}
    reached = {ps.step: _chain_points(ps.reached.theta_deg, ps.n_outside, ps.depth_mm,
                                      plan.n_units)
               for ps in plan.steps if ps.reached is not None}
    return path_xy, planned, reached or None


def shapes_from_tensions(statics_map: Any, n_units: int, tl_g: float,
                         ts_values_g: Sequence[float]) -> dict[str, np.ndarray]:
    """Backbone points (base, joints, tip) [mm] of the robot at each T_s, by the forward map.

    Keyed ``"T_s = ... gf"``; the robot stands fully outside the channel, its base at the origin.
    """
    from bendmap.geometry import joint_xy_from_theta

    names = unit_names(n_units)
    out = {}
    for ts in ts_values_g:
        th = statics_map.theta_from_ts(float(tl_g), float(ts), n_units=n_units)
        theta = np.array([th[u] for u in names])
        out[f"$T_s$ = {ts:g} gf"] = np.asarray(joint_xy_from_theta(theta))[::-1]
    return out


def validation_columns(result: Any) -> dict[str, np.ndarray]:
    """The commanded trials (status ``ok``) of one validation result as columns.

    ``result`` is a :class:`bendmap.validation.result.ValidationResult`; the columns
    ``unit, theta_target_deg, theta_measured_deg, tl_g, approach`` (per row: how the target was
    approached, ``bend`` or ``release``) are those :func:`bendmap.viz.results.plot_validation`
    takes.
    """
    ok = [r for r in result.rows if r.status == "ok"]
    return {"unit": np.array([r.unit for r in ok]),
            "theta_target_deg": np.array([r.theta_target_deg for r in ok], dtype=float),
            "theta_measured_deg": np.array([r.theta_measured_deg for r in ok], dtype=float),
            "tl_g": np.array([r.tl_g for r in ok], dtype=float),
            "approach": np.array([r.approach for r in ok], dtype=str)}
