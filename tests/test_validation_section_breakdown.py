"""Where a multi-section validation's error ratio goes: targets, sections, trials (issue 12)."""

import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.validation.section_breakdown import ratio_breakdown_from_results
from bendmap.validation.sections import SectionValidationResult, SectionValidationRow


def _result(n_sections, seed, errors, status=None):
    """A result of one seed: ``errors[target][section - 1]`` = measured - target [deg]."""
    rows = []
    for t, errs in enumerate(errors):
        for j, e in enumerate(errs):
            st = (status or {}).get((t, j + 1), "ok")
            meas = 20.0 + e if st != "infeasible" else float("nan")
            rows.append(SectionValidationRow(t, j + 1, 200.0, 400.0, 20.0, meas,
                                             abs(meas - 20.0), 5 * abs(meas - 20.0), st))
    return SectionValidationResult(n_sections, "composed", "twin", tuple(rows), {"seed": seed})


BASE = [_result(1, 0, [[0.4], [-0.2]]), _result(1, 1, [[-0.4], [0.2]])]  # mean abs 0.3
#: two seeds, two targets, two sections; target 1's s2 breaks loose on seed 1 (+6 deg)
RUNS = [_result(2, 0, [[0.5, -0.5], [0.3, 0.1]]),
        _result(2, 1, [[-0.5, 0.5], [0.3, 6.0]], status={(0, 1): "closest"})]


def test_ratio_allowed_mean_and_excess_add_up_over_the_cells():
    b = ratio_breakdown_from_results(BASE, RUNS)
    abs_sum = 0.5 + 0.5 + 0.3 + 0.1 + 0.5 + 0.5 + 0.3 + 6.0
    assert b.n_sections == 2 and b.base_mean_deg == pytest.approx(0.3)
    assert b.mean_deg == pytest.approx(abs_sum / 8)
    assert b.ratio == pytest.approx(abs_sum / 8 / 0.3)
    assert b.allowed_mean_deg == pytest.approx(0.45)
    assert b.excess_deg == pytest.approx(abs_sum - 8 * 0.45)
    assert sum(c.excess_deg for c in b.cells) == pytest.approx(b.excess_deg)


def test_cells_hold_mean_signed_sd_and_the_seed_of_their_largest_trial():
    b = ratio_breakdown_from_results(BASE, RUNS)
    cells = {(c.target, c.section): c for c in b.cells}
    assert list(cells) == [(0, 1), (0, 2), (1, 1), (1, 2)]
    c = cells[1, 2]
    assert c.n_trials == 2 and c.mean_abs_deg == pytest.approx(3.05)
    assert c.signed_mean_deg == pytest.approx(3.05)
    assert c.sd_deg == pytest.approx(np.std([0.1, 6.0], ddof=1))
    assert (c.max_abs_deg, c.seed_of_max) == (pytest.approx(6.0), 1)
    assert cells[0, 1].signed_mean_deg == pytest.approx(0.0)  # +0.5 and -0.5 cancel
    assert cells[1, 1].excess_deg == pytest.approx(0.6 - 2 * 0.45)  # under the allowed mean


def test_scatter_is_what_a_constant_correction_per_cell_would_leave():
    b = ratio_breakdown_from_results(BASE, RUNS)
    # two trials per cell: each lies half their difference from the cell's median
    dev = [0.5, 0.5, 0.0, 2.95] * 2
    assert b.scatter_mean_deg == pytest.approx(np.mean(dev))
    assert b.scatter_ratio == pytest.approx(np.mean(dev) / 0.3)
    shifted = [_result(2, r.meta["seed"], [[e + 1.0 for e in errs] for errs in tgt])
               for r, tgt in zip(RUNS, ([[0.5, -0.5], [0.3, 0.1]], [[-0.5, 0.5], [0.3, 6.0]]),
                                 strict=True)]
    moved = ratio_breakdown_from_results(BASE, shifted)
    assert moved.scatter_mean_deg == pytest.approx(b.scatter_mean_deg)  # a bias is not scatter
    assert moved.mean_deg != pytest.approx(b.mean_deg)


def test_ratio_without_a_target_leaves_it_out_at_both_sizes():
    b = ratio_breakdown_from_results(BASE, RUNS)
    without = dict(b.ratio_without_target)
    assert without[1] == pytest.approx(0.5 / 0.4)  # target 0 alone: 0.5 at S = 2, 0.4 at S = 1
    assert without[0] == pytest.approx((0.3 + 0.1 + 0.3 + 6.0) / 4 / 0.2)


def test_largest_trials_come_first_with_their_seed():
    b = ratio_breakdown_from_results(BASE, RUNS, n_largest=2)
    assert len(b.largest_trials) == 2
    first = b.largest_trials[0]
    assert (first.target, first.section, first.seed) == (1, 2, 1)
    assert first.signed_error_deg == pytest.approx(6.0)
    assert abs(b.largest_trials[1].signed_error_deg) == pytest.approx(0.5)


def test_rows_not_commanded_are_left_out():
    runs = [RUNS[0], _result(2, 1, [[-0.5, 0.5], [0.3, 6.0]], status={(1, 2): "infeasible"})]
    b = ratio_breakdown_from_results(BASE, runs)
    cells = {(c.target, c.section): c for c in b.cells}
    assert cells[1, 2].n_trials == 1 and math.isnan(cells[1, 2].sd_deg)
    assert b.mean_deg == pytest.approx((0.5 + 0.5 + 0.3 + 0.1 + 0.5 + 0.5 + 0.3) / 7)


def test_bad_input_is_refused():
    with pytest.raises(DataError, match="same seeds"):
        ratio_breakdown_from_results(BASE[:1], RUNS)
    with pytest.raises(DataError, match="base of one section"):
        ratio_breakdown_from_results(RUNS, RUNS)
    with pytest.raises(DataError, match="target_ratio"):
        ratio_breakdown_from_results(BASE, RUNS, target_ratio=0.0)
    with pytest.raises(DataError, match="n_largest"):
        ratio_breakdown_from_results(BASE, RUNS, n_largest=-1)
    with pytest.raises(DataError, match="no validation results"):
        ratio_breakdown_from_results([], RUNS)
    no_seed = SectionValidationResult(2, "composed", "twin", RUNS[0].rows, {})
    with pytest.raises(DataError, match="without its seed"):
        ratio_breakdown_from_results(BASE, [no_seed, RUNS[1]])
    with pytest.raises(DataError, match="results: seed 0 given twice"):
        ratio_breakdown_from_results(BASE, [RUNS[0], RUNS[0]])
    isolated = [SectionValidationResult(1, "isolated", "twin", r.rows, r.meta) for r in BASE]
    with pytest.raises(DataError, match="methods composed, isolated: give one method"):
        ratio_breakdown_from_results(isolated, RUNS)
