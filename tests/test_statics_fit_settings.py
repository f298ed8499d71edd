"""Tests of bendmap.statics.fit_settings: the fit settings' validation and serialisation."""

import pytest

from bendmap.errors import DataError
from bendmap.statics.fit_settings import FitSettings


@pytest.mark.parametrize("kwargs,match", [
    ({"orders": (0,)}, r"orders must be integers in 1..7, got \(0,\)"),
    ({"orders": ()}, "orders must be integers"),
    ({"criterion": "r2"}, r"unknown criterion 'r2'; valid: aicc, bic, cv"),
    ({"cv_folds": 1}, "cv_folds must be an integer >= 2"),
    ({"piecewise_alpha": 1.5}, r"piecewise_alpha must be in \(0, 1\)"),
    ({"piecewise_min_gain": 1.0}, r"piecewise_min_gain must be in \[0, 1\)"),
    ({"n_breakpoints": 2}, "n_breakpoints must be an integer >= 3"),
    ({"min_piece_fraction": 0.6}, r"min_piece_fraction must be in \(0, 0.5\)"),
    ({"stop_tol_deg": -1.0}, "stop_tol_deg must be >= 0"),
])
def test_settings_are_validated(kwargs, match):
    with pytest.raises(DataError, match=match):
        FitSettings(**kwargs)


def test_settings_normalise_orders_and_serialise():
    st = FitSettings(orders=(5, 3, 4, 3))
    assert st.orders == (3, 4, 5)
    assert st.to_dict()["orders"] == [3, 4, 5]
    assert FitSettings(**{**st.to_dict(), "orders": (3, 4, 5)}) == st
