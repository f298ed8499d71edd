"""The numba part of :func:`bendmap.hysteresis.surface._bisect_surface` (imported only when
numba is installed and chosen: ``bendmap.twin.kernel.backend``).

:func:`sure_halvings` runs the bisection's halvings for as long as every row's side of its
target is certain from a Horner evaluation of the surface and a bound on how far the exact
``_design(...) @ coef`` can lie from it; it stops at the first halving where some row is
within that bound, which the caller then decides by the exact design.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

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
