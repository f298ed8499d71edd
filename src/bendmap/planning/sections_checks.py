"""Checks of a multi-section planning request: limits that leave nothing to plan, and bends of
the path tighter than the robot can follow.

- :func:`check_tension_limits` raises before any planning when the limits make every step
  infeasible (a tension limit below a section's lowest calibrated level, a non-positive
  tension-change bound).
- :func:`kinks_from_path` finds the steps where following the path would need a joint to bend
  past the unit's stop: the path turns, between two consecutive unit chords (one unit height
  of arc each), by more than ``max_bend_deg``. Such a path is still planned (the best plan,
  with its score); :func:`kink_warnings` says at which step, where on the path and why, next
  to the free-joint bound and the plan's ``rss_mm`` at that step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError, InfeasibleError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.sections_bound import chord_turns_deg
from bendmap.planning.sections_insertion import sections_insertion_steps, unit_of
from bendmap.planning.sections_result import SectionsPlan
from bendmap.robot import RobotDescription

__all__ = ["Kink", "check_tension_limits", "kinks_from_path", "kink_warnings"]

_TURN_TOL_DEG = 0.5  # a turn this far past the stop is still called followable


def check_tension_limits(desc: RobotDescription, tension_limit_g: float,
                         max_dt_g: float | None = None) -> float:
    """``tension_limit_g`` [gf], checked against every section's lowest calibrated T_l level;
    ``max_dt_g`` [gf] (the largest tension change per step) must be positive when given."""
    lim = float(tension_limit_g)
    lowest = [s.tl_levels_g[0] for s in desc.sections]
    j = int(np.argmax(lowest))
    if not (math.isfinite(lim) and lim >= lowest[j]):
        raise InfeasibleError(f"tension limit {tension_limit_g!r} g is below section s{j + 1}'s "
                              f"lowest calibrated T_l level {lowest[j]:g} g: every step is "
                              "infeasible", reason="tl_range")
    if max_dt_g is not None and not (math.isfinite(max_dt_g) and max_dt_g > 0):
        raise DataError(f"max_dt_g (largest tension change per step) must be > 0 g, got "
                        f"{max_dt_g!r}")
    return lim


@dataclass(frozen=True)
class Kink:
    """A step where following the path needs a joint past its stop.

    ``unit`` is the outside unit whose base joint would have to turn ``turn_deg`` [deg] (the
    stop is ``max_bend_deg``), at arc length ``s_mm`` [mm] of the path.
    """

    step: int
    depth_mm: float
    unit: str
    s_mm: float
    turn_deg: float
    max_bend_deg: float


def kinks_from_path(path: ReferencePath, desc: RobotDescription, *,
                    step_mm: float | None = None) -> tuple[Kink, ...]:
    """Every step where a chord turn of the path exceeds the stop (module docstring)."""
    unit = unit_of(desc)
    h, stop = unit.height_mm, unit.max_bend_deg
    out = []
    for st in sections_insertion_steps(path, desc, step_mm=step_mm):
        if not st.n_outside:
            continue
        turns = chord_turns_deg(path, st, h)
        r = int(np.argmax(np.abs(turns)))
        if abs(turns[r]) > stop + _TURN_TOL_DEG:
            s_mm = st.insertion.depth_mm - (r + 1) * h
            out.append(Kink(st.step, st.insertion.depth_mm, desc.unit_names[r], float(s_mm),
                            float(turns[r]), stop))
    return tuple(out)


def kink_warnings(kinks: tuple[Kink, ...], plan: SectionsPlan) -> tuple[str, ...]:
    """One line per run of consecutive kinked steps, about its first (sharpest-turn) step."""
    by_step = {s.step: s for s in plan.steps}
    runs: list[list[Kink]] = []
    for k in kinks:
        if runs and k.step == runs[-1][-1].step + 1:
            runs[-1].append(k)
        else:
            runs.append([k])
    out = []
    for run in runs:
        k, p = run[0], by_step[run[0].step]
        out.append(f"step {k.step} (depth {k.depth_mm:.1f} mm): the path turns "
                   f"{k.turn_deg:+.1f} deg over one unit height at s = {k.s_mm:.1f} mm (joint of "
                   f"{k.unit}); a joint bends at most {k.max_bend_deg:.1f} deg, so no plan "
                   f"follows it at steps {k.step}-{run[-1].step}; best plan rss {p.rss_mm:.2f} mm "
                   f"here, free-joint bound {p.bound_rss_mm:.2f} mm")
    return tuple(out)
