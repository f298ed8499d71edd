"""``sections-ftl``: every step's tensions of all active sections, every step solved at once.

The planner asks the map few, large questions (:mod:`bendmap.planning.sections_batch`):

1. **Coarse start** (one forward call): at every step, the relaxed state, lines of a common
   ``T_s`` for all active sections at three ``T_l`` values, and a scrambled Sobol sample of the
   active tensions' box; the best two starts of each step are kept.
2. **Refinement**: bounded Levenberg-Marquardt on every (step, start) together
   (:func:`batched_lm`), the better start kept.
3. **Follow the leader**: the shape at depth ``d`` reuses the solution at ``d - step`` (and
   ``d + step``): each step tries its neighbours' tensions (clipped to its bounds; a section
   that has just left the channel starts relaxed), takes them when better and is refined
   again; repeated until no step changes (at most ``ftl_rounds``).

With ``max_dt_g`` (``sections-ftl-smooth``) the schedule is then made to respect
``|dT| <= max_dt_g`` between consecutive steps: a forward pass clips each step into its
predecessor's box, then red-black rounds refine the even and the odd steps in turn inside the
box their two (fixed) neighbours leave them, which keeps the schedule feasible.

Per step the work grows with the active sections (``2 S`` variables), never as a grid; the
number of forward calls is a few dozen for the whole plan, whatever its length.
"""

from __future__ import annotations

import time

import numpy as np

from bendmap.planning.paths import ReferencePath
from bendmap.planning.sections_batch import StepBatch, batched_lm, costs_from_tensions
from bendmap.planning.sections_checks import check_tension_limits
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    TENSION_LIMIT_G,
    SectionsStep,
    sections_insertion_steps,
    sections_plan_steps,
    unit_of,
)
from bendmap.planning.sections_result import SectionsPlan
from bendmap.planning.sections_verify import planned_approach
from bendmap.robot import RobotDescription

__all__ = ["sections_ftl_planner", "bounds_of_steps"]

_N_SOBOL = 64
_LINE = 16
_LINE_TL_G = (None, 500.0, 1000.0)  # None: the lowest level
_STARTS = 2
_ORIGIN_TL_G = (100.0, 300.0, 600.0, 1000.0)  # T_l of the origin section in the sweep's lines


def bounds_of_steps(desc: RobotDescription, steps: tuple[SectionsStep, ...],
                    limit_g: float) -> tuple[np.ndarray, np.ndarray]:
    """Bounds ``(K, 2 S)`` [gf] of ``(T_l, T_s)``: active sections in ``[lowest level,
    min(highest level, limit_g)]`` (``T_s`` up to ``limit_g``), the others fixed relaxed."""
    s = desc.n_sections
    lv_lo = np.array([sec.tl_levels_g[0] for sec in desc.sections])
    lv_hi = np.array([min(sec.tl_levels_g[-1], limit_g) for sec in desc.sections])
    active = np.array([np.arange(s) < st.n_active for st in steps])
    lo = np.where(np.tile(active, 2), np.concatenate([lv_lo, lv_lo]), REST_TL_G)
    hi = np.where(np.tile(active, 2), np.concatenate([lv_hi, np.full(s, limit_g)]), REST_TL_G)
    return lo, np.maximum(lo, hi)


def _starts(batch: StepBatch, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """Candidate starts ``(Q, 2 S)`` and their step index ``(Q,)``."""
    from scipy.stats import qmc

    s = batch.n_sections
    lo, hi = batch.lo_g, batch.hi_g
    unit_box = qmc.Sobol(2 * s, scramble=True, seed=seed).random(_N_SOBOL)
    cands = [lo[:, None] + unit_box[None] * (hi - lo)[:, None]]  # (K, N, 2S)
    relaxed = lo.copy()
    relaxed[:, s:] = relaxed[:, :s]
    cands.append(relaxed[:, None])
    for tl in _LINE_TL_G:
        line = np.repeat(relaxed[:, None], _LINE, axis=1)
        if tl is not None:
            line[..., :s] = np.clip(tl, lo[:, None, :s], hi[:, None, :s])
        frac = np.linspace(0.0, 1.0, _LINE)[None, :, None]
        line[..., s:] = line[..., :s] + frac * (hi[:, None, s:] - line[..., :s])
        cands.append(line)
    x = np.clip(np.concatenate(cands, axis=1), lo[:, None], hi[:, None])
    k, n = x.shape[:2]
    return x.reshape(k * n, -1), np.repeat(np.arange(k), n)


def _best_starts(smap: object, batch: StepBatch, seed: int) -> np.ndarray:
    """The ``_STARTS`` best coarse starts of every step, ``(_STARTS, K, 2 S)``."""
    x, step_of = _starts(batch, seed)
    cost = costs_from_tensions(smap, batch, step_of, x).reshape(len(batch.steps), -1)
    order = np.argsort(cost, axis=1)[:, :_STARTS]
    return np.stack([x.reshape(len(batch.steps), -1, x.shape[1])[np.arange(len(order)), order[:, i]]
                     for i in range(_STARTS)])


def _refine_multistart(smap: object, batch: StepBatch, starts: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    k = len(batch.steps)
    rows = np.tile(np.arange(k), len(starts))
    x, cost = batched_lm(smap, batch.select(rows), starts.reshape(-1, starts.shape[-1]))
    x, cost = x.reshape(len(starts), k, -1), cost.reshape(len(starts), k)
    pick = np.argmin(cost, axis=0)
    return x[pick, np.arange(k)], cost[pick, np.arange(k)]


def _origin_lines(x: np.ndarray, batch: StepBatch, k: int) -> np.ndarray:
    """``x`` ``(2 S,)`` with the origin section's ``T_l`` at its own value and at
    ``_ORIGIN_TL_G`` and its ``T_s`` on two geometric lines away from that ``T_l`` (bending
    either way, ``_LINE`` values each, 2 g to the bounds): the move Algorithm 1 searches, in
    the actuator space. Shape ``(n, 2 S)``."""
    s, j = batch.n_sections, batch.steps[k].n_active - 1
    lo, hi = batch.lo_g[k], batch.hi_g[k]
    out = []
    for tl in np.unique(np.clip([x[j], *_ORIGIN_TL_G], lo[j], hi[j])):
        up = tl + np.geomspace(2.0, max(hi[s + j] - tl, 4.0), _LINE)
        down = tl - np.geomspace(2.0, max(tl - lo[s + j], 4.0), _LINE)
        block = np.repeat(x[None], 2 * _LINE, axis=0)
        block[:, j], block[:, s + j] = tl, np.concatenate([up, down])
        out.append(block)
    return np.vstack(out)


def _sweep(smap: object, batch: StepBatch, x: np.ndarray, iterations: int) -> np.ndarray:
    """Follow the leader, step after step: each step's candidates are its own solution, the
    previous step's (clipped to its bounds; the relaxed robot before the first step), the
    linear extrapolation of the two before and the previous step's with the origin section's
    ``T_s`` searched (:func:`_origin_lines`); the best two take ``iterations`` batched LM
    iterations and the better is kept. Three forward calls per step for one iteration."""
    s = batch.n_sections
    y = x.copy()
    rest = batch.lo_g[0].copy()
    rest[s:] = rest[:s]
    for k in range(len(x)):
        prev = np.clip(y[k - 1] if k else rest, batch.lo_g[k], batch.hi_g[k])
        cands = [x[k][None], prev[None], _origin_lines(prev, batch, k)]
        if k > 1:
            cands.append((2 * y[k - 1] - y[k - 2])[None])
        c = np.clip(np.vstack(cands), batch.lo_g[k], batch.hi_g[k])
        sub = batch.select(np.full(len(c), k))
        cost = costs_from_tensions(smap, sub, np.arange(len(c)), c)
        best = c[np.argsort(cost)[:_STARTS]]
        xs, cost = batched_lm(smap, batch.select(np.full(len(best), k)), best,
                              iterations=iterations)
        y[k] = xs[int(np.argmin(cost))]
    return y


def _follow_the_leader(smap: object, batch: StepBatch, x: np.ndarray, cost: np.ndarray,
                       rounds: int) -> tuple[np.ndarray, np.ndarray]:
    """Each step tries its neighbours' tensions; the better ones are refined again."""
    k = len(x)
    for _ in range(rounds):
        prev = np.clip(np.roll(x, 1, axis=0), batch.lo_g, batch.hi_g)
        nxt = np.clip(np.roll(x, -1, axis=0), batch.lo_g, batch.hi_g)
        c = costs_from_tensions(smap, batch, np.tile(np.arange(k), 2),
                                np.vstack([prev, nxt])).reshape(2, k)
        c[0, 0] = c[1, -1] = np.inf  # no wrap-around
        which = np.argmin(c, axis=0)
        better = np.flatnonzero(c[which, np.arange(k)] < cost * (1 - 1e-6))
        if not len(better):
            break
        cand = np.where((which == 0)[:, None], prev, nxt)[better]
        xb, cb = batched_lm(smap, batch.select(better), cand)
        x, cost = x.copy(), cost.copy()
        x[better], cost[better] = xb, cb
    return x, cost


def _smooth(smap: object, batch: StepBatch, x: np.ndarray, max_dt_g: float, rounds: int
            ) -> np.ndarray:
    """The schedule made to respect ``|dT| <= max_dt_g`` from the relaxed start (module doc)."""
    y = x.copy()
    prev = np.full(x.shape[1], REST_TL_G)
    for i in range(len(y)):
        y[i] = np.clip(y[i], np.maximum(batch.lo_g[i], prev - max_dt_g),
                       np.minimum(batch.hi_g[i], prev + max_dt_g))
        prev = y[i]
    k = len(y)
    for _ in range(rounds):
        for parity in (0, 1):
            rows = np.arange(parity, k, 2)
            before = np.vstack([np.full(x.shape[1], REST_TL_G), y])[rows]
            after = np.vstack([y[1:], np.full(x.shape[1], np.nan)])[rows]
            lo = np.maximum(batch.lo_g[rows], before - max_dt_g)
            hi = np.minimum(batch.hi_g[rows], before + max_dt_g)
            has_next = np.isfinite(after)
            lo = np.where(has_next, np.maximum(lo, after - max_dt_g), lo)
            hi = np.where(has_next, np.minimum(hi, after + max_dt_g), hi)
            hi = np.maximum(lo, hi)
            sub = StepBatch(tuple(batch.steps[i] for i in rows), lo, hi, batch.unit)
            y[rows] = batched_lm(smap, sub, np.clip(y[rows], lo, hi))[0]
    return y


def sections_ftl_planner(path: ReferencePath, smap: object, desc: RobotDescription, *,
                         step_mm: float | None = None, max_dt_g: float | None = None,
                         tension_limit_g: float = TENSION_LIMIT_G, ftl_rounds: int = 4,
                         sweep_iterations: int = 1,
                         seed: int = 0, name: str = "sections-ftl") -> SectionsPlan:
    """Plan every step's tensions of all active sections (module docstring); ``smap`` is a
    :class:`bendmap.statics.sections.SectionsMap` of ``desc``."""
    start = time.perf_counter()
    tension_limit_g = check_tension_limits(desc, tension_limit_g, max_dt_g)
    unit = unit_of(desc)
    steps = sections_insertion_steps(path, desc, step_mm=step_mm)
    out = [i for i, st in enumerate(steps) if st.n_outside]
    lo, hi = bounds_of_steps(desc, tuple(steps[i] for i in out), tension_limit_g)
    batch = StepBatch(tuple(steps[i] for i in out), lo, hi, unit)
    x, _ = _refine_multistart(smap, batch, _best_starts(smap, batch, seed))
    x, cost = batched_lm(smap, batch, _sweep(smap, batch, x, sweep_iterations))
    x, cost = _follow_the_leader(smap, batch, x, cost, ftl_rounds)
    if max_dt_g is not None:
        x = _smooth(smap, batch, x, max_dt_g, ftl_rounds)
    tens = np.full((len(steps), 2 * desc.n_sections), REST_TL_G)
    tens[out] = x
    s = desc.n_sections
    rows = sections_plan_steps(smap, steps, tens[:, :s], tens[:, s:], unit)
    info: dict[str, float | str] = {"tension_limit_g": tension_limit_g,
                                    "max_dt_g": float("nan") if max_dt_g is None else max_dt_g,
                                    "approach": planned_approach(max_dt_g)}
    return SectionsPlan(name, desc.unit_names, rows, time.perf_counter() - start, info)
