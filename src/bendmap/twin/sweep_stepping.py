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
With numba (``bendmap[fast]``) the sweeps run compiled, increment by increment
(:func:`bendmap.twin.kernel.sweep_samples_compiled`), with the same samples.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap._compiled import compiled
from bendmap.twin.batch import _first_slips
from bendmap.twin.joints import JointSet
from bendmap.twin.kernel import sweep_samples_compiled
from bendmap.twin.model import settle

__all__ = ["SweepSamples", "sweep_samples"]

_WINDOW_CELLS = 8192
_MIN_WINDOW = 8


@dataclass(frozen=True)
class SweepSamples:
    """Samples of every sweep, one per (sweep, recorded increment), in no particular order.

    ``step``: the increment that took it (0: the start); ``falling``: taken while T_s fell;
    ``sim``: the sweep; ``ts_g``: true T_s [gf]; ``travel_g``: T_s travel so far [gf];
    ``theta_deg``: the angles of the sweep's joints, shape (samples, joints of the largest
    chain), the rest NaN. ``finish_step`` (C,): the increment at which each sweep ended.
    """

    step: np.ndarray
    falling: np.ndarray
    sim: np.ndarray
    ts_g: np.ndarray
    travel_g: np.ndarray
    theta_deg: np.ndarray
    finish_step: np.ndarray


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

    def samples(self, finish_step: np.ndarray) -> SweepSamples:
        step, falling, sim, ts, travel, theta = (np.concatenate(c)
                                                 for c in zip(*self.parts, strict=True))
        return SweepSamples(step, falling, sim, ts, travel, theta, finish_step)


@dataclass(frozen=True)
class _Ramp:
    """What every sweep follows (fixed while the sweeps run)."""

    js: JointSet
    owner: np.ndarray
    starts: np.ndarray
    tl_g: np.ndarray
    step_g: float
    every: int
    overtravel_g: float
    max_ts_g: float


@dataclass
class _State:
    """Where every sweep is: angles (J,); T_s, travel, travel past the stop, phase (0 rising,
    1 falling, 2 done), increments taken and the increment it ended at (C,)."""

    theta: np.ndarray
    ts: np.ndarray
    travel: np.ndarray
    past: np.ndarray
    phase: np.ndarray
    k: np.ndarray
    end: np.ndarray


@dataclass(frozen=True)
class _Window:
    """The coming ``width`` increments of every sweep, angles held: (W, C) tensions, travel,
    travel past the stop, the loads (W, J), and each sweep's first event row (``width``:
    none)."""

    ts: np.ndarray
    travel: np.ndarray
    past: np.ndarray
    grow: np.ndarray
    m_t: np.ndarray
    normal: np.ndarray
    first: np.ndarray
    has: np.ndarray


def _look_ahead(r: _Ramp, st: _State, width: int) -> _Window:
    up, down, live = st.phase == 0, st.phase == 1, st.phase < 2
    incr = np.where(up, r.step_g, np.where(down, -r.step_g, 0.0))
    a = _accumulated(st.ts, incr, width)
    ts_seq = np.where(down, np.maximum(a, r.tl_g), a)
    trav = _accumulated(st.travel, np.where(live, r.step_g, 0.0), width)
    grow = up & _all_stop(r.js, st.theta, r.starts)
    ps = np.where(grow, _accumulated(np.maximum(st.past, 0.0), np.full(st.ts.size, r.step_g),
                                     width), st.past)
    turn = up & ((ps > r.overtravel_g) | (ts_seq >= r.max_ts_g))
    fin = down & (ts_seq <= r.tl_g)
    valid = np.broadcast_to(live[r.owner], (width, len(r.js)))
    move, m_t, normal = _first_slips(r.js, st.theta, np.broadcast_to(r.tl_g[r.owner],
                                                                     valid.shape),
                                     ts_seq[:, r.owner], up[r.owner], valid)
    event = (np.logical_or.reduceat(move, r.starts, axis=1) | turn | fin) & live
    has = event.any(axis=0)
    first = np.where(has, event.argmax(axis=0), width)  # rows before it are quiet
    return _Window(ts_seq, trav, ps, grow, m_t, normal, first, has)


def _advance(r: _Ramp, st: _State, w: _Window, rec: _Recorder) -> None:
    """Take every sweep through its quiet increments (samples on the ticks only) and, where
    it has one, the full step of its event increment."""
    width = w.ts.shape[0]
    up, down, live = st.phase == 0, st.phase == 1, st.phase < 2
    rows = np.arange(width)[:, None]
    r_i, s_i = np.nonzero((rows < w.first) & live & ((st.k + rows + 1) % r.every == 0))
    rec.add(st.k[s_i] + r_i + 1, down[s_i], s_i, w.ts[r_i, s_i], w.travel[r_i, s_i], st.theta)
    e = np.flatnonzero(w.has)
    last = np.maximum(w.first - 1, 0)
    past_q = np.where(w.grow & (w.first > 0), w.past[last, np.arange(st.ts.size)], st.past)
    q = np.flatnonzero(live & ~w.has)
    st.ts[q], st.travel[q], st.past[q] = w.ts[-1, q], w.travel[-1, q], past_q[q]
    st.k[q] += width
    if not e.size:
        return
    at = (w.first[r.owner] % width, np.arange(len(r.js)))
    new, _ = settle(r.js, st.theta, w.m_t[at], w.normal[at])
    st.theta = np.where(w.has[r.owner], new, st.theta)
    ts_e, trav_e = w.ts[w.first[e], e], w.travel[w.first[e], e]
    stop_e = _all_stop(r.js, st.theta, r.starts)[e]
    p_e = np.where(up[e] & stop_e, np.maximum(past_q[e], 0.0) + r.step_g, past_q[e])
    turn_e = up[e] & ((p_e > r.overtravel_g) | (ts_e >= r.max_ts_g))
    fin_e = down[e] & (ts_e <= r.tl_g[e])
    k_e = st.k[e] + w.first[e] + 1
    keep = (k_e % r.every == 0) | turn_e | fin_e
    rec.add(k_e[keep], down[e][keep], e[keep], ts_e[keep], trav_e[keep], st.theta)
    st.ts[e], st.travel[e], st.past[e], st.k[e] = ts_e, trav_e, p_e, k_e
    st.phase[e] = np.where(turn_e, 1, np.where(fin_e, 2, st.phase[e]))
    st.end[e[fin_e]] = k_e[fin_e]


def sweep_samples(js: JointSet, chains: np.ndarray, tl_g: np.ndarray, theta_deg: np.ndarray,
                  *, step_g: float, every: int, overtravel_g: float,
                  max_ts_g: float) -> SweepSamples:
    """Run every sweep (module docstring) from settled angles ``theta_deg`` (J,) at
    ``T_s = T_l``; ``chains`` (C,) joints per sweep, ``tl_g`` (C,) its T_l [gf]."""
    chains = np.asarray(chains, np.int64)
    if js.overshoot == 0 and compiled():  # the same samples, compiled
        step, falling, sim, ts_g, travel_g, theta, finish = sweep_samples_compiled(
            js, chains, tl_g, theta_deg, step_g=step_g, every=every, overtravel_g=overtravel_g,
            max_ts_g=max_ts_g)
        return SweepSamples(step=step, falling=falling, sim=sim, ts_g=ts_g, travel_g=travel_g,
                            theta_deg=theta, finish_step=finish)
    n_sim = chains.size
    starts = np.concatenate(([0], np.cumsum(chains)[:-1]))
    ramp = _Ramp(js, np.repeat(np.arange(n_sim), chains), starts, tl_g, step_g, every,
                 overtravel_g, max_ts_g)
    st = _State(np.array(theta_deg, float), tl_g.astype(float), np.zeros(n_sim),
                np.full(n_sim, -1.0), np.zeros(n_sim, np.int64), np.zeros(n_sim, np.int64),
                np.zeros(n_sim, np.int64))
    rec = _Recorder(chains, starts)
    rec.add(st.k.copy(), st.phase == 1, np.arange(n_sim), st.ts.copy(), st.travel.copy(),
            st.theta)
    most = max(_MIN_WINDOW, _WINDOW_CELLS // len(js))
    width = _MIN_WINDOW
    while (st.phase < 2).any():
        w = _look_ahead(ramp, st, width)
        _advance(ramp, st, w, rec)
        width = min(most, max(_MIN_WINDOW, 2 * (int(w.first[w.has].max()) + 1)
                              if w.has.any() else 2 * width))
    return rec.samples(st.end)
