"""The bending-releasing sweeps of :func:`bendmap.twin.generate.sweeps_from_twin`, stepped
only where something happens.

A sweep raises T_s by ``step_g`` per increment until every unit has been at the stop for
``overtravel_g`` (or T_s reaches ``max_ts_g``), then lowers it back to T_l, and is sampled
every ``every`` increments. Most increments change nothing: no joint slips (the stick test
of :func:`bendmap.twin.model.settle` holds) and the sweep neither turns nor ends. As in
:func:`bendmap.twin.batch.theta_from_ramps`, each sweep therefore looks a window of
increments ahead at once (one ``(window, J)`` stick test over every joint of every sweep),
jumps to its first increment where a joint breaks away, the ramp turns or the sweep ends,
and only there runs the full step. The tensions, the T_s travel and the travel past the stop
are accumulated by the same sequential additions as one increment after the other
(``np.add.accumulate``), so every angle and every sample is bit-identical to stepping every
increment (``tests/test_twin_sweep_stepping.py`` checks it against that loop).

:func:`sweep_samples` returns the samples in no particular order, with the increment that
took each one; the caller draws the sensor noise in the increment order of the step loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.twin.batch import _first_slips
from bendmap.twin.model import JointSet, settle

__all__ = ["SweepSamples", "sweep_samples"]

_WINDOW_CELLS = 8192
_MIN_WINDOW = 8


@dataclass(frozen=True)
class SweepSamples:
    """Samples of every sweep, one per (sweep, recorded increment), in no particular order.

    ``step``: the increment that took it (0: the start); ``falling``: taken while T_s fell;
    ``sim``: the sweep; ``ts_g``: true T_s [gf]; ``travel_g``: T_s travel so far [gf];
    ``theta_deg``: the angles of the sweep's joints, shape (samples, joints of the largest
    chain), the rest NaN.
    """

    step: np.ndarray
    falling: np.ndarray
    sim: np.ndarray
    ts_g: np.ndarray
    travel_g: np.ndarray
    theta_deg: np.ndarray


def _all_stop(js: JointSet, theta: np.ndarray, starts: np.ndarray) -> np.ndarray:
    return np.minimum.reduceat(np.abs(theta), starts) >= js.max_deg - 1e-9


def _accumulated(first: np.ndarray, incr: np.ndarray, width: int) -> np.ndarray:
    """``first + incr``, ``+ incr`` ... ``width`` times by sequential addition, (W, C)."""
    seq = np.empty((width + 1, first.size))
    seq[0] = first
    seq[1:] = incr
    return np.add.accumulate(seq, axis=0)[1:]


class _Recorder:
    def __init__(self, chains: np.ndarray, first_joint: np.ndarray) -> None:
        self.parts: list[tuple[np.ndarray, ...]] = []
        self.chains, self.first_joint = chains, first_joint
        self.width = int(chains.max())

    def add(self, step: np.ndarray, falling: np.ndarray, sim: np.ndarray, ts: np.ndarray,
            travel: np.ndarray, theta: np.ndarray) -> None:
        if not sim.size:
            return
        th = np.full((sim.size, self.width), np.nan)
        for j in range(self.width):
            has = self.chains[sim] > j
            th[has, j] = theta[self.first_joint[sim[has]] + j]
        self.parts.append((step, falling, sim, ts, travel, th))

    def samples(self) -> SweepSamples:
        cols = [np.concatenate(c) for c in zip(*self.parts, strict=True)]
        return SweepSamples(*cols)


def sweep_samples(js: JointSet, chains: np.ndarray, tl_g: np.ndarray, theta_deg: np.ndarray,
                  *, step_g: float, every: int, overtravel_g: float,
                  max_ts_g: float) -> SweepSamples:
    """Run every sweep (module docstring) from settled angles ``theta_deg`` (J,) at
    ``T_s = T_l``; ``chains`` (C,) joints per sweep, ``tl_g`` (C,) its T_l [gf]."""
    chains = np.asarray(chains, np.int64)
    n_sim = chains.size
    owner = np.repeat(np.arange(n_sim), chains)
    starts = np.concatenate(([0], np.cumsum(chains)[:-1]))
    rec = _Recorder(chains, starts)
    theta = np.array(theta_deg, float)
    ts, travel = tl_g.astype(float), np.zeros(n_sim)
    past = np.full(n_sim, -1.0)
    phase = np.zeros(n_sim, np.int64)  # 0 rising, 1 falling, 2 done
    k = np.zeros(n_sim, np.int64)
    everyone = np.arange(n_sim)
    rec.add(k.copy(), phase == 1, everyone, ts.copy(), travel.copy(), theta)
    most = max(_MIN_WINDOW, _WINDOW_CELLS // len(js))
    width = _MIN_WINDOW
    while (phase < 2).any():
        up, down, live = phase == 0, phase == 1, phase < 2
        incr = np.where(up, step_g, np.where(down, -step_g, 0.0))
        a = _accumulated(ts, incr, width)
        ts_seq = np.where(down, np.maximum(a, tl_g), a)
        trav = _accumulated(travel, np.where(live, step_g, 0.0), width)
        stop0 = _all_stop(js, theta, starts)
        grow = up & stop0
        ps = np.where(grow, _accumulated(np.maximum(past, 0.0), np.full(n_sim, step_g),
                                         width), past)
        turn = up & ((ps > overtravel_g) | (ts_seq >= max_ts_g))
        fin = down & (ts_seq <= tl_g)
        valid = np.broadcast_to(live[owner], (width, len(js)))
        move, m_t, normal = _first_slips(js, theta, np.broadcast_to(tl_g[owner], valid.shape),
                                         ts_seq[:, owner], up[owner], valid)
        slip = np.logical_or.reduceat(move, starts, axis=1)
        event = (slip | turn | fin) & live
        has = event.any(axis=0)
        first = np.where(has, event.argmax(axis=0), width)  # rows before it are quiet
        # the quiet increments: only the samples on the ticks
        rows = np.arange(width)[:, None]
        quiet = (rows < first) & live
        tick = quiet & ((k + rows + 1) % every == 0)
        r_i, s_i = np.nonzero(tick)
        rec.add(k[s_i] + r_i + 1, down[s_i], s_i, ts_seq[r_i, s_i], trav[r_i, s_i], theta)
        # the event increment of every sweep that has one: the full step
        e = np.flatnonzero(has)
        last = np.maximum(first - 1, 0)
        past_q = np.where(grow & (first > 0), ps[last, everyone], past)
        if e.size:
            at = (first[owner] % width, np.arange(len(js)))
            new, _ = settle(js, theta, m_t[at], normal[at])
            theta = np.where(has[owner], new, theta)
            ts_e, trav_e = ts_seq[first[e], e], trav[first[e], e]
            stop_e = _all_stop(js, theta, starts)[e]
            p_e = np.where(up[e] & stop_e, np.maximum(past_q[e], 0.0) + step_g, past_q[e])
            turn_e = up[e] & ((p_e > overtravel_g) | (ts_e >= max_ts_g))
            fin_e = down[e] & (ts_e <= tl_g[e])
            k_e = k[e] + first[e] + 1
            keep = (k_e % every == 0) | turn_e | fin_e
            rec.add(k_e[keep], down[e][keep], e[keep], ts_e[keep], trav_e[keep], theta)
        quiet_all = live & ~has
        q = np.flatnonzero(quiet_all)
        ts[q], travel[q], past[q] = ts_seq[-1, q], trav[-1, q], past_q[q]
        k[q] += width
        if e.size:
            ts[e], travel[e], past[e], k[e] = ts_e, trav_e, p_e, k_e
            phase[e] = np.where(turn_e, 1, np.where(fin_e, 2, phase[e]))
        width = min(most, max(_MIN_WINDOW, 2 * (int(first[has].max()) + 1) if e.size
                              else 2 * width))
    return rec.samples()
