"""The multi-section twin: the calibrated joint physics per joint, coupled by the tendons.

Every joint keeps the single-section physics of :mod:`bendmap.twin.model` unchanged (friction
regimes, rods, clearance, stop, stick-slip: :func:`~bendmap.twin.model.settle`); what is new is
the load it carries: the moment and normal force of its own section's tendons *and* of every
tendon of the sections distal to it, each at the tension the capstan propagation leaves it
(:mod:`bendmap.twin.propagation`). The joints of B robots are advanced together, quasi-
statically: each tension increment is settled to a fixed point of angles, tendon motion
directions and loads. Arrays: ``(B, J)`` joint angles, ``(B, S, 2)`` tensions
(``docs/multisection.md``).
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace

import numpy as np

from bendmap.errors import DataError
from bendmap.robot import RobotDescription
from bendmap.twin.joints import JointSet, joint_set_from_params
from bendmap.twin.model import settle
from bendmap.twin.noise import NOISE_FREE, NoiseModel, scatter_from_noise
from bendmap.twin.params import TwinParams, shipped_twin_params
from bendmap.twin.propagation import (
    PropagationParams,
    SectionLayout,
    haul_from_motion,
    layout_from_description,
    loads_from_tensions,
    tendon_tensions_g,
)

__all__ = ["SectionJoints", "SectionState", "joints_from_description", "relaxed_state",
           "step_sections", "move_sections", "check_refine_g", "check_locate_g"]

_FIXED_POINT_ITER = 8
_FIXED_POINT_TOL_DEG = 1e-7


@dataclass(frozen=True)
class SectionJoints:
    """The joints of ``batch`` robots of one description: one :class:`JointSet` per section
    (its joints robot by robot), the layout, and the capstan coefficients ``mu``
    ``(B, S, 2, J)`` of one trial."""

    layout: SectionLayout
    jsets: tuple[JointSet, ...]
    mu: np.ndarray
    batch: int


@dataclass(frozen=True)
class SectionState:
    """Angles ``theta_deg`` (B, J), actuator tensions ``act_g`` (B, S, 2), tendon motion
    ``haul`` (B, S, 2) over the last increment, the tendon tensions at the joints
    ``tension_g`` (B, S, 2, J) and slipped flags (B, J) after an increment."""

    theta_deg: np.ndarray
    act_g: np.ndarray
    haul: np.ndarray
    tension_g: np.ndarray
    slipped: np.ndarray


def joints_from_description(desc: RobotDescription, params: TwinParams | None = None, *,
                            propagation: PropagationParams | None = None,
                            noise: NoiseModel = NOISE_FREE, rng: np.random.Generator | None = None,
                            batch: int = 1) -> SectionJoints:
    """Draw the joints of ``batch`` robots (trial scatter from ``noise`` and ``propagation``).

    Every section uses ``params`` (default: the shipped calibration) with its tendon arm and
    its units' stop; its joints take the as-built factors of a chain of its size. The
    multi-section twin has no assembly scatter: a ``noise`` with
    ``assembly_clearance_sd_deg`` > 0 (``REASSEMBLED_NOISE``) is refused.
    """
    if noise.assembly_clearance_sd_deg > 0:
        raise DataError("the multi-section twin has no assembly scatter: noise "
                        f"assembly_clearance_sd_deg={noise.assembly_clearance_sd_deg:g} must be 0 "
                        "(noise 'default' or 'none')")
    p = shipped_twin_params() if params is None else params
    prop = PropagationParams() if propagation is None else propagation
    layout = layout_from_description(desc)
    b = int(batch)
    if b < 1:
        raise DataError(f"batch must be >= 1, got {batch!r}")
    gen = rng if rng is not None else np.random.default_rng(0)
    jsets = []
    for sec in desc.sections:
        sc = scatter_from_noise(noise, gen, b * sec.n_units)
        pj = p.with_values(arm_mm=sec.hole_radius_mm, max_bend_deg=sec.unit.max_bend_deg,
                           tension_loss_per_unit=0.0)
        jsets.append(joint_set_from_params(pj, [sec.n_units] * b, friction_mult=sc.friction,
                                           rod_mult=sc.rod, clearance_mult=sc.clearance))
    mu = prop.mu_draw(rng, (b, layout.n_sections, 2, layout.n_joints))
    return SectionJoints(layout, tuple(jsets), mu, b)


def _settle_all(joints: SectionJoints, theta0: np.ndarray, m_t: np.ndarray,
                normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    theta = np.empty_like(theta0)
    slipped = np.zeros(theta0.shape, bool)
    for j, js in enumerate(joints.jsets):
        sl = joints.layout.section_slice(j)
        shape = theta0[:, sl].shape
        th, sp = settle(js, theta0[:, sl].reshape(-1), m_t[:, sl].reshape(-1),
                        normal[:, sl].reshape(-1))
        theta[:, sl] = th.reshape(shape)
        slipped[:, sl] = sp.reshape(shape)
    return theta, slipped


def step_sections(joints: SectionJoints, state: SectionState, act_g: np.ndarray,
                  clamp: np.ndarray | None = None) -> SectionState:
    """Apply actuator tensions ``act_g`` (B, S, 2) [gf] and let every joint settle.

    The tendons move as they moved over the last increment (``state.haul``; at rest, and
    for one increment when their motion reverses, they stick); the angles and the capstan
    factors, which depend on them, are iterated to a fixed point. ``clamp`` (B, J): joints
    held straight (a rigid sleeve over them, as in a section's calibration).
    """
    lay = joints.layout
    act = np.asarray(act_g, float)
    theta = state.theta_deg
    slipped = np.zeros(theta.shape, bool)
    tension = state.tension_g
    for _ in range(_FIXED_POINT_ITER):
        tension = tendon_tensions_g(lay, act, theta, state.haul, joints.mu, state.tension_g)
        m_t, normal = loads_from_tensions(lay, tension)
        new, slipped = _settle_all(joints, state.theta_deg, m_t, normal)
        if clamp is not None:
            new = np.where(clamp, 0.0, new)
        done = np.max(np.abs(new - theta), initial=0.0) < _FIXED_POINT_TOL_DEG
        theta = new
        if done:
            break
    tension = tendon_tensions_g(lay, act, theta, state.haul, joints.mu, state.tension_g)
    haul = haul_from_motion(lay, theta - state.theta_deg)
    haul = np.where(haul * state.haul < 0, 0.0, haul)  # a reversing tendon sticks first
    return SectionState(theta, act, haul, tension, slipped)


def relaxed_state(joints: SectionJoints, act_g: np.ndarray,
                  clamp: np.ndarray | None = None) -> SectionState:
    """Straight joints settled under ``act_g`` (B, S, 2), every tendon at rest."""
    b, lay = joints.batch, joints.layout
    act = np.broadcast_to(np.asarray(act_g, float), (b, lay.n_sections, 2)).copy()
    haul = np.zeros((b, lay.n_sections, 2))
    tension = tendon_tensions_g(lay, act, np.zeros((b, lay.n_joints)), haul, joints.mu)
    start = SectionState(np.zeros((b, lay.n_joints)), act, haul, tension,
                         np.zeros((b, lay.n_joints), bool))
    return step_sections(joints, start, act, clamp)


def _take_rows(joints: SectionJoints, rows: np.ndarray) -> SectionJoints:
    """The robots ``rows`` of a batch (their joints, in the same order)."""
    jsets = []
    for j, js in enumerate(joints.jsets):
        n = joints.layout.units_per_section[j]
        per_joint = {fl.name: np.asarray(getattr(js, fl.name)).reshape(joints.batch, n)[rows]
                     .reshape(-1) for fl in fields(js)
                     if isinstance(getattr(js, fl.name), np.ndarray)}
        jsets.append(replace(js, **per_joint))
    return SectionJoints(joints.layout, tuple(jsets), joints.mu[rows], len(rows))


def _state_rows(state: SectionState, rows: np.ndarray) -> SectionState:
    return SectionState(*(getattr(state, fl.name)[rows] for fl in fields(state)))


def _where_rows(pick: np.ndarray, a: SectionState, b: SectionState) -> SectionState:
    """Row by row, ``a`` where ``pick`` (R,) else ``b``."""
    def mix(x: np.ndarray, y: np.ndarray) -> np.ndarray:
        return np.where(pick.reshape((-1,) + (1,) * (x.ndim - 1)), x, y)
    return SectionState(*(mix(getattr(a, fl.name), getattr(b, fl.name)) for fl in fields(a)))


def _located_step(joints: SectionJoints, state: SectionState, act_g: np.ndarray,
                  plain: SectionState, clamp: np.ndarray | None, locate_g: float
                  ) -> SectionState:
    """The increment from ``state`` to ``act_g`` with each slip located (``plain``: the
    increment taken whole; its rows in which nothing slipped are kept as they are).

    In every row that slipped (all such rows together), the fraction ``u`` of the rest of the
    increment at which the first joint breaks away is bracketed by probing ``locate_g``, twice,
    four times ... that [gf] of tension travel (a joint that slips again at once costs one
    probe, as a sub-increment of ``locate_g`` would) and bisected until the bracket is at most
    ``locate_g``; the row is stepped to the bracket's slipping end (the slip happens there) and
    the rest of the increment is taken the same way, ending with a probe at its end.
    """
    out = {fl.name: getattr(plain, fl.name).copy() for fl in fields(plain)}
    idx = np.flatnonzero(plain.slipped.any(axis=1))
    sj = _take_rows(joints, idx)
    cur, end = _state_rows(state, idx), _state_rows(plain, idx)
    act = act_g[idx]
    cl = None if clamp is None else clamp[idx]

    def at(u: np.ndarray) -> SectionState:
        load = np.where(u[:, None, None] >= 1.0, act, cur.act_g + u[:, None, None] * delta)
        return step_sections(sj, cur, load, cl)

    while idx.size:
        delta = act - cur.act_g
        travel = np.max(np.abs(delta).reshape(len(idx), -1), axis=1)
        lo, hi = np.zeros(len(idx)), np.ones(len(idx))
        at_hi, at_lo = end, end  # the states at ``hi`` (a joint slips in it) and at ``lo``
        known = end.slipped.any(axis=1)  # the rows known to slip at u = 1 (the first round)
        reach = locate_g / np.maximum(travel, locate_g)  # probe at locate_g, 2 locate_g, ...
        gallop = ~known | (reach < 1.0)
        while gallop.any():
            u = np.where(gallop, reach, hi)
            probe = at(u)
            slip = gallop & probe.slipped.any(axis=1)
            quiet = gallop & ~slip
            hi, lo = np.where(slip, u, hi), np.where(quiet, u, lo)
            at_hi, at_lo = _where_rows(slip, probe, at_hi), _where_rows(quiet, probe, at_lo)
            reach = np.minimum(2.0 * reach, 1.0)
            gallop = quiet & (u < 1.0) & ~(known & (reach >= 1.0))
        wide = (lo < 1.0) & (travel * (hi - lo) > locate_g)
        while wide.any():
            mid = 0.5 * (lo + hi)
            probe = at(mid)
            slip = wide & probe.slipped.any(axis=1)
            hi, lo = np.where(slip, mid, hi), np.where(wide & ~slip, mid, lo)
            at_hi = _where_rows(slip, probe, at_hi)
            wide = travel * (hi - lo) > locate_g
        done = (hi >= 1.0) | (lo >= 1.0)  # the end reached: slipping into it, or quietly
        last = _where_rows(lo >= 1.0, at_lo, at_hi)
        for fl in fields(plain):
            out[fl.name][idx[done]] = getattr(last, fl.name)[done]
        go = np.flatnonzero(~done)
        idx, act = idx[go], act[go]
        sj = _take_rows(sj, go)
        cl = None if cl is None else cl[go]
        cur = _state_rows(at_hi, go)
        end = SectionState(cur.theta_deg, act, cur.haul, cur.tension_g,
                           np.zeros_like(cur.slipped))  # the end: not yet known to slip
    return SectionState(**out)


def move_sections(joints: SectionJoints, state: SectionState, act_g: np.ndarray, *,
                  step_g: float = 1.0, clamp: np.ndarray | None = None,
                  refine_g: float | None = None, locate_g: float | None = None
                  ) -> SectionState:
    """Move every tension from ``state.act_g`` to ``act_g`` along a straight line, in
    increments of at most ``step_g`` [gf] in every tension.

    ``refine_g`` (opt-in; default None: every increment as it is): an increment in which a
    joint slips is redone from its start in sub-increments of at most ``refine_g`` [gf], so
    each slip breaks away within ``refine_g`` of its threshold instead of within ``step_g``
    (the end states converge as the increments shrink, ``docs/multisection.md``, "The twin's
    increments"); quiet increments keep ``step_g``. It must lie in (0, ``step_g``], as in
    the sweeps (:func:`~bendmap.twin.section_sweeps.section_sweeps_from_twin`) and the twin
    (:class:`~bendmap.twin.section_robot.MultiSectionTwin`).

    ``locate_g`` (opt-in, default None; not with ``refine_g``): in an increment in which a
    joint slips, each robot that slipped searches the fraction of the increment at which its
    first joint breaks away, to within ``locate_g`` [gf] of tension travel, is stepped there
    (the slip happens) and moved on over the rest of the increment, each further slip located
    the same way (``docs/multisection.md``, "Locating the slips"). It must lie in
    (0, ``step_g``].
    """
    if not step_g > 0:
        raise DataError(f"step_g must be > 0, got {step_g!r}")
    check_refine_g(refine_g, step_g)
    check_locate_g(locate_g, step_g, refine_g)
    target = np.broadcast_to(np.asarray(act_g, float), state.act_g.shape)
    start = state.act_g
    k = max(1, int(np.ceil(np.max(np.abs(target - start), initial=0.0) / step_g)))
    for f in np.arange(1, k + 1) / k:
        new = step_sections(joints, state, start + f * (target - start), clamp)
        if refine_g is not None and refine_g < step_g and new.slipped.any():
            new = move_sections(joints, state, new.act_g, step_g=refine_g, clamp=clamp)
        elif locate_g is not None and new.slipped.any():
            new = _located_step(joints, state, new.act_g, new, clamp, locate_g)
        state = new
    return state


def check_refine_g(refine_g: float | None, step_g: float) -> None:
    """DataError unless ``refine_g`` is None or in (0, ``step_g``] g: the one rule of
    :func:`move_sections`, the sweeps and :class:`~bendmap.twin.section_robot.MultiSectionTwin`
    (a larger value would never refine)."""
    if refine_g is not None and not 0 < refine_g <= step_g:
        raise DataError(f"refine_g must be in (0, step_g = {step_g:g}] g (or None), got "
                        f"{refine_g!r}")


def check_locate_g(locate_g: float | None, step_g: float, refine_g: float | None) -> None:
    """DataError unless ``locate_g`` is None or in (0, ``step_g``] g, without ``refine_g``."""
    if locate_g is None:
        return
    if isinstance(locate_g, bool) or not 0 < locate_g <= step_g:
        raise DataError(f"locate_g must be in (0, step_g = {step_g:g}] g (or None), got "
                        f"{locate_g!r}")
    if refine_g is not None:
        raise DataError(f"locate_g={locate_g:g} and refine_g={refine_g:g} were both given: "
                        "choose one (locate_g locates each slip, refine_g sub-steps uniformly)")
