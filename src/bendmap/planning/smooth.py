"""A smooth planner: the best whole tension schedule under per-step tension-change bounds.

Greedy planners choose each step alone; with bounds on the change between steps a greedy choice
can leave the next steps stuck far from where they should be. ``smooth_planner`` instead puts
the states ``(T_l, T_s)`` on a grid (T_l every ``dtl_g``, T_s every ``dts_g`` over the range
the map reaches), scores every state at every step with the forward statics (angles saturated at
the stop), and finds the schedule with the least total ``rss_mm`` whose consecutive states differ
by at most ``max_dtl_g`` / ``max_dts_g`` (dynamic programming: a moving minimum over the
allowed window per step, then backtracking). The first actuated step is free, as it starts from
the relaxed robot.
"""

from __future__ import annotations

import math

import numpy as np

from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.planning.actuator import _at_stop, candidates_from_statics, configs_from_tensions
from bendmap.planning.algorithm1 import straight_step
from bendmap.planning.insertion import columns_from_theta, insertion_steps
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan, plan_step
from bendmap.planning.scoring import rss_from_outside_theta, scores_from_theta
from bendmap.planning.statics_api import StaticsLike

__all__ = ["smooth_planner"]


def _window_min(cost: np.ndarray, half: tuple[int, int]) -> np.ndarray:
    """Moving minimum of a 2-D array over a (2 h0 + 1) x (2 h1 + 1) window (edges: nearest)."""
    from scipy.ndimage import minimum_filter

    return minimum_filter(cost, size=(2 * half[0] + 1, 2 * half[1] + 1), mode="nearest")


def smooth_planner(path: ReferencePath, statics: StaticsLike, *, n_units: int = 3,
                   step_mm: float | None = None, unit: UnitGeometry = PAPER_UNIT,
                   tl_range_g: tuple[float, float] = (100.0, 1000.0), dtl_g: float = 25.0,
                   dts_g: float = 10.0, max_dtl_g: float = 100.0, max_dts_g: float = 600.0,
                   name: str = "actuator-smooth") -> Plan:
    """Plan the whole schedule at once under tension-change bounds (see the module docstring).

    Parameters
    ----------
    tl_range_g : (float, float)
        Calibrated T_l range [gf].
    dtl_g, dts_g : float
        Grid spacing of the states [gf].
    max_dtl_g, max_dts_g : float
        Largest change of T_l / T_s between consecutive actuated steps [gf].
    """
    for label, v in (("dtl_g", dtl_g), ("dts_g", dts_g), ("max_dtl_g", max_dtl_g),
                     ("max_dts_g", max_dts_g)):
        if not (math.isfinite(v) and v > 0):
            raise DataError(f"{label} must be > 0 gf, got {v!r}")
    step_mm = unit.height_mm / 4 if step_mm is None else step_mm
    steps = insertion_steps(path, n_units=n_units, step_mm=step_mm, unit=unit)
    acting = [s for s in steps if s.n_outside > 0]
    tl_axis = np.arange(tl_range_g[0], tl_range_g[1] + 1e-9, dtl_g)
    ts_top = max(float(candidates_from_statics(statics, n, tl_grid_g=tl_axis,
                                               theta_grid_deg=np.array([unit.max_bend_deg]))[1].max())
                 for n in sorted({s.n_outside for s in acting}))
    ts_axis = np.arange(tl_range_g[0], ts_top + dts_g, dts_g)
    tl, ts = (a.ravel() for a in np.meshgrid(tl_axis, ts_axis, indexing="ij"))
    configs = {n: _at_stop(configs_from_tensions(statics, tl, ts, n), unit)
               for n in sorted({s.n_outside for s in acting})}
    shape = (tl_axis.size, ts_axis.size)
    half = (int(max_dtl_g // dtl_g), int(max_dts_g // dts_g))
    rss = [rss_from_outside_theta(configs[s.n_outside], s, unit=unit).reshape(shape) for s in acting]
    total = [rss[0]]
    for r in rss[1:]:
        total.append(r + _window_min(total[-1], half))
    # backtrack: the best last state, then the best predecessor inside its window
    k = np.unravel_index(int(np.argmin(total[-1])), shape)
    chosen = [k]
    for t in total[-2::-1]:
        i, j = chosen[-1]
        lo_i, lo_j = max(i - half[0], 0), max(j - half[1], 0)
        win = t[lo_i:i + half[0] + 1, lo_j:j + half[1] + 1]
        a, b = np.unravel_index(int(np.argmin(win)), win.shape)
        chosen.append((lo_i + a, lo_j + b))
    chosen.reverse()
    out, picks = [], dict(zip((s.step for s in acting), chosen, strict=True))
    for step in steps:
        if step.n_outside == 0:
            out.append(straight_step(step, n_units, tl_axis[0], unit=unit))
            continue
        i, j = picks[step.step]
        flat = i * ts_axis.size + j
        theta = np.zeros(n_units)
        theta[:step.n_outside] = configs[step.n_outside][flat]
        out.append(plan_step(step.step, step.depth_mm, step.n_outside,
                             columns_from_theta(theta, step.n_outside), tl_axis[i], ts_axis[j],
                             scores_from_theta(theta, step, unit=unit)))
    info: dict[str, float | str] = {"step_mm": step_mm, "dtl_g": dtl_g, "dts_g": dts_g,
                                    "max_dtl_g": max_dtl_g, "max_dts_g": max_dts_g}
    return Plan(name, n_units, tuple(out), info)
