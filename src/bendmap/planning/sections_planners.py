"""Planners that scale with the number of sections, and the trivial straight schedule.

``sections_warm_planner`` plans the tensions ``(T_l, T_s)`` of every active section together,
step by step: a batched coarse search over the origin section's ``T_s`` (the warm start plus
its variants), then bounded trust-region least squares (``scipy.optimize.least_squares``,
``trf``) on the point residuals whose norm is ``rss_mm``, with the Jacobian by batched finite
differences (one forward call per Jacobian). Bounds: every tension
in ``[lowest level, 6 kg]`` (``tension_limit_g``), optionally ``|dT| <= max_dt_g`` per step
from the previous step's tensions. Work per step grows with the active sections (2 S
variables), not exponentially as a grid does.
"""

from __future__ import annotations

import time

import numpy as np

from bendmap.planning.insertion import counted_sample_xy
from bendmap.planning.paths import ReferencePath
from bendmap.planning.sections_checks import check_tension_limits
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    TENSION_LIMIT_G,
    SectionsStep,
    sections_insertion_steps,
    sections_plan_step,
    theta_from_tensions,
    unit_of,
)
from bendmap.planning.sections_result import SectionsPlan
from bendmap.planning.sections_verify import planned_approach
from bendmap.robot import RobotDescription

__all__ = ["sections_warm_planner", "sections_straight"]

_FD_G = 1.0  # finite-difference step [gf]
_SCALE_G = 1000.0  # the optimiser works in kgf
_INFEASIBLE_MM = 1e4
_LINE = 24  # values per tension in the coarse start


def sections_straight(path: ReferencePath, smap: object, desc: RobotDescription, *,
                      step_mm: float | None = None) -> SectionsPlan:
    """Every section relaxed at every step (``T_s = T_l = REST_TL_G``): the trivial schedule."""
    start = time.perf_counter()
    unit = unit_of(desc)
    rest = np.full(desc.n_sections, REST_TL_G)
    rows = tuple(sections_plan_step(smap, st, rest, rest, unit)
                 for st in sections_insertion_steps(path, desc, step_mm=step_mm))
    return SectionsPlan("straight", desc.unit_names, rows, time.perf_counter() - start)


def _bounds(desc: RobotDescription, a: int, prev: np.ndarray, max_dt_g: float | None,
            limit_g: float) -> np.ndarray:
    """(2a, 2) bounds [gf] of the variables (T_l then T_s of the active sections)."""
    lo = np.array([desc.sections[j].tl_levels_g[0] for j in range(a)] * 2)
    hi = np.array([min(desc.sections[j].tl_levels_g[-1], limit_g) for j in range(a)]
                  + [limit_g] * a)
    if max_dt_g is not None:
        lo, hi = np.maximum(lo, prev - max_dt_g), np.minimum(hi, prev + max_dt_g)
    return np.stack([lo, np.maximum(lo, hi)], axis=1)


def _plan_step(smap: object, st: SectionsStep, desc: RobotDescription, tl: np.ndarray,
               ts: np.ndarray, max_dt_g: float | None, limit_g: float, maxiter: int
               ) -> tuple[np.ndarray, np.ndarray]:
    from scipy.optimize import least_squares

    unit = unit_of(desc)
    a = st.n_active
    prev = np.concatenate([tl[:a], ts[:a]])
    bnd = _bounds(desc, a, prev, max_dt_g, limit_g)

    def full(x_g: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x_g = np.atleast_2d(x_g)
        t_l = np.broadcast_to(tl, (len(x_g), len(tl))).copy()
        t_s = np.broadcast_to(ts, t_l.shape).copy()
        t_l[:, :a], t_s[:, :a] = x_g[:, :a], x_g[:, a:]
        return t_l, t_s

    def resid(x_g: np.ndarray) -> np.ndarray:
        """Point residuals (B, 2P) [mm]; a large constant where the map has no answer."""
        theta = theta_from_tensions(smap, st, *full(x_g))
        bad = ~np.isfinite(theta).all(axis=-1)
        pts = counted_sample_xy(np.nan_to_num(theta), st.insertion, unit=unit)
        r = (pts - st.insertion.reference_xy_mm).reshape(len(theta), -1)
        r[bad] = _INFEASIBLE_MM
        return r

    # coarse start: the warm start and, one at a time, every active tension along a line
    cand = np.repeat(prev[None], 1 + 2 * a * _LINE, axis=0)
    for v in range(2 * a):
        cand[1 + v * _LINE:1 + (v + 1) * _LINE, v] = np.linspace(bnd[v, 0], bnd[v, 1], _LINE)
    cand = np.clip(cand, bnd[:, 0], bnd[:, 1])
    r0 = resid(cand)
    x0 = cand[int(np.argmin(np.sum(r0 * r0, axis=1)))]
    fixed = bnd[:, 1] - bnd[:, 0] < 1e-9
    if fixed.all():
        x = x0
    else:
        free = ~fixed

        def x_of(z: np.ndarray) -> np.ndarray:
            x = x0.copy()
            x[free] = z * _SCALE_G
            return x

        def fun(z: np.ndarray) -> np.ndarray:
            return resid(x_of(z))[0]

        def jac(z: np.ndarray) -> np.ndarray:
            x = x_of(z)
            steps = _FD_G * np.eye(len(x))[free]
            steps *= np.where(x + steps <= bnd[:, 1], 1.0, -1.0)
            r = resid(np.vstack([x, x + steps]))
            return ((r[1:] - r[0]) / steps.sum(axis=1)[:, None]).T * _SCALE_G

        lo, hi = bnd[free, 0] / _SCALE_G, bnd[free, 1] / _SCALE_G
        z0 = np.clip(x0[free] / _SCALE_G, lo, hi)
        res = least_squares(fun, z0, jac=jac, bounds=(lo, hi), method="trf", max_nfev=maxiter,
                            x_scale=1.0)
        x = x_of(np.clip(res.x, lo, hi))
        rx, r0b = resid(np.vstack([x, x0]))
        if np.sum(rx * rx) > np.sum(r0b * r0b):
            x = x0
    t_l, t_s = full(x)
    return t_l[0], t_s[0]


def sections_warm_planner(path: ReferencePath, smap: object, desc: RobotDescription, *,
                          step_mm: float | None = None, max_dt_g: float | None = None,
                          tension_limit_g: float = TENSION_LIMIT_G, maxiter: int = 20,
                          name: str = "sections-warm") -> SectionsPlan:
    """Plan every step's tensions of all active sections together (module docstring)."""
    start = time.perf_counter()
    tension_limit_g = check_tension_limits(desc, tension_limit_g, max_dt_g)
    unit = unit_of(desc)
    tl, ts = np.full(desc.n_sections, REST_TL_G), np.full(desc.n_sections, REST_TL_G)
    rows = []
    for st in sections_insertion_steps(path, desc, step_mm=step_mm):
        if st.n_outside:
            tl, ts = _plan_step(smap, st, desc, tl, ts, max_dt_g, tension_limit_g, maxiter)
        rows.append(sections_plan_step(smap, st, tl, ts, unit))
    info: dict[str, float | str] = {"tension_limit_g": tension_limit_g,
                                    "max_dt_g": float("nan") if max_dt_g is None else max_dt_g,
                                    "approach": planned_approach(max_dt_g)}
    return SectionsPlan(name, desc.unit_names, tuple(rows), time.perf_counter() - start, info)
