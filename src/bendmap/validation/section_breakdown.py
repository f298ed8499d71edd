"""What holds a multi-section validation's error ratio up: per target, section and trial.

Issue 12 asks the composed S-section error at most ``target_ratio`` times its one-section
error (``docs/multisection.md``). Given both runs over the same seeds (one
:class:`~bendmap.validation.sections.SectionValidationResult` per seed and robot size), the
breakdown says where the S-section rows' error goes:

- the ratio of the mean abs. section-bend errors and the S-section mean it allows
  (``target_ratio`` x the one-section mean);
- the excess [deg]: the sum of the S-section rows' abs. errors beyond what that allowed mean
  gives them (negative where the ratio is met: the slack);
- every (target, section) cell: its rows' mean abs., signed mean and sd over the seeds, its
  largest abs. error and the seed of it, and its excess (its sum beyond the allowed mean;
  cells under it are negative, so the cells' excesses add up to the total);
- the scatter: the S-section rows' mean abs. deviation from their cell's median over the
  seeds, what a constant correction per cell (an oracle of every cell's bias) would leave, and
  its ratio to the one-section mean;
- the ratio like for like without one target (left out at both sizes);
- the largest trials (one row: a target, section and seed).

Only the commanded rows count (:data:`~bendmap.validation.sections.COMMANDED`, as the summary).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError
from bendmap.validation.sections import COMMANDED, SectionValidationResult

__all__ = ["CellError", "TrialError", "RatioBreakdown", "ratio_breakdown_from_results"]


@dataclass(frozen=True)
class CellError:
    """One (target, section) cell of the S-section run over the seeds [deg]."""

    target: int
    section: int
    n_trials: int
    mean_abs_deg: float
    signed_mean_deg: float
    sd_deg: float
    max_abs_deg: float
    seed_of_max: int
    excess_deg: float


@dataclass(frozen=True)
class TrialError:
    """One row of the S-section run: its target, section (1 = distal), seed and error [deg]."""

    target: int
    section: int
    seed: int
    signed_error_deg: float


@dataclass(frozen=True)
class RatioBreakdown:
    """:func:`ratio_breakdown_from_results`: the ratio and where the S-section error goes."""

    n_sections: int
    base_mean_deg: float
    mean_deg: float
    ratio: float
    target_ratio: float
    allowed_mean_deg: float
    excess_deg: float
    scatter_mean_deg: float
    scatter_ratio: float
    cells: tuple[CellError, ...]
    ratio_without_target: tuple[tuple[int, float], ...]
    largest_trials: tuple[TrialError, ...]


def _rows(results: Sequence[SectionValidationResult], name: str
          ) -> list[tuple[int, int, int, float]]:
    """(target, section, seed, signed error) of every commanded row of ``results``."""
    if not results:
        raise DataError(f"{name}: no validation results given")
    out, seeds = [], set()
    for res in results:
        if "seed" not in res.meta:
            raise DataError(f"{name}: a result without its seed in meta")
        seed = int(res.meta["seed"])
        if seed in seeds:
            raise DataError(f"{name}: seed {seed} given twice (one result per seed)")
        seeds.add(seed)
        out += [(r.target, r.section, seed, r.bend_measured_deg - r.bend_target_deg)
                for r in res.rows if r.status in COMMANDED]
    if not out:
        raise DataError(f"{name}: no commanded rows")
    return out


def ratio_breakdown_from_results(base: Sequence[SectionValidationResult],
                                 results: Sequence[SectionValidationResult], *,
                                 target_ratio: float = 1.5, n_largest: int = 10
                                 ) -> RatioBreakdown:
    """The breakdown (module docstring) of ``results`` (one per seed, S sections) against
    ``base`` (the same method and seeds on one section), ``target_ratio`` the issue's 1.5,
    ``n_largest`` trials listed."""
    if not (math.isfinite(target_ratio) and target_ratio > 0):
        raise DataError(f"target_ratio={target_ratio!r} must be a positive number")
    if isinstance(n_largest, bool) or not isinstance(n_largest, int) or n_largest < 0:
        raise DataError(f"n_largest={n_largest!r} must be an integer >= 0")
    if not base or not results:
        raise DataError("no validation results given: one per seed for each robot size")
    sizes = {r.n_sections for r in results}
    if len(sizes) != 1 or {r.n_sections for r in base} != {1}:
        raise DataError(f"results of {sorted(sizes)} sections against a base of "
                        f"{sorted({r.n_sections for r in base})}: give one robot size each, "
                        "the base of one section")
    methods = sorted({r.method for r in (*base, *results)})
    if len(methods) != 1:
        raise DataError(f"base and results of methods {', '.join(methods)}: give one method")
    b_rows, rows = _rows(base, "base"), _rows(results, "results")
    if sorted({s for _, _, s, _ in b_rows}) != sorted({s for _, _, s, _ in rows}):
        raise DataError("base and results must hold the same seeds")
    b_abs = np.abs([e for *_, e in b_rows])
    err = np.array([e for *_, e in rows])
    allowed = target_ratio * float(b_abs.mean())
    cells, dev = [], np.zeros(len(rows))
    for t, j in sorted({(t, j) for t, j, _, _ in rows}):
        idx = [k for k, (tt, jj, _, _) in enumerate(rows) if (tt, jj) == (t, j)]
        e = err[idx]
        dev[idx] = np.abs(e - np.median(e))
        k_max = idx[int(np.argmax(np.abs(e)))]
        cells.append(CellError(t, j, len(e), float(np.abs(e).mean()), float(e.mean()),
                               float(np.std(e, ddof=1)) if len(e) > 1 else float("nan"),
                               float(np.abs(e).max()), rows[k_max][2],
                               float(np.abs(e).sum() - allowed * len(e))))
    without = []
    for t in sorted({t for t, *_ in rows}):
        a = np.abs([e for tt, *_, e in rows if tt != t])
        b = np.abs([e for tt, *_, e in b_rows if tt != t])
        without.append((t, float(a.mean() / b.mean()) if len(a) and len(b) else float("nan")))
    order = np.argsort(-np.abs(err), kind="stable")[:n_largest]
    largest = tuple(TrialError(rows[k][0], rows[k][1], rows[k][2], float(err[k]))
                    for k in order)
    mean, b_mean = float(np.abs(err).mean()), float(b_abs.mean())
    return RatioBreakdown(sizes.pop(), b_mean, mean, mean / b_mean, float(target_ratio),
                          allowed, float(np.abs(err).sum() - allowed * len(err)),
                          float(dev.mean()), float(dev.mean()) / b_mean,
                          tuple(cells), tuple(without), largest)
