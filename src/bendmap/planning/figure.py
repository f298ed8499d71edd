"""The figure of the insertion steps (the analogue of the paper's Figure 11)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from bendmap.geometry import PAPER_UNIT, UnitGeometry, insertion_sample_xy_from_theta
from bendmap.planning.insertion import theta_from_columns
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan

__all__ = ["plot_insertion"]


def _chain_xy(cols: Sequence[float], n_outside: int, depth_mm: float, n_units: int,
              unit: UnitGeometry) -> np.ndarray:
    """Base point and every sample point, base to tip, ``(4 n + 1, 2)`` [mm]."""
    theta = theta_from_columns(np.asarray(cols, dtype=float), n_outside)
    pts = insertion_sample_xy_from_theta(theta, depth_mm, unit=unit)  # (n, 4, 2)
    base = np.array([[depth_mm - n_units * unit.height_mm, 0.0]])
    return np.concatenate([base, pts[::-1].reshape(-1, 2)])


def plot_insertion(plan: Plan, path: ReferencePath, *, steps: Sequence[int] | None = None,
                   reached: bool = False, show_reached: bool = False,
                   unit: UnitGeometry = PAPER_UNIT, ax: Any = None) -> Any:
    """Draw the reference path and the robot at each step (sample points joined, joints marked).

    Parameters
    ----------
    plan : Plan
    path : ReferencePath
    steps : sequence of int, optional
        Steps to draw (default: every step with a unit outside).
    reached : bool
        Draw the angles reached on the robot instead of the planned ones (needs a verified plan).
    show_reached : bool
        Also draw the reached configuration of a verified plan, dashed.
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 5))
    s = np.linspace(0.0, path.length_mm, 400)
    ref = path.xy_from_s(s)
    ax.plot(ref[:, 0], ref[:, 1], color="0.6", lw=2, label="reference path")
    chosen = [p for p in plan.steps if (p.step in steps if steps is not None else p.n_outside)]
    cmap = plt.get_cmap("viridis")
    for k, ps in enumerate(chosen):
        cols = ps.reached.theta_deg if reached and ps.reached is not None else ps.theta_deg
        chain = _chain_xy(cols, ps.n_outside, ps.depth_mm, plan.n_units, unit)
        color = cmap(k / max(len(chosen) - 1, 1))
        rss = ps.reached.rss_mm if reached and ps.reached is not None else ps.rss_mm
        ax.plot(chain[:, 0], chain[:, 1], "-o", ms=2.5, lw=1, color=color,
                label=f"step {ps.step}: rss {rss:.2f} mm")
        ax.plot(chain[::4, 0], chain[::4, 1], "s", ms=4, color=color)
        if show_reached and not reached and ps.reached is not None:
            got = _chain_xy(ps.reached.theta_deg, ps.n_outside, ps.depth_mm, plan.n_units, unit)
            ax.plot(got[:, 0], got[:, 1], "--", lw=1, color=color, alpha=0.7)
    ax.axvline(0.0, color="k", lw=0.5, ls=":")
    ax.set_aspect("equal")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"{plan.planner}: insertion steps" + (" (reached)" if reached else ""))
    ax.legend(fontsize=7, loc="best")
    return ax
