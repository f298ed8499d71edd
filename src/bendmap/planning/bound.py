"""The free-joint bound: the best any robot with freely chosen outside joint angles could do.

At every step the outside joints take any angles in ``[0, max_bend_deg]`` (no statics, no
tendons), chosen to minimise ``rss_mm``: a dense grid, then bounded L-BFGS-B. No planner that
uses the statics map can beat it on the same path and convention.
"""

from __future__ import annotations

import math

import numpy as np

from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.planning.insertion import columns_from_theta, insertion_steps
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan, plan_step
from bendmap.planning.scoring import rss_from_theta, scores_from_theta

__all__ = ["free_joint_bound"]


def free_joint_bound(path: ReferencePath, *, n_units: int = 3, step_mm: float | None = None,
                     unit: UnitGeometry = PAPER_UNIT, grid_points: int = 20) -> Plan:
    """Per step, the outside joint angles in ``[0, max_bend]`` that fit the path best.

    Returns a :class:`Plan` named ``free-joints`` with NaN tensions (it is a bound, not a plan
    a robot can execute).
    """
    from scipy.optimize import minimize

    step_mm = unit.height_mm / 4 if step_mm is None else step_mm
    out = []
    for step in insertion_steps(path, n_units=n_units, step_mm=step_mm, unit=unit):
        n_out = step.n_outside
        theta = np.zeros(n_units)
        if n_out:
            axes = np.meshgrid(*[np.linspace(0, unit.max_bend_deg, grid_points)] * n_out,
                               indexing="ij")
            grid = np.zeros(axes[0].shape + (n_units,))
            for r in range(n_out):
                grid[..., r] = axes[r]
            flat = grid.reshape(-1, n_units)
            start = flat[int(np.argmin(rss_from_theta(flat, step, unit=unit)))]

            def cost(x: np.ndarray, _step=step, _n_out=n_out) -> float:
                full = np.zeros(n_units)
                full[:_n_out] = x
                return float(rss_from_theta(full, _step, unit=unit))

            res = minimize(cost, start[:n_out], method="L-BFGS-B",
                           bounds=[(0.0, unit.max_bend_deg)] * n_out)
            theta[:n_out] = res.x if res.fun < cost(start[:n_out]) else start[:n_out]
        out.append(plan_step(step.step, step.depth_mm, n_out, columns_from_theta(theta, n_out),
                             math.nan, math.nan, scores_from_theta(theta, step, unit=unit)))
    return Plan("free-joints", n_units, tuple(out), {"step_mm": step_mm})
