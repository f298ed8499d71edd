"""Every unit of a chain toward its own target at once (path execution in closed loop).

:func:`reach_chain` starts like :meth:`ClosedLoopController.reach` (the feed-forward of the
driving unit), then corrects on the particles' predictions (:mod:`bendmap.control.particles`):
each command is the tension path of least expected error of the cumulative angles of all units
(:func:`bendmap.control.vernier.chain_cost`), a least-squares choice over the predicted chain,
not the driving unit alone. Without particles it is :meth:`~ClosedLoopController.reach`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping

import numpy as np

from bendmap.control.result import TargetResult
from bendmap.control.target import ClosedLoopController
from bendmap.control.vernier import best_chain_path, candidate_paths, chain_cost
from bendmap.errors import InfeasibleError
from bendmap.hysteresis.commander import Command
from bendmap.robot import Robot

__all__ = ["reach_chain"]


def _first_command(ctl: ClosedLoopController, theta_deg: Mapping[str, float], tl: float,
                   driving: str, start_g: tuple[float, float] | None
                   ) -> tuple[Command, float] | None:
    """The first command and the T_s cap: the driving unit's feed-forward, or the plan's
    ``start_g`` (also where the map cannot command the target); None: neither."""
    try:
        ff = ctl.commander.command(driving, float(theta_deg[driving]), tl)
        cap = ctl.ts_cap_g(ctl.hmap.branches(ctl.n_units, ff.unit), tl)
    except InfeasibleError:
        if start_g is None:
            return None
        ff = Command(unit=driving, theta_target_deg=float(theta_deg[driving]), tl_g=tl,
                     ts_g=float(start_g[1]), branch="bend", steps=(), relax_first=False,
                     via_overshoot=False,
                     predicted_theta_deg=dict(ctl.commander.state.theta_deg),
                     dead_band_g=(math.nan, math.nan), note="plan's command")
        cap = min(ctl.settings.ts_max_g, float(start_g[1]))
    if start_g is not None:  # the plan's command, applied as the open loop would
        cap = max(cap, min(ctl.settings.ts_max_g, float(start_g[1])))
        ff = dataclasses.replace(ff, tl_g=tl, ts_g=float(start_g[1]),
                                 steps=((tl, min(max(float(start_g[1]), tl), cap)),),
                                 relax_first=False, note="plan's command")
    return ff, cap


def reach_chain(ctl: ClosedLoopController, robot: Robot, theta_deg: Mapping[str, float],
                tl_g: float, driving: str, *, start_g: tuple[float, float] | None = None
                ) -> TargetResult:
    """Bring every unit of ``robot`` toward ``theta_deg[unit]`` [deg] at ``tl_g`` [gf].

    ``start_g``: a first ``(tl_g, ts_g)`` command (a plan's) instead of the driving unit's
    feed-forward.

    The result is the driving unit's (its reason ``reached`` when every unit's cumulative
    error is within the tolerance, ``step_floor`` when no path is predicted to improve,
    ``budget`` when ``max_commands`` were spent).
    """
    s, tl = ctl.settings, float(tl_g)
    if ctl.particles is None:
        return ctl.reach(robot, driving, theta_deg[driving], tl)
    first = _first_command(ctl, theta_deg, tl, driving, start_g)
    if first is None:
        return ctl.reach(robot, driving, theta_deg[driving], tl)
    ff, cap = first
    target = np.array([float(theta_deg[u]) for u in ctl.units])
    n = ctl._apply_feed_forward(robot, ff, cap)
    seen: list[tuple[float, ...]] = []

    def read() -> dict[str, float]:
        return ctl._read(robot, lambda: ctl.measure(robot), seen)

    meas = read()
    ctl.commander.commit(ff, meas)
    ts_now, hist = min(max(ff.ts_g, tl), cap), [(min(max(ff.ts_g, tl), cap), meas[driving])]
    reason, message = "budget", f"{s.max_commands} commands spent"
    while True:
        cost = float(chain_cost(np.array([meas[u] for u in ctl.units]), target))
        if cost <= s.tolerance_deg ** 2:
            reason, message = "reached", f"every unit within {s.tolerance_deg:g} deg"
            break
        if n >= s.max_commands:
            break
        paths = candidate_paths(tl, ts_now, cap, detours=n + 2 <= s.max_commands)
        path = best_chain_path(ctl.particles, paths, target, cost)
        if path is None:
            reason, message = "step_floor", (f"no tension path is predicted to lower the "
                                             f"chain's error ({math.sqrt(cost):.3f} deg)")
            break
        for tl_p, ts_p in path:
            ctl._apply(robot, tl_p, ts_p)
            n += 1
        meas = read()
        way = "bend" if path[-1][1] > ts_now else "release"
        ctl._commit(driving, float(theta_deg[driving]), tl, path[-1][1], way, meas)
        ts_now = path[-1][1]
        hist.append((ts_now, meas[driving]))
    return TargetResult(unit=driving, theta_target_deg=float(theta_deg[driving]), tl_g=tl,
                        ts_g=ts_now, theta_deg=meas, commands=n, reason=reason, message=message,
                        history=tuple(hist))
