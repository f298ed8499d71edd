"""The numba kernel of :mod:`bendmap.twin.kernel` (imported only when numba is installed).

Scalar float64 twins of :mod:`bendmap.twin.model`, each operation in the order of the numpy
expression it mirrors (named beside each function), so that the results are bit-identical
(up to the last bit of ``**`` and ``exp`` where numpy uses its own SIMD versions: see
:mod:`bendmap.twin.kernel`).
The per-joint table ``p`` is (10, J): friction arm, preload, kinetic ratio, clearance,
engagement width, rod stiffness, wedging angle, wedging stiffness, depth, seat ratio.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np

from bendmap.naming import N_PER_G
from bendmap.twin.model import _TOL  # compiled in as constants: numba's cache keys on this file only

_GROW = 1 + _TOL
_jit = numba.njit(cache=True, nogil=True)


@_jit
def _sign(x: float) -> float:  # np.sign: +0.0 at either zero
    return 1.0 if x > 0 else (-1.0 if x < 0 else (0.0 if x == 0 else x))


@_jit
def _rod_moment(p: Any, j: int, th: float, fac: float) -> float:  # model.rod_moment_nmm
    phi = max(abs(th) - p[3, j], 0.0)
    w = p[4, j]
    ws = w if w > 0 else 1.0
    m = p[5, j] * (phi * phi) / (2 * ws) if phi < w else p[5, j] * (phi - w / 2)
    return fac * (_sign(th) * m)


@_jit
def _theta_from_moment(p: Any, j: int, m_nmm: float, th: float, wedge: bool,
                       fac: float) -> float:  # model.theta_from_rod_moment
    m = m_nmm / fac
    am, w, rod_k = abs(m), p[4, j], p[5, j]
    knee = rod_k * w / 2
    phi = np.sqrt(2 * w * am / rod_k) if am < knee else am / rod_k + w / 2
    m2 = rod_k * (p[6, j] - w / 2)
    if wedge and am > m2:
        phi = p[6, j] + (am - m2) / (rod_k + p[7, j])
    if m != 0:
        return _sign(m) * (p[3, j] + phi)
    return min(max(th, -p[3, j]), p[3, j])


@_jit
def _settle_joint(p: Any, j: int, th: float, m_t: float, normal: float, max_deg: float,
                  fac: float, brk: float) -> tuple[float, bool]:  # model.settle and model._land
    mfs = p[0, j] * normal + p[1, j]
    mfk = p[2, j] * mfs
    slipped = False
    for _ in range(60):
        d = m_t - _rod_moment(p, j, th, fac)
        s = _sign(d)
        outward = s * th > 0
        at_stop = abs(th) >= max_deg - _TOL and outward
        wedge = fac * (p[7, j] * max(max(abs(th) - p[3, j], 0.0) - p[6, j], 0.0))
        base = brk * mfs if (brk != 1.0 and th == 0) else mfs  # model.breakaway_limit_nmm
        limit = base + (wedge if outward else 0.0)
        if not (abs(d) > limit * _GROW + _TOL) or at_stop:
            break
        out = s * th >= 0
        eq = _theta_from_moment(p, j, m_t - s * mfk, th, out, fac)
        if not out and eq * th < 0:
            eq = _theta_from_moment(p, j, m_t - s * mfk, th, True, fac)
        th = min(max(eq, -max_deg), max_deg)
        slipped = True
    return th, slipped


@_jit
def _loads(p: Any, j: int, tl: float, ts: float, rising: bool, arm: float, loss: float,
           seat_n: float, seating: bool) -> tuple[float, float, float]:
    """model.joint_loads and model.seat_factor: ``(M_t, N, seating factor)``."""
    if loss > 0:
        g = (1.0 - loss) ** p[8, j]
        g = g if rising else 1.0 / g
        ts, tl = ts * g, tl / g
    m_t, normal = arm * (ts - tl) * N_PER_G, (ts + tl) * N_PER_G
    fac = 1.0
    if seating:
        t_a = 0.5 * (normal - abs(m_t) / arm)
        fac = 1.0 + p[9, j] * np.exp(-max(t_a, 0.0) / seat_n)
    return m_t, normal, fac


@_jit
def ramps(p: Any, arm: float, max_deg: float, loss: float, seat_n: float, seating: bool,
          brk: float, sizes: Any, start: Any, end: Any, k: Any, theta: Any,
          slipped: Any) -> None:
    """Every chain's ramp (batch.theta_from_ramps), joint by joint: ``theta`` and
    ``slipped`` (J,) are written in place."""
    j0 = 0
    for c in range(len(sizes)):
        kc = k[c]
        tl0, ts0, tl1, ts1 = start[c, 0], start[c, 1], end[c, 0], end[c, 1]
        rising = ts1 >= ts0
        for j in range(j0, j0 + sizes[c]):
            th, sl = theta[j], False
            for i in range(1, kc + 1):
                f = i / kc
                m_t, normal, fac = _loads(p, j, tl0 + f * (tl1 - tl0), ts0 + f * (ts1 - ts0),
                                          rising, arm, loss, seat_n, seating)
                th, sl = _settle_joint(p, j, th, m_t, normal, max_deg, fac, brk)
            theta[j], slipped[j] = th, sl
        j0 += sizes[c]


@_jit
def sweeps(p: Any, scalars: Any, seating: bool, sizes: Any, tl_g: Any, theta: Any,
           every: int, out_i: Any, out_f: Any, out_th: Any, finish: Any) -> int:
    """Every sweep (sweep_stepping.sweep_samples), increment by increment, as the step loop
    ran it: ``theta`` (J,) is written in place; sample ``r`` goes to ``out_i[r]`` (step,
    falling, sweep), ``out_f[r]`` (T_s, travel) and ``out_th[r]``; returns the number of
    samples (-1 when they outgrow the buffers). ``scalars``: arm, stop angle, loss, seat_n,
    step_g, overtravel_g, max_ts_g, break-loose ratio."""
    arm, max_deg, loss, seat_n, step_g, over_g, max_ts = (scalars[0], scalars[1], scalars[2],
                                                          scalars[3], scalars[4], scalars[5],
                                                          scalars[6])
    brk = scalars[7]
    cap, n_rec, j0 = out_i.shape[0], 0, 0
    for c in range(len(sizes)):
        n, tl, ts, travel, past, phase, k = sizes[c], tl_g[c], tl_g[c], 0.0, -1.0, 0, 0
        record, falling = True, False
        while True:
            if record:
                if n_rec == cap:
                    return -1
                out_i[n_rec, 0], out_i[n_rec, 1], out_i[n_rec, 2] = k, falling, c
                out_f[n_rec, 0], out_f[n_rec, 1] = ts, travel
                for j in range(n):
                    out_th[n_rec, j] = theta[j0 + j]
                n_rec += 1
            if phase == 2:
                break
            k += 1
            up = phase == 0
            ts = ts + step_g if up else max(ts - step_g, tl)
            travel += step_g
            low = np.inf
            for j in range(j0, j0 + n):
                m_t, normal, fac = _loads(p, j, tl, ts, up, arm, loss, seat_n, seating)
                theta[j] = _settle_joint(p, j, theta[j], m_t, normal, max_deg, fac, brk)[0]
                low = min(low, abs(theta[j]))
            if up and low >= max_deg - 1e-9:
                past = max(past, 0.0) + step_g
            turn = up and (past > over_g or ts >= max_ts)
            done = not up and ts <= tl
            record, falling = k % every == 0 or turn or done, not up
            if turn:
                phase = 1
            elif done:
                phase, finish[c] = 2, k
        j0 += n
    return n_rec
