"""A global floor on the map for multi-section plans: a diagnostic, not a planner (issue 13).

It answers "how close can any tension schedule come to the path *on the map*, step by step?"
without history: per step, the map's forward with the joints still in the channel straight
(:meth:`SectionsRelease.forward_free`, what ``sections-history`` predicts with) is evaluated on a
dense scrambled Sobol sample of every active section's ``(T_l, T_s)`` (one batched forward per
chunk), and ``n_refine`` samples are refined together (half of them the best, half the best of
each of as many blocks of the sequence) with the batched bounded Levenberg-Marquardt of
:mod:`bendmap.planning.sections_batch`; the best is kept. The samples of one seed are nested
(the first ``2^m`` of ``2^n``), so the raw best never rises with the sample count, and a floor
that stops falling as the count grows is not a search artefact.

Two boxes:

* ``both_sides=False``: the planners' limits (:func:`bounds_of_steps`): ``T_l`` in the section's
  calibrated levels (up to 6 kg), ``T_s`` from the lowest level to 6 kg;
* ``both_sides=True``: a section bends either way, the larger tension decides: the smaller of
  the pair in the calibrated levels, the larger up to 6 kg on either tendon (the unit is
  symmetric; the map takes the smaller tension as its level).
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from bendmap.errors import DataError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.scoring import rss_from_outside_theta
from bendmap.planning.sections_batch import StepBatch, batched_lm
from bendmap.planning.sections_ftl import bounds_of_steps
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    TENSION_LIMIT_G,
    SectionsStep,
    sections_insertion_steps,
    unit_of,
)
from bendmap.robot import RobotDescription
from bendmap.statics.section_release import SectionsRelease

__all__ = ["MapFloor", "map_floor_from_path", "rss_on_map", "N_SAMPLES", "N_REFINE"]

#: Scrambled Sobol samples per step (a power of two).
N_SAMPLES = 2 ** 13
#: Samples refined per step by the batched Levenberg-Marquardt.
N_REFINE = 256
_LM_ITERATIONS = 30
_CHUNK = 2 ** 14


@dataclass(frozen=True)
class MapFloor:
    """The map's global floor of one path.

    ``tensions_g`` (K, 2 S) the best tensions per step (``T_l`` then ``T_s``, distal first),
    ``rss_mm`` (K,) their map score, ``sample_rss_mm`` (K,) the best raw sample's (before the
    refinement); NaN where no unit is outside; ``mean_rss_mm`` over the steps with a unit out.
    """

    tensions_g: np.ndarray
    rss_mm: np.ndarray
    sample_rss_mm: np.ndarray
    mean_rss_mm: float
    n_samples: int
    n_refine: int
    both_sides: bool


class _FreeMap:
    """``forward`` of the release with the distal ``n_free`` joints free (what
    :func:`bendmap.planning.sections_batch.residuals_from_tensions` asks of a map)."""

    def __init__(self, rel: SectionsRelease, n_free: int) -> None:
        self.rel, self.n_free = rel, n_free

    def forward(self, tl: np.ndarray, ts: np.ndarray, errors: str = "nan") -> SimpleNamespace:
        return SimpleNamespace(theta_deg=self.rel.forward_free(tl, ts, self.n_free))


def rss_on_map(rel: SectionsRelease, st: SectionsStep, x_g: np.ndarray,
               desc: RobotDescription) -> np.ndarray:
    """``rss_mm`` (Q,) of tensions ``x_g`` (Q, 2 S) at one step on the map with the channel's
    joints straight; inf where the map has no answer for an outside joint."""
    s = desc.n_sections
    th = rel.forward_free(x_g[:, :s], x_g[:, s:], st.n_outside)[:, :st.n_outside]
    bad = ~np.isfinite(th).all(axis=1)
    rss = rss_from_outside_theta(np.nan_to_num(th), st.insertion, unit=unit_of(desc))
    return np.where(bad, np.inf, rss)


def _boxes(desc: RobotDescription, steps: tuple[SectionsStep, ...], limit_g: float,
           both_sides: bool) -> tuple[np.ndarray, np.ndarray]:
    """The refinement's bounds (K, 2 S) [gf]: the planners', or for ``both_sides`` both
    tensions of an active section from its lowest level to ``limit_g``."""
    lo, hi = bounds_of_steps(desc, steps, limit_g)
    if both_sides:
        s = desc.n_sections
        active = hi[:, :s] - lo[:, :s] > 1e-9
        hi[:, :s] = np.where(active, hi[:, s:], hi[:, :s])
    return lo, hi


def _samples(desc: RobotDescription, st: SectionsStep, lo: np.ndarray, hi: np.ndarray,
             unit_box: np.ndarray, limit_g: float, both_sides: bool) -> np.ndarray:
    """Points (N, 2 S) of the step's box from unit-cube points (N, 2 n_active)."""
    s, a = desc.n_sections, st.n_active
    x = np.tile(lo, (len(unit_box), 1))
    if not both_sides:
        cols = np.concatenate([np.arange(a), s + np.arange(a)])
        x[:, cols] = lo[cols] + unit_box * (hi[cols] - lo[cols])
        return x
    lv_lo = np.array([sec.tl_levels_g[0] for sec in desc.sections])[:a]
    lv_hi = np.array([min(sec.tl_levels_g[-1], limit_g) for sec in desc.sections])[:a]
    small = lv_lo + unit_box[:, :a] * (lv_hi - lv_lo)
    d = (2.0 * unit_box[:, a:] - 1.0) * (limit_g - small)  # > 0: T_s the larger
    x[:, :a] = small + np.maximum(-d, 0.0)
    x[:, s:s + a] = small + np.maximum(d, 0.0)
    return x


def _starts(cand: np.ndarray, c: np.ndarray, order: np.ndarray, n_refine: int) -> np.ndarray:
    """The refinement's starts: the ``n_refine // 2`` best samples, and the best of each of
    ``n_refine - n_refine // 2`` consecutive blocks of the Sobol sequence (each block is spread
    over the whole box, so the starts do not all lie in the best sample's basin); finite only."""
    n_best = n_refine // 2
    blocks = np.array_split(np.arange(len(c)), max(1, min(n_refine - n_best, len(c))))
    pick = np.concatenate([order[:n_best], [b[int(np.argmin(c[b]))] for b in blocks
                                            if n_refine - n_best]]).astype(int)
    pick = np.unique(pick)
    return cand[pick[np.isfinite(c[pick])]]


def map_floor_from_path(rel: SectionsRelease, path: ReferencePath, desc: RobotDescription, *,
                        n_samples: int = N_SAMPLES, n_refine: int = N_REFINE,
                        both_sides: bool = False, seed: int = 0, step_mm: float | None = None,
                        limit_g: float = TENSION_LIMIT_G, warm: bool = False) -> MapFloor:
    """The map's global floor along ``path`` (module docstring): per step ``n_samples``
    scrambled Sobol tensions (a power of two; seed ``seed``, the same points at every step of
    the same number of active sections), ``n_refine`` of them (half the best, half the best
    of each block of the sequence) refined by batched LM; with
    ``warm`` the previous step's floor (clipped into this step's box) is one more sample (the
    samples are then no longer nested across counts)."""
    from scipy.stats import qmc

    if not isinstance(rel, SectionsRelease):
        raise DataError("the map floor needs a SectionsRelease (its forward_free)")
    m = int(np.log2(n_samples)) if n_samples >= 1 else -1
    if m < 0 or 2 ** m != n_samples:
        raise DataError(f"n_samples={n_samples!r} must be a power of two (1, 2, 4, ...)")
    if n_refine < 0:
        raise DataError(f"n_refine={n_refine!r} must be >= 0")
    steps = sections_insertion_steps(path, desc, step_mm=step_mm)
    lo, hi = _boxes(desc, steps, limit_g, both_sides)
    s = desc.n_sections
    xs = np.full((len(steps), 2 * s), REST_TL_G)
    rss, raw = np.full(len(steps), np.nan), np.full(len(steps), np.nan)
    boxes: dict[int, np.ndarray] = {}
    for k, st in enumerate(steps):
        if not st.n_outside:
            continue
        if st.n_active not in boxes:
            boxes[st.n_active] = qmc.Sobol(2 * st.n_active, scramble=True,
                                           seed=seed).random_base2(m)
        cand = _samples(desc, st, lo[k], hi[k], boxes[st.n_active], limit_g, both_sides)
        if warm and k and np.isfinite(rss[k - 1]):
            cand = np.vstack([cand, np.clip(xs[k - 1], lo[k], hi[k])[None]])
        c = np.concatenate([rss_on_map(rel, st, cand[i:i + _CHUNK], desc)
                            for i in range(0, len(cand), _CHUNK)])
        order = np.argsort(c, kind="stable")
        best_x, best_c = cand[order[0]], float(c[order[0]])
        raw[k] = best_c
        top = _starts(cand, c, order, n_refine)
        if len(top):
            batch = StepBatch((st,) * len(top), np.tile(lo[k], (len(top), 1)),
                              np.tile(hi[k], (len(top), 1)), unit_of(desc))
            x_lm, _ = batched_lm(_FreeMap(rel, st.n_outside), batch, top,
                                 iterations=_LM_ITERATIONS)
            c_lm = rss_on_map(rel, st, x_lm, desc)
            i = int(np.argmin(c_lm))
            if c_lm[i] < best_c:
                best_x, best_c = x_lm[i], float(c_lm[i])
        xs[k], rss[k] = best_x, best_c
    out = np.isfinite(rss)
    return MapFloor(xs, rss, raw, float(np.mean(rss[out])) if out.any() else float("nan"),
                    int(n_samples), int(n_refine), bool(both_sides))
