"""One batched base-outward pass of the composed multi-section chain, optionally with the
exact Jacobian (``docs/multisection.md``, :mod:`bendmap.statics.section_chain`).

Every pair crossing a section is taken at the section's entry: capstan factor
``exp(-mu h W)`` on its T_s tendon (the inverse on its T_l tendon), ``h`` in {-1, 0, +1} its
direction, ``W`` the wrap [rad] proximal of the entry. The losses inside the section are in
its map for the pattern it was calibrated with (the larger tendon of the section's pair
hauled in: side ``c``, :func:`section_side`), so inside the section a pair is scaled from
that pattern to its own direction, ``exp(-mu (h - c) w)`` with ``w`` the wrap inside the
section proximal of the joint (1 where ``h = c``). A pair's T_s factor is thus
``exp(-mu h W - mu (h - c) w)``, one of three values per joint (h = +1, 0, -1), and the
joint's moment and normal force are sums of prefix sums over the pairs (``a T_s``, ``a T_l``,
``T_s``, ``T_l`` per direction), computed once per pass: a joint costs a few (Q,) operations
however many pairs cross it. The Jacobian (d theta / d T_s, forward mode through the loads,
the capstan factors and both wraps; directions and sides held fixed) follows the scalar path
:func:`bendmap.statics.section_chain_scalar.forward_jacobian_scalar`.

Units: tensions [gf], angles [deg], wraps [rad], arms [mm].
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from bendmap.errors import DataError
from bendmap.statics.kernel import LevelKernel
from bendmap.statics.unitmap import UnitMap

Floats = NDArray[np.float64]

__all__ = ["theta_from_pass", "unit_theta_partials", "unit_theta", "first_stair",
           "first_stair_scalar", "section_side", "PairHook"]

_DEG = np.pi / 180.0


def _prefix(arm: Floats, tl: Floats, ts: Floats, h: Floats) -> Floats:
    """(12, Q, S) prefix sums over the pairs i <= j of ``a T_s, a T_l, T_s, T_l`` for the
    pairs hauled in (rows 0-3), at rest (4-7) and paid out (8-11).

    NaN directions make the rest rows NaN (as ``exp(NaN)`` would)."""
    nan, rows = h * 0.0, []
    for k, cls in enumerate((h == 1, h == 0, h == -1)):
        z = nan if k == 1 else 0.0
        rows += [arm * ts * cls + z, arm * tl * cls, ts * cls + z, tl * cls]
    return np.cumsum(np.stack(rows), axis=-1)


def _factors(mu: float, entry: Floats, w: Floats, c: Floats) -> tuple[Floats, ...]:
    """The T_s factors ``exp(-mu h W - mu (h - c) w)`` of the three direction classes
    (h = +1, 0, -1; the T_l factor is the inverse): ``W`` the entry's wrap, ``w`` the wrap
    inside the section proximal of the joint, ``c`` the side of the section's pair [rad]."""
    return (np.exp(-mu * (entry + (1 - c) * w)), np.exp(mu * c * w),
            np.exp(mu * (entry + (1 + c) * w)))


def _factors_at_entry(mu: float, entry: Floats) -> tuple[Floats, ...]:
    """:func:`_factors` at the section's entry joint (``w = 0``, whatever ``c``)."""
    e = np.exp(-mu * entry)
    return e, np.ones_like(e), 1.0 / e


def _loads(cj: Floats, fs: tuple[Floats, ...]) -> tuple[Floats, Floats]:
    """Moment [gf mm] and normal force [gf] of the pairs i <= j (``cj`` (12, Q))."""
    mom = nor = 0.0
    for k, f in enumerate(fs):
        mom = mom + f * cj[4 * k] - cj[4 * k + 1] / f
        nor = nor + f * cj[4 * k + 2] + cj[4 * k + 3] / f
    return mom, nor  # type: ignore[return-value]


def section_side(cj: Floats, mu: float, entry: Floats) -> Floats:
    """``c`` (Q,): the side (+1, 0, -1) of a section's equivalent pair with every pair at the
    entry (its calibration's pattern: the larger tendon hauled in inside the section)."""
    return np.sign(_loads(cj, _factors_at_entry(mu, entry))[0])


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


def unit_theta(um: UnitMap, lo: Floats, hi: Floats) -> Floats:
    """``um.theta_from_ts(lo, hi, errors="nan")`` of arrays without its argument checks,
    with the onset rule (:func:`first_stair`)."""
    bad = ~(np.isfinite(lo) & np.isfinite(hi)) | (lo < um.levels_g[0]) | (lo > um.levels_g[-1])
    lo_c = np.where(bad, um.levels_g[0], lo)
    hi_c = np.where(bad, 0.0, hi)
    th = um.forward_solve(lo_c, hi_c, bad, um.forward_intervals(lo_c))
    stair, th_stair, _, _ = first_stair(um, lo_c, hi_c)
    return np.where(stair & ~bad, th_stair, th)


def _load_derivatives(arm: Floats, j: int, mu: float, h: Floats, c: Floats, cj: Floats,
                      fs: tuple[Floats, ...], dentry: Floats, dw: Floats
                      ) -> tuple[Floats, Floats]:
    """d T_s,eq / d T_s and d T_l,eq / d T_s (Q, S) at a joint of section ``j``: the pairs'
    direct terms and those through the entry's wrap and the in-section wrap (every pair)."""
    n_s = h.shape[1]
    own = np.where(h[:, :j + 1] == 1, fs[0][:, None],
                   np.where(h[:, :j + 1] == -1, fs[2][:, None], fs[1][:, None]))
    d_n = np.zeros((len(c), n_s))
    d_n[:, :j + 1] = own
    d_m = d_n * arm
    gm_e = gm_w = gn_e = gn_w = 0.0
    for k, (f, hk) in enumerate(zip(fs, (1.0, 0.0, -1.0), strict=True)):
        tm, tn = f * cj[4 * k] + cj[4 * k + 1] / f, f * cj[4 * k + 2] - cj[4 * k + 3] / f
        gm_e, gn_e = gm_e + hk * tm, gn_e + hk * tn
        gm_w, gn_w = gm_w + (hk - c) * tm, gn_w + (hk - c) * tn
    d_m = d_m - mu * (gm_e[:, None] * dentry + gm_w[:, None] * dw)  # type: ignore[index]
    d_n = d_n - mu * (gn_e[:, None] * dentry + gn_w[:, None] * dw)  # type: ignore[index]
    return (d_n + d_m / arm[j]) / 2, (d_n - d_m / arm[j]) / 2


#: ``pair_hook(m, ts_eq, tl_eq, w)``: a joint's equivalent pair (Q,) [gf] moved by a model
#: term, ``w`` (Q,) the wrap [rad] inside its section proximal of joint ``m``.
PairHook = Callable[[int, Floats, Floats, Floats], tuple[Floats, Floats]]


def theta_from_pass(maps: Sequence[UnitMap], section_of_joint: Sequence[int],
                    arm_mm: Sequence[float], mu: float, tl: Floats, ts: Floats, h: Floats,
                    jacobian: bool = False, pair_hook: PairHook | None = None
                    ) -> tuple[Floats, Floats]:
    """Angles (Q, J) [deg] of one pass at fixed directions ``h`` (Q, S), and d theta / d T_s
    (Q, J, S) [deg/gf] with ``jacobian=True`` (else an empty (Q, J, 0) array). ``pair_hook``
    moves every joint's equivalent pair (:mod:`bendmap.statics.section_wrap`; no Jacobian)."""
    if jacobian and pair_hook is not None:
        raise DataError("the composed pass has no Jacobian with a pair correction "
                        "(calibration_wrap): use the forward only")
    q, n_j, n_s = len(tl), len(maps), tl.shape[1]
    arm = np.asarray(arm_mm, float)
    c_all = _prefix(arm, tl, ts, h)
    theta = np.zeros((q, n_j))
    dtheta = np.zeros((q, n_j, n_s if jacobian else 0))
    wrap, entry = np.zeros(q), np.zeros(q)
    dwrap = dentry = np.zeros((q, n_s))
    for m in range(n_j - 1, -1, -1):
        j = section_of_joint[m]
        cj = c_all[:, :, j]
        if m == n_j - 1 or section_of_joint[m + 1] != j:  # the section's entry (w = 0)
            entry, dentry = wrap, dwrap
            fs = _factors_at_entry(mu, entry)
            mom, nor = _loads(cj, fs)
            side = np.sign(mom)  # :func:`section_side`
        else:
            fs = _factors(mu, entry, wrap - entry, side)
            mom, nor = _loads(cj, fs)
        ts_eq, tl_eq = (nor + mom / arm[j]) / 2, (nor - mom / arm[j]) / 2
        if pair_hook is not None:
            ts_eq, tl_eq = pair_hook(m, ts_eq, tl_eq, wrap - entry)
        lo, hi = np.minimum(ts_eq, tl_eq), np.maximum(ts_eq, tl_eq)
        sgn = np.sign(ts_eq - tl_eq)
        th = unit_theta(maps[m], lo, hi)
        theta[:, m] = sgn * th
        if jacobian:
            d_ts, d_tl = _load_derivatives(arm, j, mu, h, side, cj, fs, dentry, dwrap - dentry)
            pos = (ts_eq >= tl_eq)[:, None]
            f_lo, f_hi = unit_theta_partials(maps[m], lo, hi, th)
            dth = sgn[:, None] * (f_lo[:, None] * np.where(pos, d_tl, d_ts)
                                  + f_hi[:, None] * np.where(pos, d_ts, d_tl))
            dtheta[:, m] = dth
            fin = np.isfinite(th)[:, None]
            dwrap = dwrap + np.where(fin, np.sign(theta[:, m])[:, None] * _DEG * dth, 0.0)
        wrap = wrap + _DEG * np.abs(np.nan_to_num(theta[:, m]))
    return theta, dtheta
