"""A planned tension schedule executed in closed loop, scored as reached.

:func:`execute_plan_closed_loop` walks a :class:`bendmap.planning.result.Plan` step by step as
:func:`bendmap.planning.verify.verify_plan` does (one robot of ``n_out`` units while ``n_out``
units are outside). At every step it applies the plan's tensions (the open-loop command),
then corrects every outside unit toward the plan's angles at the plan's T_l
(:func:`bendmap.control.chain.reach_chain`: the tension path of least predicted error of the
cumulative angles, only where it is predicted to help); the measured angles are scored
against the path like the open-loop ``reached``.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable

import numpy as np

from bendmap.control.chain import reach_chain
from bendmap.control.particles import ParticleChain
from bendmap.control.settings import ControlSettings
from bendmap.control.target import ClosedLoopController
from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.hysteresis.branchmap import HysteresisMap
from bendmap.hysteresis.recentre import RecentreGains
from bendmap.naming import unit_names
from bendmap.planning.insertion import columns_from_theta, insertion_steps, theta_from_columns
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan, Reached
from bendmap.planning.scoring import scores_from_theta
from bendmap.robot import Robot

__all__ = ["execute_plan_closed_loop"]


def execute_plan_closed_loop(plan: Plan, path: ReferencePath, robot_for: Callable[[int], Robot],
                             hmap: HysteresisMap, *, settings: ControlSettings | None = None,
                             recentre: RecentreGains | None = None, step_mm: float | None = None,
                             unit: UnitGeometry = PAPER_UNIT) -> Plan:
    """The plan with ``reached`` filled in by closed-loop execution (module docstring).

    ``robot_for(n)`` gives a robot of ``n`` units (called once per number of outside units);
    ``plan.info["commands"]`` gets the mean commands per actuated step.
    """
    s = settings or ControlSettings()
    if step_mm is None:
        step_mm = float(plan.info.get("step_mm", unit.height_mm / 4))
    ins_by = {st.step: st for st in insertion_steps(path, n_units=plan.n_units, step_mm=step_mm,
                                                    unit=unit)}
    robot: Robot | None = None
    ctl: ClosedLoopController | None = None
    out, used = [], []
    for ps in plan.steps:
        ins = ins_by.get(ps.step)
        if ins is None or ins.n_outside != ps.n_outside:
            raise DataError(f"plan step {ps.step} does not match the insertion steps of this "
                            f"path (step_mm {step_mm:g})")
        n_out = ps.n_outside
        cols = np.zeros(plan.n_units)
        if n_out > 0:
            if not (math.isfinite(ps.tl_g) and math.isfinite(ps.ts_g)):
                raise DataError(f"plan {plan.planner!r} step {ps.step} has no tensions to apply")
            if robot is None or robot.n_units != n_out:
                robot = robot_for(n_out)
                robot.relax()
                robot.apply(ps.tl_g, ps.tl_g)
                # one particle set per chain, not per unit: the path figures (docs/control.md)
                # were measured so; per unit (the validation loop's) is not measured on paths;
                # untempered (ess_floor 0), as they were measured: tempering is not measured
                # on paths either
                pc = (ParticleChain(n_out, n_particles=s.lattice_particles, ess_floor=0.0)
                      if s.lattice_particles else None)
                ctl = ClosedLoopController(hmap, n_out, s, recentre, pc)
                ctl.reset(ps.tl_g)
            assert ctl is not None
            planned = theta_from_columns(np.asarray(ps.theta_deg), n_out)
            driving = unit_names(n_out)[n_out - 1]
            wanted = {u: float(planned[i]) for i, u in enumerate(unit_names(n_out))}
            res = reach_chain(ctl, robot, wanted, ps.tl_g, driving, start_g=(ps.tl_g, ps.ts_g))
            used.append(res.commands)
            measured = (res.theta_deg if res.commands else robot.measure_theta_deg(s.window_samples))
            theta = np.zeros(plan.n_units)
            theta[:n_out] = [measured[u] for u in unit_names(n_out)]
            cols = columns_from_theta(theta, n_out)
        sc = scores_from_theta(theta_from_columns(cols, n_out), ins, unit=unit).as_dict()
        out.append(dataclasses.replace(ps, reached=Reached(tuple(float(v) for v in cols), **sc)))
    info = {**plan.info, "execute": "closed-loop",
            "commands": float(np.mean(used)) if used else 0.0}
    return dataclasses.replace(plan, steps=tuple(out), info=info)
