"""The numba path of the batched inverse of :class:`~bendmap.statics.unitmap.UnitMap` (imported
only when numba is installed and chosen: ``bendmap._compiled.backend``).

:func:`inverse_batch` is the numpy path (:meth:`~bendmap.statics.kernel.LevelKernel.blend_ts`
and ``UnitMap._codes``) query by query, operation for operation: the level interval as
:func:`~bendmap.statics.levels.interval_from_tl` finds it, the piece from the three
breakpoints, Horner's rule as ``r = r * u + c`` (no fused multiply-add: numba leaves
``fastmath`` off), the blend ``(b - a) * w + a`` and the feasibility code as the largest reason
that applies. The same bits (tested against the numpy path).
"""

from __future__ import annotations

import math
from typing import Any

import numba


@numba.njit(cache=True, nogil=True, inline="always")
def _level_ts(p0: int, j: int, th: float, b0: Any, b1: Any, b2: Any, cen: Any, scl: Any,
              coef: Any) -> float:
    p = p0
    if th > b0[j]:
        p += 1
    if th > b1[j]:
        p += 1
    if th > b2[j]:
        p += 1
    u = (th - cen[p]) * scl[p]
    nc = coef.shape[0]
    r = coef[nc - 1, p]
    for i in range(nc - 2, -1, -1):
        r = r * u + coef[i, p]
    return r


@numba.njit(cache=True, nogil=True)
def inverse_batch(theta: Any, tl: Any, levels: Any, inv_dtl: Any, b0: Any, b1: Any, b2: Any,
                  cen: Any, scl: Any, coef: Any, onset: Any, d_onset: Any, tmax: Any,
                  d_max: Any, tl_lo: float, tl_hi: float, ts: Any, codes: Any) -> None:
    """T_s and the feasibility code of every query, written into ``ts`` and ``codes``."""
    n_inner = levels.shape[0] - 1
    for i in range(theta.shape[0]):
        th = theta[i]
        t = tl[i]
        j = 0
        for k in range(1, n_inner):  # the inner levels <= t (NaN: none, as in numpy)
            if t >= levels[k]:
                j += 1
        w = (t - levels[j]) * inv_dtl[j]
        a = _level_ts(4 * j, j, th, b0, b1, b2, cen, scl, coef)
        b = _level_ts(4 * j + 4, j + 1, th, b0, b1, b2, cen, scl, coef)
        ts[i] = (b - a) * w + a
        lo = d_onset[j] * w + onset[j]
        hi = d_max[j] * w + tmax[j]
        code = 0
        if th < lo:
            code = 1
        if th > hi:
            code = 2
        if t < tl_lo or t > tl_hi:
            code = 3
        if not (math.isfinite(th) and math.isfinite(t)):
            code = 4
        codes[i] = code
