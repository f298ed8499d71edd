"""A smooth planner: the best whole tension schedule under per-step tension-change bounds.

Greedy planners choose each step alone; with bounds on the change between steps a greedy choice
can leave the next steps stuck far from where they should be. ``smooth_planner`` instead puts
the states ``(T_l, T_s)`` on a grid (T_l every ``dtl_g``, T_s every ``dts_g`` over the range
the map reaches), scores every state at every step with the forward statics (angles saturated at
the stop), and finds the schedule with the least total ``rss_mm`` whose consecutive states differ
by at most ``max_dtl_g`` / ``max_dts_g`` (dynamic programming: a moving minimum over the
allowed window per step, then backtracking). The first actuated step is free, as it starts from
the relaxed robot. With ``monotone=True`` the schedule keeps one T_l and never lowers T_s: the
robot then stays on the bending branch of the map, which friction hysteresis otherwise leaves
(lowering T_s does not bring the angles back down the same way; see ``planning.verify``).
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


def _pred_min(total: np.ndarray, h0: int, lo1: int, hi1: int) -> np.ndarray:
    """``out[i', j'] = min total[i, j]`` over ``|i - i'| <= h0``, ``j' - lo1 <= j <= j' + hi1``."""
    n0, n1 = total.shape
    pad = np.pad(total, ((h0, h0), (0, 0)), constant_values=np.inf)
    m = pad[0:n0].copy()
    for k in range(1, 2 * h0 + 1):
        np.minimum(m, pad[k:k + n0], out=m)
    pad = np.pad(m, ((0, 0), (lo1, hi1)), constant_values=np.inf)
    out = pad[:, 0:n1].copy()
    for k in range(1, lo1 + hi1 + 1):
        np.minimum(out, pad[:, k:k + n1], out=out)
    return out


def smooth_planner(path: ReferencePath, statics: StaticsLike, *, n_units: int = 3,
                   step_mm: float | None = None, unit: UnitGeometry = PAPER_UNIT,
                   tl_range_g: tuple[float, float] = (100.0, 1000.0), dtl_g: float = 25.0,
                   dts_g: float = 10.0, max_dtl_g: float = 100.0, max_dts_g: float | None = 600.0,
                   monotone: bool = False, name: str = "actuator-smooth") -> Plan:
    """Plan the whole schedule at once under tension-change bounds (see the module docstring).

    Parameters
    ----------
    tl_range_g : (float, float)
        Calibrated T_l range [gf].
    dtl_g, dts_g : float
        Grid spacing of the states [gf].
    max_dtl_g, max_dts_g : float
        Largest change of T_l / T_s between consecutive actuated steps [gf] (``max_dts_g``
        None: unbounded).
    monotone : bool
        One T_l for the whole schedule and T_s never decreasing (``max_dtl_g`` is then unused):
        the robot stays on the bending branch the map was fitted on, so friction hysteresis
        cannot take it elsewhere.
    """
    for label, v in (("dtl_g", dtl_g), ("dts_g", dts_g), ("max_dtl_g", max_dtl_g),
                     ("max_dts_g", 1.0 if max_dts_g is None else max_dts_g)):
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
    h1 = ts_axis.size if max_dts_g is None else int(max_dts_g // dts_g)
    # predecessors of (i', j'): |i - i'| <= h0 and j' - lo1 <= j <= j' + hi1
    h0, lo1, hi1 = (0, h1, 0) if monotone else (int(max_dtl_g // dtl_g), h1, h1)
    rss = [rss_from_outside_theta(configs[s.n_outside], s, unit=unit).reshape(shape) for s in acting]
    total = [rss[0]]
    for r in rss[1:]:
        total.append(r + _pred_min(total[-1], h0, lo1, hi1))
    # backtrack: the best last state, then the best predecessor inside its window
    k = np.unravel_index(int(np.argmin(total[-1])), shape)
    chosen = [(int(k[0]), int(k[1]))]
    for t in total[-2::-1]:
        i, j = chosen[-1]
        lo_i, lo_j = max(i - h0, 0), max(j - lo1, 0)
        win = t[lo_i:i + h0 + 1, lo_j:j + hi1 + 1]
        a, b = np.unravel_index(int(np.argmin(win)), win.shape)
        chosen.append((lo_i + int(a), lo_j + int(b)))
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
                                    "monotone": str(monotone), "approach": "direct"}
    if not monotone:
        info["max_dtl_g"] = max_dtl_g
    if max_dts_g is not None:
        info["max_dts_g"] = max_dts_g
    return Plan(name, n_units, tuple(out), info)
