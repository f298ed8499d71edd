"""The numba path of the surface bisections of :mod:`bendmap.hysteresis.surface` (imported
only when numba is installed and chosen: ``bendmap._compiled.backend``): on arrays
(:func:`bisect_arrays`) and for one query (:func:`bisect_one`).

:func:`sure_halvings` runs the bisection's halvings for as long as every row's side of its
target is certain from a Horner evaluation of the surface and a bound on how far the exact
``_design(...) @ coef`` can lie from it; it stops at the first halving where some row is
within that bound, which the caller then decides by the exact design.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numba
import numpy as np

from bendmap.hysteresis._halving import HALVINGS, design_buffer, exact_halving

_EPS = float(np.finfo(np.float64).eps)


@numba.njit(cache=True, nogil=True)
def sure_halvings(coef: Any, vp: Any, ts: Any, lo: Any, hi: Any, start: int, stop: int,
                  u_mid: float, u_half: float) -> int:
    """Halvings ``start .. stop - 1`` on ``lo``, ``hi`` (written in place) while every row is
    sure; returns the first halving that is not (or ``stop``).

    ``coef`` (q + 1, p + 1): ``c_ij`` by T_l power ``j``; ``vp`` (q + 1, n): ``v ** j``.
    The bound: the design's entries (two powers within 1 ulp and a product) and its dot
    product over ``(p + 1)(q + 1)`` terms, and Horner's rule, each err by at most a few
    ``eps`` of ``S = sum |c_ij| |u|^i |v|^j``; together below ``(n + 2p + q + 5) eps S``,
    doubled here."""
    q1, p1 = coef.shape
    factor = 2.0 * (p1 * q1 + 2 * (p1 - 1) + (q1 - 1) + 5) * _EPS
    n = ts.shape[0]
    up = np.empty(n, dtype=np.bool_)
    for k in range(start, stop):
        for r in range(n):
            u = (0.5 * (lo[r] + hi[r]) - u_mid) / u_half
            au = abs(u)
            total, size = 0.0, 0.0
            for j in range(q1):
                acc, mag = coef[j, p1 - 1], abs(coef[j, p1 - 1])
                for i in range(p1 - 2, -1, -1):
                    acc = acc * u + coef[j, i]
                    mag = mag * au + abs(coef[j, i])
                total += acc * vp[j, r]
                size += mag * abs(vp[j, r])
            if not abs(total - ts[r]) > factor * size:
                return k
            up[r] = total < ts[r]
        for r in range(n):
            mid = 0.5 * (lo[r] + hi[r])
            if up[r]:
                lo[r] = mid
            else:
                hi[r] = mid
    return stop


def bisect_arrays(coef: np.ndarray, p: int, q: int, vp: list[np.ndarray], ts: np.ndarray,
                  lo: np.ndarray, hi: np.ndarray, u_scale: tuple[float, float],
                  halvings: int = HALVINGS) -> np.ndarray:
    """:func:`bendmap.hysteresis.surface._bisect_surface` with numba (``bendmap[fast]``):
    the halvings whose every decision is certain from a Horner evaluation and its error bound
    run compiled (:func:`sure_halvings`); the others (near the root, typically the last
    quarter) are decided by the exact design, as on the numpy path. Every decision is the
    exact one, so the bits are the same. ``vp``: the powers ``v ** j``; ``u_scale``: the
    centre and half-width of ``u`` [deg]."""
    u_mid, u_half = u_scale
    table = np.ascontiguousarray(np.reshape(coef, (q + 1, p + 1)), dtype=float)
    v_table = np.ascontiguousarray(np.vstack(vp), dtype=float)
    ts = np.ascontiguousarray(ts)
    lo, hi = np.ascontiguousarray(lo), np.ascontiguousarray(hi)
    out: np.ndarray | None = None
    k = 0
    while (k := sure_halvings(table, v_table, ts, lo, hi, k, halvings, u_mid, u_half)) \
            < halvings:
        if out is None:
            out = design_buffer(vp, p, q, ts.shape)
        lo, hi = exact_halving(out, coef, vp, p, q, ts, lo, hi, u_scale)
        k += 1
    return 0.5 * (lo + hi)  # type: ignore[no-any-return]


def bisect_one(coef: np.ndarray, p: int, q: int, ts_of: Callable[[float, float], Any],
               v: float, tl: float, ts: float, lo: float, hi: float,
               u_scale: tuple[float, float], halvings: int = HALVINGS) -> np.ndarray:
    """:func:`~bendmap.hysteresis.surface.theta_by_bisection` of one query on a surface
    (``ts_of``, its ``coef`` and orders; ``v`` the scaled ``tl``), its certain halvings
    compiled (as :func:`bisect_arrays`), the others decided by ``ts_of`` as there: the same
    bits."""
    table = np.reshape(coef, (q + 1, p + 1))
    v_table = np.array([[v ** j] for j in range(q + 1)])
    target = np.array([ts])
    a, b = np.array([lo]), np.array([hi])
    k = 0
    while (k := sure_halvings(table, v_table, target, a, b, k, halvings, *u_scale)) \
            < halvings:
        m = 0.5 * (float(a[0]) + float(b[0]))
        if ts_of(m, tl) < ts:
            a[0] = m
        else:
            b[0] = m
        k += 1
    return np.float64(0.5 * (float(a[0]) + float(b[0])))  # type: ignore[return-value]


@numba.njit(cache=True, nogil=True)
def _level_ts(coef: Any, cen: Any, scl: Any, brk: Any, j: int, theta: float) -> float:
    """``LevelKernel.level_ts_scalar``: the piece of ``theta`` on level ``j``, Horner's rule
    from the top row of ``coef`` (a leading zero stays zero: the bits of the trimmed terms)."""
    p = 4 * j + (theta > brk[j, 0]) + (theta > brk[j, 1]) + (theta > brk[j, 2])
    u = (theta - cen[p]) * scl[p]
    r = coef[coef.shape[0] - 1, p]
    for i in range(coef.shape[0] - 2, -1, -1):
        r = r * u + coef[i, p]
    return r  # type: ignore[no-any-return]


@numba.njit(cache=True, nogil=True)
def bisect_levels(coef: Any, cen: Any, scl: Any, brk: Any, j: int, w: float, ts: float,
                  lo: float, hi: float, halvings: int = HALVINGS) -> float:
    """``bendmap.hysteresis.selection._bisect_kernel`` compiled: ``halvings`` halvings on
    ``LevelKernel.blend_ts_scalar`` at the interval ``(j, w)``, the same operations (and so
    the same bits); ``coef``, ``cen``, ``scl``, ``brk`` are the kernel's arrays."""
    for _ in range(halvings):
        m = 0.5 * (lo + hi)
        a = _level_ts(coef, cen, scl, brk, j, m)
        b = _level_ts(coef, cen, scl, brk, j + 1, m)
        if a + w * (b - a) < ts:
            lo = m
        else:
            hi = m
    return 0.5 * (lo + hi)
