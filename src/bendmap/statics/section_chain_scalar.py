"""One query of the composed chain in plain Python, with the Jacobian: the path the
multi-section inverse's Newton iteration runs on (:mod:`bendmap.statics.section_newton`).

:func:`forward_jacobian_scalar` evaluates the model of
:func:`bendmap.statics.section_chain.theta_from_chain` for one query (no numpy call per joint),
with the exact derivatives of every section's bend with respect to every section's T_s
(forward-mode through the loads, the capstan factors and the wraps; the directions and the
sections' sides held fixed, as they are piecewise constant); :func:`start_ts_scalar` gives the
inverse its start. Joints are numbered distal first; the pass runs from the base outward.
Units: tensions [gf], angles [deg], wraps [rad].
"""

from __future__ import annotations

import math

from bendmap.errors import DataError
from bendmap.statics.section_chain import SectionChain, _UnitTables
from bendmap.statics.section_pass import first_stair_scalar
from bendmap.statics.unitmap import UnitMap

__all__ = ["forward_jacobian_scalar", "start_ts_scalar"]

_DEG = math.pi / 180.0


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
        raise DataError("sections inverse: this map has the calibration-wrap correction (or an "
                        "onset shift) on, which has no Jacobian; the inverse needs a map with "
                        "calibration_wrap=False (a MAP.json from bendmap fit)")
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
