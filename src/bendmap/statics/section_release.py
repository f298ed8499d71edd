"""Releasing branches of a multi-section map and its history-aware forward (``docs/planning.md``).

A composed :class:`~bendmap.statics.sections.SectionsMap` holds bending branches only: the angle
a joint takes when its load is raised from rest. A joint with friction holds any angle between
its bending branch and its releasing branch at the same load (the paper's Figures 6-8: a falling
T_s leaves the unit bent until the releasing branch is reached). So the angle after a change of
load is the previous angle clipped into that band (a play operator, per joint):

    theta <- clip(theta, lower, upper)
    lower = theta_b where theta_b > 0, else min(theta_b, -r(-d))
    upper = theta_b where theta_b < 0, else max(theta_b, r(d))

``theta_b`` the composed bending forward (signed), ``d = T_s,eq - T_l,eq`` the joint's equivalent
pair's excess [gf] (the loads of Eq. 2 at its section's entry, as the composed map takes them)
and ``r(d) = clip(rest + slope d, 0, max)`` the releasing branch, near linear, per unit and
``T_l`` level (:class:`ReleaseBranch`, fitted from the release half of the section sweeps; the
level is interpolated at ``min(T_l,eq, T_s,eq)``). In the bending branch's dead band
(``theta_b = 0``) the band is ``[-r(-d), r(d)]``.
A schedule is followed in sub-steps along the straight line between commands (as the twin and
the bench ramp), so the load path inside a step counts too (a joint bent at a low normal force
stays bent when the force grows).

Units: tensions [gf], angles [deg].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bendmap.errors import DataError
from bendmap.naming import unit_names
from bendmap.statics.section_chain import SectionChain, theta_from_chain
from bendmap.statics.sections import SectionsMap
from bendmap.sweeps.sections import section_sweeps, units_per_section_of
from bendmap.sweeps.table import Sweeps

Floats = NDArray[np.float64]

__all__ = ["ReleaseBranch", "SectionsRelease", "release_branch_from_sweeps",
           "sections_release_from_sweeps", "excess_from_tensions", "theta_band_from_tensions",
           "theta_from_history", "theta_after_ramp", "ramp_from_schedule", "readonly_floats"]

_RELEASED_DEG = 0.5  # a release sample counts once this far below the branch's top [deg]
_DEG = np.pi / 180.0


def readonly_floats(a: Floats) -> Floats:
    """A read-only float copy of ``a`` (the frozen results of the sections' history models)."""
    out = np.array(a, float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class ReleaseBranch:
    """One unit's releasing branch, one row per T_l level.

    Attributes
    ----------
    levels_g : ndarray (L,)
        T_l levels [gf], increasing.
    rest_deg : ndarray (L,)
        Angle left when T_s is back at T_l [deg].
    slope_deg_per_g : ndarray (L,)
        Slope of the angle over ``T_s - T_l`` on the released part [deg/gf], >= 0.
    max_deg : ndarray (L,)
        Top of the branch (the stop, or where the release starts) [deg].
    """

    levels_g: Floats
    rest_deg: Floats
    slope_deg_per_g: Floats
    max_deg: Floats

    def __post_init__(self) -> None:
        arrs = [np.asarray(getattr(self, f), float) for f in
                ("levels_g", "rest_deg", "slope_deg_per_g", "max_deg")]
        if len({a.shape for a in arrs}) != 1 or arrs[0].ndim != 1 or not len(arrs[0]):
            raise DataError("ReleaseBranch: levels_g, rest_deg, slope_deg_per_g and max_deg "
                            "must be 1-D arrays of one length")
        if not all(np.isfinite(a).all() for a in arrs) or (np.diff(arrs[0]) <= 0).any():
            raise DataError(f"ReleaseBranch: levels_g must be finite and increasing, got "
                            f"{arrs[0].tolist()}")
        if (arrs[2] < 0).any():
            raise DataError(f"ReleaseBranch: slope_deg_per_g must be >= 0, got {arrs[2].tolist()}")
        for f, a in zip(("levels_g", "rest_deg", "slope_deg_per_g", "max_deg"), arrs,
                        strict=True):
            object.__setattr__(self, f, readonly_floats(a))

    def theta_from_excess(self, lo_g: Floats, excess_g: Floats) -> Floats:
        """``clip(rest + slope * excess, 0, max)`` at the level ``lo_g`` (clipped into the
        levels, interpolated linearly) [deg]; ``excess_g = T_s - T_l`` [gf], any sign."""
        lv = self.levels_g
        x = np.clip(lo_g, lv[0], lv[-1])
        rest, slope, top = (np.interp(x, lv, a) for a in
                            (self.rest_deg, self.slope_deg_per_g, self.max_deg))
        return np.clip(rest + slope * excess_g, 0.0, top)


def release_branch_from_sweeps(sweeps: Sweeps, n_units: int, unit: str) -> ReleaseBranch:
    """Fit one unit's releasing branch from the ``release`` rows of a plain sweep table.

    Per T_l level: ``max`` the median top of its sweeps, ``rest`` the median angle of each
    sweep's last sample (T_s back at T_l), ``slope`` the least-squares slope through ``rest``
    of the samples more than 0.5 deg below the top (0 when the unit never released: then
    ``rest`` is at the top and the unit stays bent). Raises :class:`DataError` without
    release rows of that unit.
    """
    m = sweeps.mask(n_units=n_units, unit=unit, direction="release")
    if not m.any():
        raise DataError(f"{sweeps.source}: no release sweeps of n_units={n_units}, unit={unit}")
    part = sweeps.take(m)
    rows: list[tuple[float, float, float, float]] = []
    for tl in np.unique(part.tl_g):
        lvl = part.take(part.tl_g == tl)
        rests, tops = [], []
        th_all, ex_all = [], []
        for sid in np.unique(lvl.sweep_id):
            one = lvl.take(lvl.sweep_id == sid)
            order = np.argsort(one.sample)
            th, ts = one.theta_deg[order], one.ts_g[order]
            rests.append(float(th[-1]))
            tops.append(float(np.max(th)))
            th_all.append(th)
            ex_all.append(ts - tl)
        rest, top = float(np.median(rests)), float(np.median(tops))
        th, ex = np.concatenate(th_all), np.concatenate(ex_all)
        use = (th < top - _RELEASED_DEG) & (ex > 0)
        slope = 0.0
        if use.any():
            slope = max(0.0, float(np.sum((th[use] - rest) * ex[use]) / np.sum(ex[use] ** 2)))
        rows.append((float(tl), min(rest, top), slope, top))
    a = np.array(rows)
    return ReleaseBranch(a[:, 0], a[:, 1], a[:, 2], a[:, 3])


@dataclass(frozen=True, eq=False)
class SectionsRelease:
    """A composed map with a releasing branch per joint (distal first).

    ``onset_shift`` (default 0) perturbs :meth:`forward_free` only (its joints slip earlier
    for > 0; :class:`~bendmap.statics.section_chain.SectionChain`): a planner's view of a robot
    with less or more joint friction than the map's. It is not written to a map file.
    """

    smap: SectionsMap
    branches: tuple[ReleaseBranch, ...]
    onset_shift: float = 0.0

    def __post_init__(self) -> None:
        n = sum(self.smap.units_per_section)
        if not -0.5 < self.onset_shift < 0.5:
            raise DataError(f"SectionsRelease: onset_shift={self.onset_shift!r} is outside "
                            "-0.5..0.5")
        if len(self.branches) != n:
            raise DataError(f"SectionsRelease: {len(self.branches)} releasing branches for a "
                            f"map of {n} units")
        units, chains = self.smap.chain.units, []
        for free in range(1, n + 1):  # the chain of the distal ``free`` joints
            secs, left = [], free
            for u in units:
                if left <= 0:
                    break
                secs.append(u[:left])
                left -= len(u)
            chains.append(SectionChain(tuple(secs), self.smap.arm_mm[:len(secs)], self.smap.mu,
                                       self.smap.calibration_wrap, units[:len(secs)],
                                       float(self.onset_shift)))
        object.__setattr__(self, "_free_chains", tuple(chains))

    @property
    def n_joints(self) -> int:
        return len(self.branches)

    def forward(self, tl_g: object, ts_g: object, *, errors: str = "raise") -> object:
        """The composed map's forward (:meth:`SectionsMap.forward`), so that map-only
        planners take this object too."""
        return self.smap.forward(tl_g, ts_g, errors=errors)  # type: ignore[arg-type]

    def forward_free(self, tl: Floats, ts: Floats, n_free: int | None = None) -> Floats:
        """The composed bending forward (Q, J) [deg] at tensions (Q, S) [gf] with only the
        distal ``n_free`` joints free and the others held straight (the channel): their angles
        are 0 and they wrap no tendon (``SectionsMap.forward`` lets every joint bend). NaN where
        the map has no answer."""
        n = self.n_joints if n_free is None else int(n_free)
        if not 0 <= n <= self.n_joints:
            raise DataError(f"n_free={n_free!r} is outside 0..{self.n_joints}")
        out = np.zeros((len(tl), self.n_joints))
        if n:
            ch = self._free_chains[n - 1]  # type: ignore[attr-defined]
            out[:, :n] = theta_from_chain(ch, tl[:, :ch.n_sections], ts[:, :ch.n_sections])
        return out


def sections_release_from_sweeps(sweeps: Sweeps, smap: SectionsMap) -> SectionsRelease:
    """Every joint's releasing branch from the section sweeps (``experiment = section``)."""
    k = units_per_section_of(sweeps)
    if tuple(k) != smap.units_per_section:
        raise DataError(f"{sweeps.source}: sections of {k} units, the map has "
                        f"{smap.units_per_section}")
    out: list[ReleaseBranch] = []
    for j, n in enumerate(k):
        part = section_sweeps(sweeps, j)
        out.extend(release_branch_from_sweeps(part, n, u) for u in unit_names(n))
    return SectionsRelease(smap, tuple(out))


def excess_from_tensions(smap: SectionsMap, tl: Floats, ts: Floats, theta: Floats
                         ) -> tuple[Floats, Floats]:
    """Each joint's equivalent pair as the composed map takes it (every pair at its section's
    entry, capstan over the wraps of ``theta`` (Q, J) proximal of it, tendon directions from
    the sign of each path's bend): ``lo = min(T_l,eq, T_s,eq)`` and ``d = T_s,eq - T_l,eq``,
    both (Q, J) [gf], at tensions (Q, S) [gf]."""
    ch = smap.chain
    starts = np.asarray(ch.starts)
    sec = np.asarray(ch.section_of_joint)
    arm = np.asarray(ch.arm_mm, float)
    th = np.nan_to_num(theta)
    bends = np.add.reduceat(th, starts, axis=1)
    h = np.sign(np.cumsum(bends[:, ::-1], 1)[:, ::-1])  # (Q, S)
    absw = np.abs(th) * _DEG
    tail = np.cumsum(absw[:, ::-1], 1)[:, ::-1]  # wrap from joint m to the base
    n_j = th.shape[1]
    ends = np.append(starts[1:], n_j)  # first joint proximal of each section
    wrap = np.where(ends < n_j, tail[:, np.minimum(ends, n_j - 1)], 0.0)  # (Q, S) entry wraps
    f = np.exp(-ch.mu * h[:, :, None] * wrap[:, None, :])  # (Q, i, j)
    tri = np.triu(np.ones((len(arm), len(arm))))  # [i, j] = pair i crosses section j (i <= j)
    mom = np.einsum("qij,ij->qj", arm[None, :, None] * (ts[:, :, None] * f - tl[:, :, None] / f),
                    tri)
    nor = np.einsum("qij,ij->qj", ts[:, :, None] * f + tl[:, :, None] / f, tri)
    ts_eq, tl_eq = (nor + mom / arm) / 2, (nor - mom / arm) / 2
    return np.minimum(ts_eq, tl_eq)[:, sec], (ts_eq - tl_eq)[:, sec]


def theta_band_from_tensions(rel: SectionsRelease, tl: Floats, ts: Floats,
                             n_free: int | None = None) -> tuple[Floats, Floats, Floats]:
    """The bending forward ``theta_b`` and the band ``lower``, ``upper`` every joint may hold
    (module docstring), each (Q, J) [deg], at tensions (Q, S) [gf], the distal ``n_free``
    joints free (:meth:`SectionsRelease.forward_free`; the others 0); NaN where the map has no
    answer."""
    theta_b = rel.forward_free(tl, ts, n_free)
    lo, d = excess_from_tensions(rel.smap, tl, ts, theta_b)
    up = np.stack([b.theta_from_excess(lo[:, m], d[:, m]) for m, b in enumerate(rel.branches)], 1)
    dn = np.stack([b.theta_from_excess(lo[:, m], -d[:, m]) for m, b in enumerate(rel.branches)],
                  1)
    lower = np.where(theta_b > 0, theta_b, np.minimum(theta_b, -dn))
    upper = np.where(theta_b < 0, theta_b, np.maximum(theta_b, up))
    free = np.arange(rel.n_joints) < (rel.n_joints if n_free is None else n_free)
    return theta_b, np.where(free, lower, 0.0), np.where(free, upper, 0.0)


def ramp_from_schedule(x0: Floats, x: Floats, n_sub: int) -> Floats:
    """Sub-steps (n_sub, ..., V) of the straight line from ``x0`` to ``x`` (..., V), ending
    at ``x``."""
    f = (np.arange(1, n_sub + 1) / n_sub).reshape((-1,) + (1,) * np.ndim(x))
    return np.asarray(x0)[None] + f * (np.asarray(x) - np.asarray(x0))[None]


def theta_from_history(rel: SectionsRelease, tl: Floats, ts: Floats, theta0: Floats,
                       n_free: int | None = None) -> Floats:
    """Angles (N, Q, J) [deg] along a path of tensions (N, Q, S) [gf] (every row a slow move
    from the one before), from the angles ``theta0`` (Q, J): the play operator of the module
    docstring, row by row. Only the distal ``n_free`` joints are free (the channel holds the
    others straight). One forward call for the whole path. Where the map has no answer a joint
    keeps its angle (NaN in the output)."""
    n, q, s = tl.shape
    _, lower, upper = theta_band_from_tensions(rel, tl.reshape(-1, s), ts.reshape(-1, s), n_free)
    lower, upper = lower.reshape(n, q, -1), upper.reshape(n, q, -1)
    out = np.empty_like(lower)
    th = np.asarray(theta0, float)
    for i in range(n):
        known = np.isfinite(lower[i]) & np.isfinite(upper[i])  # else the joint keeps its angle
        th = np.where(known, np.clip(th, np.nan_to_num(lower[i]), np.nan_to_num(upper[i])), th)
        out[i] = np.where(known, th, np.nan)
    return out


def theta_after_ramp(rel: SectionsRelease, tl0: Floats, ts0: Floats, theta0: Floats,
                     tl: Floats, ts: Floats, n_sub: int, n_free: int | None = None) -> Floats:
    """Angles (Q, J) [deg] after the straight ramp, in ``n_sub`` sub-steps, from tensions
    ``tl0``, ``ts0`` (S,) [gf] and angles ``theta0`` (J,) [deg] to each row of ``tl``, ``ts``
    (Q, S): the last row of :func:`theta_from_history` (NaN where the map has no answer)."""
    q = len(ts)
    th0 = np.broadcast_to(np.asarray(theta0, float), (q, rel.n_joints))
    path = theta_from_history(rel, ramp_from_schedule(np.broadcast_to(tl0, tl.shape), tl, n_sub),
                              ramp_from_schedule(np.broadcast_to(ts0, ts.shape), ts, n_sub),
                              th0, n_free)
    return path[-1]
