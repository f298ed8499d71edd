"""Verify a multi-section plan on the multi-section twin, step by step, with its history.

One twin robot (:mod:`bendmap.twin.multisection`, the physics behind
:class:`bendmap.twin.section_robot.MultiSectionTwin`) is inserted along the plan: at every step
the joints still inside the channel are clamped straight (the channel), and the tensions move
slowly from the previous step's to the plan's (hysteresis and propagation friction act as on the
robot). The reached angles are scored like the plan's.
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from bendmap.errors import DataError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Reached
from bendmap.planning.scoring import scores_from_theta
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    SectionsStep,
    sections_insertion_steps,
    unit_of,
)
from bendmap.planning.sections_result import SectionsPlan
from bendmap.robot import RobotDescription

if TYPE_CHECKING:
    from bendmap.twin.multisection import SectionJoints

__all__ = ["verify_sections_plan", "APPROACHES", "planned_approach", "twin_joints", "steps_of_plan",
           "VERIFY_STEP_G", "VERIFY_REFINE_G"]

#: How each step's tensions are approached on the twin (see :func:`verify_sections_plan`).
APPROACHES = ("direct", "auto", "relax", "relax-insert")
#: The verifier's largest tension increment of a move [gf].
VERIFY_STEP_G = 10.0
#: The verifier's sub-increment for an increment in which a joint slips [gf] (``refine_g`` of
#: :func:`bendmap.twin.multisection.move_sections`); None: every increment as it is.
VERIFY_REFINE_G: float | None = None


def planned_approach(max_dt_g: float | None) -> str:
    """The approach a map-only plan is made for: each step planned from rest (no limit on the
    tension change per step) is executed from rest, relaxed before the robot advances
    (``relax-insert``); a plan with ``|dT| <= max_dt_g`` per step moves from step to step
    (``auto``)."""
    return "relax-insert" if max_dt_g is None else "auto"


def twin_joints(desc: RobotDescription, *, seed: int = 0, propagation: object | None = None,
                batch: int = 1) -> SectionJoints:
    """The joints of the verification twin (noise-free joints, the tendon friction drawn from
    ``seed``) and, for ``batch > 1``, ``batch`` identical copies of them (the same draw)."""
    from bendmap.twin.multisection import joints_from_description
    from bendmap.twin.noise import NOISE_FREE

    def draw(b: int) -> SectionJoints:
        return joints_from_description(desc, propagation=propagation,  # type: ignore[arg-type]
                                       noise=NOISE_FREE, rng=np.random.default_rng(seed),
                                       batch=b)

    one = draw(1)
    if batch == 1:
        return one
    many = draw(batch)
    return dataclasses.replace(many, mu=np.repeat(one.mu, batch, axis=0))


def steps_of_plan(plan: SectionsPlan, path: ReferencePath, desc: RobotDescription,
                  step_mm: float | None = None) -> tuple[SectionsStep, ...]:
    """The insertion steps of ``desc`` along ``path`` that ``plan`` was made for (DataError
    when the plan's steps or sections do not match them)."""
    steps = sections_insertion_steps(path, desc, step_mm=step_mm)
    if len(steps) != len(plan.steps) or plan.n_sections != desc.n_sections:
        raise DataError(f"plan {plan.planner!r} has {len(plan.steps)} steps of "
                        f"{plan.n_sections} sections; the path and robot give {len(steps)} steps "
                        f"of {desc.n_sections}")
    return steps


def verify_sections_plan(plan: SectionsPlan, path: ReferencePath, desc: RobotDescription, *,
                         step_mm: float | None = None, seed: int = 0,
                         step_g: float = VERIFY_STEP_G, propagation: object | None = None,
                         approach: str = "auto", refine_g: float | None = VERIFY_REFINE_G,
                         locate_g: float | None = None) -> SectionsPlan:
    """The plan with ``reached`` filled in at every step (noise-free twin, fresh trial).

    ``approach``: ``direct`` moves from step to step straight; ``auto`` first relaxes
    (``T_s = T_l``) every section whose next move would unload its bend (T_s falling or T_l
    rising), so each step is approached on the bending branch the map describes; ``relax``
    first brings every section to rest (``T_s = T_l = REST_TL_G``) before each step, so each
    step is reached from the relaxed robot, as the map was calibrated (what friction kept from
    earlier steps is let go); ``relax-insert`` does the same but relaxes at the previous step's
    depth, before the robot advances: a joint leaves the channel with its sections at rest,
    not under the previous step's tensions.

    ``propagation`` is a :class:`bendmap.twin.propagation.PropagationParams` (default: the
    twin's); ``step_g`` the largest tension increment of a move [gf]; ``refine_g`` [gf] (None:
    off) redoes every increment in which a joint slips in sub-increments of at most
    ``refine_g`` (:func:`~bendmap.twin.multisection.move_sections`), so each slip breaks away
    within ``refine_g`` of its threshold and the reached angles converge as with uniformly
    fine increments (``docs/multisection.md``, "The twin's increments"); ``locate_g`` [gf]
    (None: off; not with ``refine_g``) locates each slip inside an increment by bisection
    instead (``docs/multisection.md``, "Locating the slips").
    """
    from bendmap.twin.multisection import check_locate_g, move_sections, relaxed_state

    if approach not in APPROACHES:
        raise DataError(f"unknown approach {approach!r}; valid: {', '.join(APPROACHES)}")
    check_locate_g(locate_g, step_g, refine_g)
    steps = steps_of_plan(plan, path, desc, step_mm)
    unit = unit_of(desc)
    joints = twin_joints(desc, seed=seed, propagation=propagation)
    act = np.full((1, desc.n_sections, 2), REST_TL_G)
    state = relaxed_state(joints, act, ~steps[0].outside[None])
    out = []
    before = ~steps[0].outside[None]  # the clamp at the previous depth
    for st, ps in zip(steps, plan.steps, strict=True):
        clamp = ~st.outside[None]
        new = np.stack([np.asarray(ps.tl_g), np.asarray(ps.ts_g)], axis=1)[None]
        unload = (new[..., 1] < act[..., 1] - 1e-9) | (new[..., 0] > act[..., 0] + 1e-9)
        if approach in ("relax", "relax-insert"):
            state = move_sections(joints, state, np.full_like(act, REST_TL_G), step_g=step_g,
                                  clamp=before if approach == "relax-insert" else clamp,
                                  refine_g=refine_g, locate_g=locate_g)
        elif approach == "auto" and unload.any():
            relax = act.copy()
            relax[..., 1] = np.where(unload, relax[..., 0], relax[..., 1])
            state = move_sections(joints, state, relax, step_g=step_g, clamp=clamp,
                                  refine_g=refine_g, locate_g=locate_g)
        act, before = new, clamp
        state = move_sections(joints, state, act, step_g=step_g, clamp=clamp, refine_g=refine_g,
                              locate_g=locate_g)
        theta = np.where(st.outside, state.theta_deg[0], 0.0)
        sc = scores_from_theta(theta, st.insertion, unit=unit).as_dict()
        out.append(dataclasses.replace(ps, reached=Reached(tuple(theta.tolist()), **sc)))
    return dataclasses.replace(plan, steps=tuple(out))
