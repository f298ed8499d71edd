"""One step of the twin-in-the-loop floor (:mod:`bendmap.planning.sections_oracle`): the
verification twin as one robot and as batches of copies, and the search of one step's command on
them (the local pattern search, and the ``global`` variant's Sobol commands and the pattern search
started from them), the best candidates re-run alone with the verifier's increments."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from bendmap.geometry import UnitGeometry
from bendmap.planning.scoring import rss_from_outside_theta
from bendmap.planning.sections_history import pattern_moves
from bendmap.planning.sections_insertion import SectionsStep, unit_of
from bendmap.planning.sections_verify import twin_joints
from bendmap.robot import RobotDescription
from bendmap.twin.multisection import SectionJoints, SectionState, move_sections

_BLEND = (0.25, 0.5, 0.75)
_N_RANDOM = 24
_N_RECHECK = 3
_N_GLOBAL_STARTS = 6


def tile(state: SectionState, q: int) -> SectionState:
    return SectionState(*(np.repeat(a[:1], q, axis=0) for a in dataclasses.astuple(state)))


def acts(x: np.ndarray) -> np.ndarray:
    """Tensions (Q, 2 S) -> the twin's (Q, S, 2)."""
    s = x.shape[1] // 2
    return np.stack([x[:, :s], x[:, s:]], axis=2)


class OracleTwin:
    """The verification twin, one copy and batches of copies of the same joints; one robot is
    moved as the verifier moves it (``refine_g``), a batch without refinement."""

    def __init__(self, desc: RobotDescription, seed: int, step_g: float,
                 refine_g: float | None) -> None:
        self.desc, self.seed, self.step_g, self.refine_g = desc, seed, step_g, refine_g
        self.one = twin_joints(desc, seed=seed)
        self._many: dict[int, SectionJoints] = {}
        self.n_ramps = 0

    def batch(self, q: int) -> SectionJoints:
        if q not in self._many:
            self._many[q] = twin_joints(self.desc, seed=self.seed, batch=q)
        return self._many[q]

    def ramp(self, start: SectionState, x: np.ndarray, clamp: np.ndarray) -> SectionState:
        """Every candidate (Q, 2 S) ramped from ``start`` (one robot)."""
        q = len(x)
        joints = self.one if q == 1 else self.batch(q)
        self.n_ramps += 1
        return move_sections(joints, tile(start, q) if q > 1 else start, acts(x),
                             step_g=self.step_g, clamp=np.broadcast_to(clamp, (q, len(clamp))),
                             refine_g=self.refine_g if q == 1 else None)


def search(cost: Callable[[np.ndarray], np.ndarray], starts: np.ndarray, lo: np.ndarray,
            hi: np.ndarray, rng: np.random.Generator, scales_g: tuple[float, ...]
            ) -> np.ndarray:
    """Candidates (<= ``_N_RECHECK``, 2 S) with the lowest batched cost, best first."""
    free = np.flatnonzero(hi - lo > 1e-9)
    seen = np.clip(starts, lo, hi)
    costs = cost(seen)
    if len(free):
        for scale in scales_g:
            best = seen[int(np.argmin(costs))]
            cands = np.clip(pattern_moves(best, free, scale, _N_RANDOM, rng), lo, hi)
            seen, costs = np.vstack([seen, cands]), np.concatenate([costs, cost(cands)])
    _, first = np.unique(np.round(seen, 6), axis=0, return_index=True)
    order = first[np.argsort(costs[first], kind="stable")]
    return seen[order[:_N_RECHECK]]


def scores(st: SectionsStep, state: SectionState, unit: UnitGeometry) -> np.ndarray:
    """``rss_mm`` (Q,) of every robot of ``state`` at the step ``st``."""
    return rss_from_outside_theta(state.theta_deg[:, :st.n_outside], st.insertion, unit=unit)


def spread(lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator, n: int) -> np.ndarray:
    """``n`` scrambled Sobol points (n, 2 S) in the box ``[lo, hi]``."""
    from scipy.stats import qmc

    box = qmc.Sobol(len(lo), scramble=True, seed=rng).random(n)
    return lo + box * (hi - lo)


def global_candidates(cost: Callable[[np.ndarray], np.ndarray], lo: np.ndarray, hi: np.ndarray,
            rng: np.random.Generator, scales_g: tuple[float, ...], n_global: int,
            extra: np.ndarray) -> np.ndarray:
    """The ``global`` variant's candidates to re-run: the best Sobol (and ``extra``) commands
    of one batched ramp, and the best of a pattern search started from them, best first."""
    free = np.flatnonzero(hi - lo > 1e-9)
    if not len(free):
        return np.clip(extra, lo, hi)
    cands = np.vstack([spread(lo, hi, rng, n_global) if n_global else np.zeros((0, len(lo))),
                       np.clip(extra, lo, hi)])
    if not len(cands):
        return cands
    first = cands[np.argsort(cost(cands), kind="stable")[:_N_GLOBAL_STARTS]]
    return np.vstack([search(cost, first, lo, hi, rng, scales_g), first[:_N_RECHECK]])


def step_runs(twin: OracleTwin, st: SectionsStep, start: SectionState, x_start: np.ndarray,
          x_prev: np.ndarray, lo: np.ndarray, hi: np.ndarray, rng: np.random.Generator,
          scales_g: tuple[float, ...], n_spread: int = 0, n_global: int = -1,
          extra: np.ndarray | None = None
          ) -> list[tuple[np.ndarray, SectionState, float]]:
    """The re-run commands (2 S,) with their states (one robot) and scores from ``start``, the
    chosen one first, the others by score; with ``n_global >= 0`` also the ``global``
    variant's candidates (:func:`global_candidates`)."""
    clamp = ~st.outside
    unit = unit_of(twin.desc)

    def cost(x: np.ndarray) -> np.ndarray:
        return scores(st, twin.ramp(start, x, clamp), unit)

    base = np.vstack([x_start, x_prev] + [x_prev + a * (x_start - x_prev) for a in _BLEND]
                     + ([spread(lo, hi, rng, n_spread)] if n_spread else []))
    top = search(cost, base, lo, hi, rng, scales_g)
    if n_global >= 0:
        more = np.zeros((0, len(lo))) if extra is None else np.atleast_2d(extra)
        top = np.vstack([top, global_candidates(cost, lo, hi, rng, scales_g, n_global, more)])
    runs, best = [], 0
    for x in np.vstack([np.clip(x_start, lo, hi)[None], top]):
        state = twin.ramp(start, x[None], clamp)
        runs.append((x, state, float(scores(st, state, unit)[0])))
        if runs[-1][2] < runs[best][2] - 1e-12:
            best = len(runs) - 1
    rest = sorted((r for i, r in enumerate(runs) if i != best), key=lambda r: r[2])
    return [runs[best]] + rest
