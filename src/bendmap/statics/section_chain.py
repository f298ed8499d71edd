"""The numerical core of :class:`bendmap.statics.sections.SectionsMap`: the composed chain.

A :class:`SectionChain` holds, once, what every query needs (the unit maps in joint order, the
arms, the section of every joint, plain-Python copies of the per-level bounds). Two paths
evaluate the same composed model (``docs/multisection.md``):

- :func:`theta_from_chain`: batched forward, (Q, S) tensions -> (Q, J) angles, one pass at
  the tendons' motion directions on the in-use ramp from ``T_s = T_l``
  (:func:`ramp_directions`, from the tensions alone), every pair at its section's entry and,
  inside the section, scaled from the calibration's pattern to its direction
  (:mod:`bendmap.statics.section_pass`).
- :func:`forward_jacobian_scalar`: one query in plain Python (no numpy call per joint), with
  the exact derivatives of every section's bend with respect to every section's T_s
  (forward-mode through the loads, the capstan factors and the wraps; the directions and
  the sections' sides held fixed, as they are piecewise constant). The inverse's Newton iteration runs on it.

Joints are numbered distal first; the passes run from the base outward (a joint needs only
the angles proximal to it). Units: tensions [gf], angles [deg], wraps [rad].
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bendmap.errors import DataError
from bendmap.statics.section_pass import first_stair_scalar, theta_from_pass
from bendmap.statics.section_wrap import pair_at_calibration_wrap
from bendmap.statics.unitmap import UnitMap

Floats = NDArray[np.float64]

__all__ = ["SectionChain", "ramp_directions", "theta_from_chain", "forward_jacobian_scalar",
           "start_ts_scalar", "theta_jacobian_from_chain"]

_DEG = math.pi / 180.0


@dataclass(frozen=True)
class _UnitTables:
    """Plain-Python per-level bounds of one unit map (the scalar path)."""

    levels: list[float]
    inv_dtl: list[float]
    ts_onset: list[float]
    onset: list[float]
    max: list[float]
    rest: list[float]


def _tables_of(um: UnitMap) -> _UnitTables:
    lv = um.levels_g.tolist()
    return _UnitTables(lv, (1.0 / np.diff(um.levels_g)).tolist(), um.ts_onset_g.tolist(),
                       um.theta_onset_deg.tolist(),
                       um.theta_max_deg.tolist(), um.theta_rest_deg.tolist())


@dataclass(frozen=True, eq=False)
class SectionChain:
    """Unit maps of every section (distal first), arms [mm] and the capstan ``mu`` [-].

    ``calibration_wrap``: take every joint's pair at its section's calibration wrap
    (:mod:`bendmap.statics.section_wrap`; the forward only); ``full_units``: every section's
    whole unit list when ``units`` holds only the distal units of some (a chain of the joints
    outside a channel), so that the calibration wrap counts the units inside too.
    ``onset_shift``: every joint's equivalent pair spread by ``(1 + s, 1 - s)`` (larger,
    smaller tension; after the calibration wrap): a joint slips earlier for ``s > 0``, later
    for ``s < 0``, as with less or more friction (a planner's perturbation; forward only).
    """

    units: tuple[tuple[UnitMap, ...], ...]
    arm_mm: tuple[float, ...]
    mu: float
    calibration_wrap: bool = False
    full_units: tuple[tuple[UnitMap, ...], ...] | None = None
    onset_shift: float = 0.0
    section_of_joint: tuple[int, ...] = field(init=False)
    starts: tuple[int, ...] = field(init=False)
    _tables: tuple[_UnitTables, ...] = field(init=False, repr=False)
    _proximal: tuple[tuple[UnitMap, ...], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        full = self.units if self.full_units is None else self.full_units
        if len(full) < len(self.units) or any(len(f) < len(u) for f, u in
                                              zip(full, self.units, strict=False)):
            raise DataError("SectionChain: full_units must hold every section's whole unit list")
        object.__setattr__(self, "_proximal", tuple(tuple(full[j][i + 1:]) for j, u in
                                                    enumerate(self.units) for i in range(len(u))))
        sec = tuple(j for j, u in enumerate(self.units) for _ in u)
        object.__setattr__(self, "section_of_joint", sec)
        object.__setattr__(self, "starts", tuple(np.cumsum((0,) + tuple(
            len(u) for u in self.units))[:-1].tolist()))
        object.__setattr__(self, "_tables", tuple(_tables_of(um) for u in self.units
                                                  for um in u))

    @property
    def n_sections(self) -> int:
        return len(self.units)

    @property
    def n_joints(self) -> int:
        return len(self.section_of_joint)

    def joint_maps(self) -> tuple[UnitMap, ...]:
        """The unit map of every joint, distal first."""
        return tuple(um for u in self.units for um in u)


# ----- batched ---------------------------------------------------------------------------
def ramp_directions(chain: SectionChain, tl: Floats, ts: Floats) -> Floats:
    """Direction ``h`` (Q, S) of every pair's T_s tendon (+1 hauled in, -1 paid out, 0 at
    rest; its T_l tendon the other way) on the in-use ramp from ``T_s = T_l`` to ``ts`` (Q, S)
    [gf]: the sign of the change of its path's bend, taken as the units' share of the moment
    change ``h_i = sign(sum_{k >= i} n_k D_k)``, ``D_k = sum_{i' <= k} a_i' (T_s,i' - T_l,i')``
    (every moment grows in proportion along the ramp). From the tensions alone: one pass."""
    arm = np.asarray(chain.arm_mm, float)
    n = np.array([len(u) for u in chain.units], float)
    d = np.cumsum(arm * (ts - tl), axis=1) * n
    return np.sign(np.cumsum(d[:, ::-1], axis=1)[:, ::-1])


def _passes(chain: SectionChain, tl: Floats, ts: Floats, jacobian: bool
            ) -> tuple[Floats, Floats]:
    """Angles (Q, J) and d theta / d T_s (Q, J, S, or (Q, J, 0) without ``jacobian``) at
    the ramp's tendon directions (:func:`ramp_directions`)."""
    args = (chain.joint_maps(), chain.section_of_joint, chain.arm_mm, chain.mu)
    hook = None
    if chain.calibration_wrap or chain.onset_shift:
        prox, mu, wrap, s = chain._proximal, chain.mu, chain.calibration_wrap, chain.onset_shift

        def hook(m: int, ts_eq: Floats, tl_eq: Floats, w: Floats) -> tuple[Floats, Floats]:
            if wrap:
                ts_eq, tl_eq = pair_at_calibration_wrap(prox[m], mu, ts_eq, tl_eq, w)
            if not s:
                return ts_eq, tl_eq
            pos = ts_eq >= tl_eq
            return (np.where(pos, ts_eq * (1 + s), ts_eq * (1 - s)),
                    np.where(pos, tl_eq * (1 - s), tl_eq * (1 + s)))

    return theta_from_pass(*args, tl, ts, ramp_directions(chain, tl, ts), jacobian, hook)


def theta_from_chain(chain: SectionChain, tl: Floats, ts: Floats) -> Floats:
    """Every joint's angle [deg] (Q, J) at tensions ``tl``, ``ts`` (Q, S) [gf]; NaN where a
    joint's equivalent pair is outside its section's calibrated levels."""
    return _passes(chain, tl, ts, False)[0]


def theta_jacobian_from_chain(chain: SectionChain, tl: Floats, ts: Floats
                              ) -> tuple[Floats, Floats, Floats]:
    """:func:`theta_from_chain` with the exact Jacobian: angles (Q, J) [deg], section bends
    (Q, S) [deg] and d bend / d T_s (Q, S, S) [deg/gf] (the scalar path's, batched)."""
    theta, dtheta = _passes(chain, tl, ts, True)
    starts = np.asarray(chain.starts)
    return theta, np.add.reduceat(theta, starts, axis=1), np.add.reduceat(dtheta, starts, axis=1)


# ----- one query, plain Python, with the Jacobian -------------------------------------------
def _solve_warm(um: UnitMap, j: int, w: float, ts: float, lo: float, hi: float,
                x: float) -> float:
    """theta in [lo, hi] with blend_ts = ts: bracketed Newton from ``x`` (a warm start)."""
    k = um.kernel
    x = min(max(x, lo), hi)
    for _ in range(100):
        a, da = k.level_ts_dts_scalar(j, x)
        b, db = k.level_ts_dts_scalar(j + 1, x)
        f = a + w * (b - a) - ts
        if f == 0:
            return x
        if f < 0:
            lo = x
        else:
            hi = x
        df = da + w * (db - da)
        xn = x - f / df if df > 0 else 0.5 * (lo + hi)
        if not lo <= xn <= hi:
            xn = 0.5 * (lo + hi)
        if abs(xn - x) <= 1e-10 or hi - lo <= 1e-10:
            return xn
        x = xn
    return x


def _unit_scalar(um: UnitMap, c: _UnitTables, tl: float, ts: float, guess: float
                 ) -> tuple[float, float, float]:
    """``(theta, dtheta/dtl, dtheta/dts)`` of one unit [deg, deg/gf]; NaN outside the levels."""
    if not c.levels[0] <= tl <= c.levels[-1] or not ts == ts:
        return math.nan, 0.0, 0.0
    k = um.kernel
    j, w = k.interval_scalar(tl)
    inv = c.inv_dtl[j]
    lo = c.onset[j] + w * (c.onset[j + 1] - c.onset[j])
    hi = c.max[j] + w * (c.max[j + 1] - c.max[j])
    if ts < k.blend_ts_scalar(j, w, lo):
        if ts >= c.ts_onset[j] + w * (c.ts_onset[j + 1] - c.ts_onset[j]):
            stair = first_stair_scalar(k, j, w, inv, lo, (c.onset[j + 1] - c.onset[j]) * inv, ts)
            if stair is not None:
                return stair
        return c.rest[j] + w * (c.rest[j + 1] - c.rest[j]), (c.rest[j + 1] - c.rest[j]) * inv, 0.0
    if ts >= k.blend_ts_scalar(j, w, hi):
        return hi, (c.max[j + 1] - c.max[j]) * inv, 0.0
    x = _solve_warm(um, j, w, ts, lo, hi, guess if guess == guess else 0.5 * (lo + hi))
    a, da = k.level_ts_dts_scalar(j, x)
    b, db = k.level_ts_dts_scalar(j + 1, x)
    slope = da + w * (db - da)  # dT_s/dtheta [gf/deg], > 0 on a monotone branch
    if not slope > 0:
        return x, 0.0, 0.0
    return x, -(b - a) * inv / slope, 1.0 / slope


def _side_scalar(arm: tuple[float, ...], mu: float, tl: list[float], ts: list[float],
                 h: list[float], j: int, entry: float) -> float:
    """:func:`~bendmap.statics.section_pass.section_side` of one query."""
    mom = 0.0
    for i in range(j + 1):
        f = math.exp(-mu * h[i] * entry)
        mom += arm[i] * (ts[i] * f - tl[i] / f)
    return 1.0 if mom > 0 else (-1.0 if mom < 0 else (0.0 if mom == 0 else math.nan))


def _pass_scalar(chain: SectionChain, tl: list[float], ts: list[float], h: list[float],
                 guess: list[float]) -> tuple[list[float], list[list[float]]]:
    """One base-outward pass of one query: angles (J,) and d theta / d ts (J, S)."""
    n_s, mu, arm = chain.n_sections, chain.mu, chain.arm_mm
    maps, tabs = chain.joint_maps(), chain._tables
    theta = [0.0] * chain.n_joints
    dtheta: list[list[float]] = [[0.0] * n_s for _ in range(chain.n_joints)]
    wrap, dwrap = 0.0, [0.0] * n_s
    entry, dentry, side = wrap, dwrap, 0.0
    for m in range(chain.n_joints - 1, -1, -1):
        j = chain.section_of_joint[m]
        if m == chain.n_joints - 1 or chain.section_of_joint[m + 1] != j:
            entry, dentry = wrap, list(dwrap)
            side = _side_scalar(arm, mu, tl, ts, h, j, entry)
        w = wrap - entry
        ts_eq = tl_eq = 0.0
        d_ts = [0.0] * n_s  # d ts_eq / d ts_k, and of tl_eq
        d_tl = [0.0] * n_s
        ce_s = ce_l = cw_s = cw_l = 0.0  # coefficients of dentry and of d(wrap - entry)
        for i in range(j + 1):
            f = math.exp(-mu * h[i] * entry - mu * (h[i] - side) * w)
            s, lt = ts[i] * f, tl[i] / f
            r = arm[i] / arm[j]
            ts_eq += 0.5 * ((1 + r) * s + (1 - r) * lt)
            tl_eq += 0.5 * ((1 - r) * s + (1 + r) * lt)
            d_ts[i] += 0.5 * (1 + r) * f
            d_tl[i] += 0.5 * (1 - r) * f
            # d s = s g, d l = -l g with g = -mu (h dW + (h - side) dw)
            gs = 0.5 * ((1 + r) * s - (1 - r) * lt)
            gl = 0.5 * ((1 - r) * s - (1 + r) * lt)
            ce_s -= mu * h[i] * gs
            ce_l -= mu * h[i] * gl
            cw_s -= mu * (h[i] - side) * gs
            cw_l -= mu * (h[i] - side) * gl
        for k in range(n_s):
            dw = dwrap[k] - dentry[k]
            d_ts[k] += ce_s * dentry[k] + cw_s * dw
            d_tl[k] += ce_l * dentry[k] + cw_l * dw
        if ts_eq >= tl_eq:
            th, f_lo, f_hi = _unit_scalar(maps[m], tabs[m], tl_eq, ts_eq, guess[m])
            sgn, d_lo, d_hi = (1.0 if ts_eq > tl_eq else 0.0), d_tl, d_ts
        else:
            th, f_lo, f_hi = _unit_scalar(maps[m], tabs[m], ts_eq, tl_eq, -guess[m])
            sgn, d_lo, d_hi = -1.0, d_ts, d_tl
        theta[m] = sgn * th
        dth = [sgn * (f_lo * d_lo[k] + f_hi * d_hi[k]) for k in range(n_s)]
        dtheta[m] = dth
        if th == th:
            a = 1.0 if theta[m] > 0 else (-1.0 if theta[m] < 0 else 0.0)
            wrap += abs(theta[m]) * _DEG
            dwrap = [dwrap[k] + a * _DEG * dth[k] for k in range(n_s)]
    return theta, dtheta


def forward_jacobian_scalar(chain: SectionChain, tl: list[float], ts: list[float],
                            guess: list[float] | None = None
                            ) -> tuple[list[float], list[float], list[list[float]]]:
    """One query: angles (J,), section bends (S,) and d bend / d ts (S, S) [deg/gf].

    The same pass as :func:`theta_from_chain`; ``guess`` (J,) warm-starts the unit solves
    (e.g. the previous Newton iterate's angles). NaN angles where a joint is outside its
    section's levels.
    """
    if chain.calibration_wrap or chain.onset_shift:
        raise DataError("forward_jacobian_scalar: the calibration-wrap correction has no "
                        "Jacobian; the inverse needs a map with calibration_wrap=False")
    guess = guess if guess is not None else [math.nan] * chain.n_joints
    theta, dtheta = _pass_scalar(chain, tl, ts, _ramp_directions_scalar(chain, tl, ts), guess)
    bends = _bends(chain, theta)
    jac = [[0.0] * chain.n_sections for _ in range(chain.n_sections)]
    for m, j in enumerate(chain.section_of_joint):
        row = jac[j]
        for k, v in enumerate(dtheta[m]):
            row[k] += v
    return theta, bends, jac


def _ramp_directions_scalar(chain: SectionChain, tl: list[float], ts: list[float]
                            ) -> list[float]:
    """:func:`ramp_directions` of one query."""
    d, acc, per = 0.0, 0.0, []
    for j in range(chain.n_sections):
        d += chain.arm_mm[j] * (ts[j] - tl[j])
        per.append(len(chain.units[j]) * d)
    h = [0.0] * chain.n_sections
    for i in range(chain.n_sections - 1, -1, -1):
        acc += per[i]
        h[i] = 1.0 if acc > 0 else (-1.0 if acc < 0 else (0.0 if acc == 0 else math.nan))
    return h


def _bends(chain: SectionChain, theta: list[float]) -> list[float]:
    out = [0.0] * chain.n_sections
    for m, j in enumerate(chain.section_of_joint):
        out[j] += theta[m]
    return out


def start_ts_scalar(chain: SectionChain, section: int, bend_deg: float, tl: float) -> float:
    """A start for the inverse: T_s [gf] of section ``section`` alone (no coupling) that puts
    each of its units at ``|bend_deg| / k`` (clipped to the unit's range), averaged; for a
    negative bend the same tension difference on the other side."""
    k0 = chain.starts[section]
    joints = range(k0, k0 + len(chain.units[section]))
    maps, tabs = chain.joint_maps(), chain._tables
    per = abs(bend_deg) / len(joints)
    vals = []
    for m in joints:
        c, k = tabs[m], maps[m].kernel
        t = min(max(tl, c.levels[0]), c.levels[-1])
        j, w = k.interval_scalar(t)
        lo = c.onset[j] + w * (c.onset[j + 1] - c.onset[j])
        hi = c.max[j] + w * (c.max[j + 1] - c.max[j])
        vals.append(k.blend_ts_scalar(j, w, min(max(per, lo), hi)))
    x = sum(vals) / len(vals)
    return x if bend_deg >= 0 else max(2 * tl - x, 0.0)
