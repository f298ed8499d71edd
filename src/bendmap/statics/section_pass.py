"""One batched base-outward pass of the composed multi-section chain, optionally with the
exact Jacobian (``docs/multisection.md``, :mod:`bendmap.statics.section_chain`).

The capstan factor of a pair crossing a joint is ``exp(-mu h W)`` with ``h`` in {-1, 0, +1}
(the tendon's direction) and ``W`` the wrap [rad] proximal of the section's entry (the
in-section losses are in the section's map), so every pass-through
pair's share of the joint's moment and normal force is ``E c+ + c0 + c- / E`` with
``E = exp(-mu W)``: the coefficients ``c`` are prefix sums over the distal-to-proximal pairs,
computed once per pass, and a joint costs a few (Q,) operations however many pairs cross it.
The own pair is taken at the entry too. The Jacobian (d theta / d T_s, forward mode
through the loads, the capstan factors and the wraps; directions held fixed) follows the
scalar path :func:`bendmap.statics.section_chain.forward_jacobian_scalar`.

Units: tensions [gf], angles [deg], wraps [rad], arms [mm].
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bendmap.statics.kernel import LevelKernel
from bendmap.statics.unitmap import UnitMap

Floats = NDArray[np.float64]

__all__ = ["theta_from_pass", "unit_theta_partials", "first_stair", "first_stair_scalar"]

_DEG = np.pi / 180.0


def _prefix(arm: Floats, tl: Floats, ts: Floats, h: Floats) -> Floats:
    """(6, Q, S) coefficients of the pairs i < j: moment (E, 1, 1/E), normal force (E, 1, 1/E).

    NaN directions make the ``1`` coefficients NaN (as ``exp(NaN)`` would)."""
    hp, hm, hz, nan = (h == 1), (h == -1), (h == 0), h * 0.0
    c = np.stack([arm * (ts * hp - tl * hm), arm * (ts - tl) * hz + nan, arm * (ts * hm - tl * hp),
                  ts * hp + tl * hm, (ts + tl) * hz + nan, ts * hm + tl * hp])
    out = np.zeros_like(c)
    np.cumsum(c[..., :-1], axis=-1, out=out[..., 1:])
    return out


def unit_theta_partials(um: UnitMap, lo: Floats, hi: Floats, theta: Floats
                        ) -> tuple[Floats, Floats]:
    """``(d theta / d lo, d theta / d hi)`` [deg/gf] of one unit map at its forward solution
    ``theta`` (Q,) of the pair ``lo`` = T_l, ``hi`` = T_s (Q,) [gf]: the slope of the rest or
    stop angle over T_l below the onset or at the stop, the implicit derivative in between."""
    k = um.kernel
    j, w = k.interval(lo)
    inv = 1.0 / np.diff(um.levels_g)[j]
    on, mx, rs = um.theta_onset_deg, um.theta_max_deg, um.theta_rest_deg
    below = hi < k.blend_ts(j, w, on[j] + w * (on[j + 1] - on[j]))
    top = ~below & (hi >= k.blend_ts(j, w, mx[j] + w * (mx[j + 1] - mx[j])))
    x = np.where(np.isfinite(theta), theta, 0.0)
    a, da = k.level_ts_dts(j, x)
    b, db = k.level_ts_dts(j + 1, x)
    slope = da + w * (db - da)
    with np.errstate(divide="ignore", invalid="ignore"):
        mid = ~below & ~top & (slope > 0)
        d_lo = np.where(mid, -(b - a) * inv / slope, 0.0)
        d_hi = np.where(mid, 1.0 / slope, 0.0)
    d_lo = np.where(below, (rs[j + 1] - rs[j]) * inv, d_lo)
    d_lo = np.where(top, (mx[j + 1] - mx[j]) * inv, d_lo)
    stair, _, s_lo, s_hi = first_stair(um, lo, hi)
    return np.where(stair, s_lo, d_lo), np.where(stair, s_hi, d_hi)


def first_stair(um: UnitMap, lo: Floats, hi: Floats
                ) -> tuple[NDArray[np.bool_], Floats, Floats, Floats]:
    """The onset rule of the composed map: where ``hi`` = T_s (Q,) [gf] is at or past the
    unit's observed onset T_s (``ts_onset_g``, interpolated over T_l = ``lo``) but below the
    start of the fitted curve (whose samples are the stairs of a joint that slips in steps, so
    the curve starts mid-way along the first stair), the unit has slipped: its angle is the
    curve continued below its start with its slope there. Returns the mask, the angle [deg]
    and ``(d theta / d lo, d theta / d hi)`` [deg/gf] (the slope's change over T_l kept, its
    change over theta neglected)."""
    k = um.kernel
    j, w = k.interval(np.clip(np.nan_to_num(lo), um.levels_g[0], um.levels_g[-1]))
    on, tso = um.theta_onset_deg, um.ts_onset_g
    inv = 1.0 / np.diff(um.levels_g)[j]
    th_on = on[j] + w * (on[j + 1] - on[j])
    a, da = k.level_ts_dts(j, th_on)
    b, db = k.level_ts_dts(j + 1, th_on)
    start, slope = a + w * (b - a), da + w * (db - da)
    stair = (hi >= tso[j] + w * (tso[j + 1] - tso[j])) & (hi < start) & (slope > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        theta = np.maximum(th_on + (hi - start) / slope, 0.0)
        stair &= theta > 0
        d_on = (on[j + 1] - on[j]) * inv
        d_lo = (d_on - (slope * d_on + (b - a) * inv) / slope
                - (hi - start) * (db - da) * inv / slope**2)
        d_hi = 1.0 / slope
    return stair, theta, np.where(stair, d_lo, 0.0), np.where(stair, d_hi, 0.0)


def first_stair_scalar(k: LevelKernel, j: int, w: float, inv: float, th_on: float,
                        d_on: float, ts: float) -> tuple[float, float, float] | None:
    """:func:`first_stair` of one query past the observed onset
    (``th_on`` the onset angle [deg], ``d_on`` its slope over T_l); None where it is off."""
    a, da = k.level_ts_dts_scalar(j, th_on)
    b, db = k.level_ts_dts_scalar(j + 1, th_on)
    start, slope = a + w * (b - a), da + w * (db - da)
    if not slope > 0:
        return None
    theta = th_on + (ts - start) / slope
    if not theta > 0:
        return None
    d_lo = (d_on - (slope * d_on + (b - a) * inv) / slope
            - (ts - start) * (db - da) * inv / slope**2)
    return theta, d_lo, 1.0 / slope


def _unit_theta(um: UnitMap, lo: Floats, hi: Floats) -> Floats:
    """``um.theta_from_ts(lo, hi, errors="nan")`` of arrays without its argument checks,
    with the onset rule (:func:`first_stair`)."""
    bad = ~(np.isfinite(lo) & np.isfinite(hi)) | (lo < um.levels_g[0]) | (lo > um.levels_g[-1])
    lo_c = np.where(bad, um.levels_g[0], lo)
    hi_c = np.where(bad, 0.0, hi)
    th = um.forward_solve(lo_c, hi_c, bad, um.forward_intervals(lo_c))
    stair, th_stair, _, _ = first_stair(um, lo_c, hi_c)
    return np.where(stair & ~bad, th_stair, th)


def _own_pair(arm: Floats, j: int, mu: float, tl: Floats, ts: Floats, h: Floats,
              wrap: Floats) -> tuple[Floats, ...]:
    """Section ``j``'s own pair at its entry (wrap ``wrap``): moment, normal force, their
    derivatives with respect to the entry's wrap, and d(T_s,j f) / d T_s (Q, S)."""
    f = np.exp(-mu * h[:, j] * wrap)
    o_s, o_l = ts[:, j] * f, tl[:, j] / f
    d_own = np.zeros((len(f), tl.shape[1]))
    d_own[:, j] = f
    return (arm[j] * (o_s - o_l), o_s + o_l, -mu * h[:, j] * arm[j] * (o_s + o_l),
            -mu * h[:, j] * (o_s - o_l), d_own)


def _load_derivatives(arm: Floats, j: int, mu: float, h: Floats, e: Floats, cj: Floats,
                      own: tuple[Floats, ...], dentry: Floats) -> tuple[Floats, Floats]:
    """d T_s,eq / d T_s and d T_l,eq / d T_s (Q, S) at a joint of section ``j``: the pairs'
    direct terms and those through the entry's wrap (every pair)."""
    ei = 1.0 / e
    g_om, g_on, d_own = own[2], own[3], own[4]
    hp = np.where(h[:, :j] == 1, e[:, None], np.where(h[:, :j] == -1, ei[:, None], 1.0))
    d_n = d_own.copy()
    d_n[:, :j] += hp
    d_m = d_own * arm[j]
    d_m[:, :j] += hp * arm[:j]
    d_m += (-mu * (e * cj[0] - ei * cj[2]))[:, None] * dentry + g_om[:, None] * dentry
    d_n += (-mu * (e * cj[3] - ei * cj[5]))[:, None] * dentry + g_on[:, None] * dentry
    return (d_n + d_m / arm[j]) / 2, (d_n - d_m / arm[j]) / 2


def theta_from_pass(maps: Sequence[UnitMap], section_of_joint: Sequence[int],
                    arm_mm: Sequence[float], mu: float, tl: Floats, ts: Floats, h: Floats,
                    jacobian: bool = False) -> tuple[Floats, Floats]:
    """Angles (Q, J) [deg] of one pass at fixed directions ``h`` (Q, S), and d theta / d T_s
    (Q, J, S) [deg/gf] with ``jacobian=True`` (else an empty (Q, J, 0) array)."""
    q, n_j, n_s = len(tl), len(maps), tl.shape[1]
    arm = np.asarray(arm_mm, float)
    c = _prefix(arm, tl, ts, h)
    theta = np.zeros((q, n_j))
    dtheta = np.zeros((q, n_j, n_s if jacobian else 0))
    wrap = np.zeros(q)
    dwrap = dentry = np.zeros((q, n_s))
    for m in range(n_j - 1, -1, -1):
        j = section_of_joint[m]
        if m == n_j - 1 or section_of_joint[m + 1] != j:  # the section's entry
            own, dentry = _own_pair(arm, j, mu, tl, ts, h, wrap), dwrap
            e = np.exp(-mu * wrap)
        cj = c[:, :, j]
        mom = e * cj[0] + cj[1] + cj[2] / e + own[0]
        nor = e * cj[3] + cj[4] + cj[5] / e + own[1]
        ts_eq, tl_eq = (nor + mom / arm[j]) / 2, (nor - mom / arm[j]) / 2
        lo, hi = np.minimum(ts_eq, tl_eq), np.maximum(ts_eq, tl_eq)
        sgn = np.sign(ts_eq - tl_eq)
        th = _unit_theta(maps[m], lo, hi)
        theta[:, m] = sgn * th
        if jacobian:
            d_ts, d_tl = _load_derivatives(arm, j, mu, h, e, cj, own, dentry)
            pos = (ts_eq >= tl_eq)[:, None]
            f_lo, f_hi = unit_theta_partials(maps[m], lo, hi, th)
            dth = sgn[:, None] * (f_lo[:, None] * np.where(pos, d_tl, d_ts)
                                  + f_hi[:, None] * np.where(pos, d_ts, d_tl))
            dtheta[:, m] = dth
            fin = np.isfinite(th)[:, None]
            dwrap = dwrap + np.where(fin, np.sign(theta[:, m])[:, None] * _DEG * dth, 0.0)
        wrap = wrap + _DEG * np.abs(np.nan_to_num(theta[:, m]))
    return theta, dtheta
