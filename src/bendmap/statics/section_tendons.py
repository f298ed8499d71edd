"""The tendons' stuck tensions along a commanded ramp: a quasi-static simulation in the
composed map's own forward (``docs/history/multisection.md``, issue 12's ninth pass).

:func:`~bendmap.statics.section_release.theta_from_history` follows a ramp with a play
operator on every joint's angle, but takes every tendon on the edge of its capstan band that
its direction on the ramp from ``T_s = T_l`` says (:func:`~bendmap.statics.section_chain.
ramp_directions`). A tendon whose path does not move sticks in the holes instead (the twin:
:func:`bendmap.twin.propagation.tendon_tensions_g`): it keeps its last tension, clipped into
the band. Here, per sub-step ``k`` of the ramp and per pair ``i`` at the entry of every
section ``j`` it crosses (``W`` the wrap proximal of that entry [rad])::

    lower = T_act,k exp(-mu W),   upper = T_act,k exp(+mu W)
    T_k   = lower (hauled in) | upper (paid out) | clip(T_k-1, lower, upper) (at rest)

each tendon's direction that of the moment change over the sub-step
(:func:`~bendmap.statics.section_chain.ramp_directions` of the change: on a ramp from
``T_s = T_l`` the old rule), then one corrector pass in which a tendon is at rest where its
path's bend did not change in the first, or where the predictor reversed the tendon's last
motion and the path moved the other way (a falling T_s whose joints friction holds; the
twin's reversing tendon sticks too); one without a moment change takes its path's motion.
The corrector does not reverse a direction, nor stop one that continues its last motion:
across a unit's onset the map's angles jump within a sub-step, and the sign of that jump is
not the tendon's last motion. Inside a section a pair is scaled from the calibration's
pattern as in :mod:`bendmap.statics.section_pass` (a tendon at rest with the pattern of its
last motion),
and every joint's angle is its previous angle clipped into the band between its bending and
releasing branch at the loads it carries, from the base outward, so that the wraps are those
of the angles held. Units: tensions [gf], angles [deg], wraps [rad].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bendmap.statics.section_chain import ramp_directions
from bendmap.statics.section_pass import unit_theta
from bendmap.statics.section_release import SectionsRelease, ramp_from_schedule, readonly_floats

Floats = NDArray[np.float64]

__all__ = ["TendonRamp", "band_from_entry", "haul_from_dtheta", "step_with_tendons",
           "ramp_with_tendons", "theta_after_ramp_tendons"]

_DEG = np.pi / 180.0
#: A path whose bend changes less than this over a sub-step is at rest [deg].
MOVE_TOL_DEG = 1e-6


@dataclass(frozen=True)
class TendonRamp:
    """A ramp followed sub-step by sub-step: angles ``theta_deg`` (N, Q, J) [deg], each
    pair's T_s / T_l tension at every section's entry ``entry_ts_g`` / ``entry_tl_g``
    (N, Q, S_pair, S_section) [gf] (NaN where the pair does not cross the section) and the
    T_s tendons' motion ``haul`` (N, Q, S) (+1 hauled in, -1 paid out, 0 at rest; the T_l
    tendon the other way)."""

    theta_deg: Floats
    entry_ts_g: Floats
    entry_tl_g: Floats
    haul: Floats

    def __post_init__(self) -> None:
        for name in ("theta_deg", "entry_ts_g", "entry_tl_g", "haul"):
            object.__setattr__(self, name, readonly_floats(getattr(self, name)))


def band_from_entry(act_g: Floats, prev_g: Floats, h: Floats, mu: float, wrap: Floats
                    ) -> Floats:
    """A tendon's tension at a section's entry [gf] (module docstring): ``act_g`` (Q, P) its
    actuator, ``prev_g`` (Q, P) its last tension there (NaN: none, the actuator's), ``h``
    (Q, P) its motion (+1 hauled in), ``wrap`` (Q,) the wrap proximal of the entry [rad]."""
    e = np.exp(mu * wrap)[:, None]
    lower, upper = act_g / e, act_g * e
    stuck = np.clip(np.where(np.isnan(prev_g), act_g, prev_g), lower, upper)
    return np.where(h > 0, lower, np.where(h < 0, upper, stuck)) + 0.0 * h


def haul_from_dtheta(starts: Floats, dtheta: Floats) -> Floats:
    """Motion (Q, S) of every pair's T_s tendon from the joints' change ``dtheta`` (Q, J)
    [deg]: the sign of its path's bend change (sections ``i`` .. base), 0 below
    :data:`MOVE_TOL_DEG`."""
    bends = np.add.reduceat(np.nan_to_num(dtheta), np.asarray(starts), axis=1)
    path = np.cumsum(bends[:, ::-1], axis=1)[:, ::-1]
    return np.where(np.abs(path) > MOVE_TOL_DEG, np.sign(path), 0.0)


def _section_loads(arm: Floats, mu: float, ets: Floats, etl: Floats, h: Floats, c: Floats,
                   w: Floats) -> tuple[Floats, Floats]:
    """Moment [gf mm] and normal force [gf] (Q,) of the pairs (Q, P) with entry tensions
    ``ets``, ``etl`` at a joint ``w`` [rad] inside the section (scaling ``exp(-mu (h - c) w)``
    on T_s, its inverse on T_l)."""
    f = np.exp(-mu * (h - c[:, None]) * w[:, None])
    return (arm * (ets * f - etl / f)).sum(1), (ets * f + etl / f).sum(1)


def step_with_tendons(rel: SectionsRelease, tl: Floats, ts: Floats, h: Floats,
                      h_in: Floats, theta0: Floats, ets0: Floats, etl0: Floats
                      ) -> tuple[Floats, Floats, Floats]:
    """One sub-step to tensions ``tl``, ``ts`` (Q, S) [gf] at the tendons' motion ``h``
    (Q, S), from the angles ``theta0`` (Q, J) [deg] and entry tensions ``ets0``, ``etl0``
    (Q, S, S) [gf]: the angles (Q, J) held (every joint's previous angle clipped into its
    bending / releasing band, base outward) and the new entry tensions. ``h_in`` (Q, S): the
    direction whose pattern a pair keeps inside a section (a tendon that stops keeps the
    profile of its last motion). NaN where the map has no answer (the joint keeps its angle
    for the wraps)."""
    ch = rel.smap.chain
    arm, mu, maps = np.asarray(ch.arm_mm, float), ch.mu, ch.joint_maps()
    q, n_s = ts.shape
    theta, ets, etl = np.full_like(theta0, np.nan), np.full_like(ets0, np.nan), \
        np.full_like(etl0, np.nan)
    wrap = np.zeros(q)
    for j in range(n_s - 1, -1, -1):
        p = j + 1
        ets[:, :p, j] = band_from_entry(ts[:, :p], ets0[:, :p, j], h[:, :p], mu, wrap)
        etl[:, :p, j] = band_from_entry(tl[:, :p], etl0[:, :p, j], -h[:, :p], mu, wrap)
        entry = wrap.copy()
        c = np.sign(_section_loads(arm[:p], mu, ets[:, :p, j], etl[:, :p, j], h_in[:, :p],
                                   np.zeros(q), np.zeros(q))[0])
        for m in range(ch.starts[j] + len(ch.units[j]) - 1, ch.starts[j] - 1, -1):
            mom, nor = _section_loads(arm[:p], mu, ets[:, :p, j], etl[:, :p, j], h_in[:, :p],
                                      c, wrap - entry)
            ts_eq, tl_eq = (nor + mom / arm[j]) / 2, (nor - mom / arm[j]) / 2
            lo, d = np.minimum(ts_eq, tl_eq), ts_eq - tl_eq
            th_b = np.sign(d) * unit_theta(maps[m], lo, np.maximum(ts_eq, tl_eq))
            b = rel.branches[m]
            lower = np.where(th_b > 0, th_b, np.minimum(th_b, -b.theta_from_excess(lo, -d)))
            upper = np.where(th_b < 0, th_b, np.maximum(th_b, b.theta_from_excess(lo, d)))
            known = np.isfinite(th_b)
            held = np.clip(theta0[:, m], np.nan_to_num(lower), np.nan_to_num(upper))
            theta[:, m] = np.where(known, held, np.nan)
            wrap = wrap + _DEG * np.abs(np.where(known, held, theta0[:, m]))
    return theta, ets, etl


def ramp_with_tendons(rel: SectionsRelease, tl0: Floats, ts0: Floats, theta0: Floats,
                      tl: Floats, ts: Floats, n_sub: int, ets0: Floats | None = None,
                      etl0: Floats | None = None, haul0: Floats | None = None) -> TendonRamp:
    """Follow the straight ramp in ``n_sub`` sub-steps from tensions ``tl0``, ``ts0``
    (S, or Q, S) [gf], angles ``theta0`` (J, or Q, J) [deg] and entry tensions ``ets0``,
    ``etl0`` (Q, S, S) [gf] (default none: a tendon at rest starts at its actuator's,
    clipped into its band) to each row of ``tl``, ``ts`` (Q, S) (module docstring).
    ``haul0`` (Q, S): every pair's last motion before the ramp (default: its direction on
    the ramp from ``T_s = T_l`` to ``tl0``, ``ts0``)."""
    q, n_s = ts.shape
    starts = np.asarray(rel.smap.chain.starts)
    tl0, ts0 = np.broadcast_to(tl0, ts.shape), np.broadcast_to(ts0, ts.shape)
    th = np.array(np.broadcast_to(np.asarray(theta0, float), (q, rel.n_joints)))
    nan = np.full((q, n_s, n_s), np.nan)
    e_s = nan if ets0 is None else np.asarray(ets0, float)
    e_l = nan if etl0 is None else np.asarray(etl0, float)
    path_tl, path_ts = ramp_from_schedule(tl0, tl, n_sub), ramp_from_schedule(ts0, ts, n_sub)
    out: list[tuple[Floats, Floats, Floats, Floats]] = []
    prev_tl, prev_ts = tl0, ts0
    last = (ramp_directions(rel.smap.chain, tl0, ts0) if haul0 is None  # last motion
            else np.array(np.broadcast_to(haul0, (q, n_s)), float))
    for k in range(n_sub):
        a_tl, a_ts = path_tl[k], path_ts[k]
        h = ramp_directions(rel.smap.chain, a_tl - prev_tl, a_ts - prev_ts)  # predictor
        last = np.where(last == 0, h, last)
        th_new, s1, l1 = step_with_tendons(rel, a_tl, a_ts, h, np.where(h == 0, last, h), th,
                                           e_s, e_l)
        moved = haul_from_dtheta(starts, th_new - th)  # corrector: a path at rest sticks
        h_c = np.where(moved == 0, 0.0, np.where(h == 0, moved, np.where(
            (moved == h) | (h == last), h, 0.0)))
        if np.array_equal(h_c, h):  # the same directions: the same pass
            e_s, e_l = s1, l1
        else:
            h = h_c
            th_new, e_s, e_l = step_with_tendons(rel, a_tl, a_ts, h, np.where(h == 0, last, h),
                                                 th, e_s, e_l)
        last = np.where(h == 0, last, h)
        th = np.where(np.isfinite(th_new), th_new, th)
        out.append((th_new, e_s, e_l, h))
        prev_tl, prev_ts = a_tl, a_ts
    return TendonRamp(*(np.stack([o[i] for o in out]) for i in range(4)))


def theta_after_ramp_tendons(rel: SectionsRelease, tl0: Floats, ts0: Floats, theta0: Floats,
                             tl: Floats, ts: Floats, n_sub: int) -> Floats:
    """Angles (Q, J) [deg] after the ramp of :func:`ramp_with_tendons` (its last row; NaN
    where the map has no answer): the stuck-tension counterpart of
    :func:`~bendmap.statics.section_release.theta_after_ramp`."""
    return ramp_with_tendons(rel, tl0, ts0, theta0, tl, ts, n_sub).theta_deg[-1]
