"""The validation rows and their summaries (``bendmap.validation.result``)."""

import math

import pytest

from bendmap.validation.result import ValidationRow, summary_from_rows


def test_summary_means_and_sample_standard_deviations():
    def row(err, pct, status="ok"):
        return ValidationRow(n_units=1, unit="unit", approach="bend", repetition=0,
                             theta_target_deg=10.0, tl_g=400.0, ts_g=900.0, branch="bend",
                             theta_start_deg=0.0, theta_measured_deg=10.0 + err,
                             abs_error_deg=err, pct_error=pct, status=status)

    nan = float("nan")
    rows = [row(1.0, 10.0), row(2.0, 20.0), row(4.0, 40.0), row(nan, nan, "above_max")]
    s = summary_from_rows(rows)
    # by hand: mean 7/3, sum of squared deviations (16 + 1 + 25) / 9 over n - 1 = 2
    assert s["mean_abs_error_deg"] == pytest.approx(7 / 3)
    assert s["std_abs_error_deg"] == pytest.approx(math.sqrt(42 / 9 / 2))
    assert s["mean_pct_error"] == pytest.approx(70 / 3)
    assert s["std_pct_error"] == pytest.approx(10 * math.sqrt(42 / 9 / 2))
    assert s["max_abs_error_deg"] == 4.0
    assert (s["n_points"], s["n_not_commanded"]) == (3, 1)
    one = summary_from_rows(rows[:1])
    assert (one["mean_abs_error_deg"], one["std_abs_error_deg"]) == (1.0, 0.0)
    assert math.isnan(summary_from_rows(rows[3:])["mean_abs_error_deg"])


def test_validation_row_is_keyword_only():
    with pytest.raises(TypeError, match="positional"):
        ValidationRow(1, "unit", "bend", 0, 10.0, 400.0, 900.0, "bend", 0.0,  # type: ignore[misc]
                      10.0, 0.0, 0.0)
