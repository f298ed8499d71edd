"""The validation protocol's settings (``bendmap.validation.settings``): the paper's grid and
the checks of every option."""

import pytest

from bendmap.errors import DataError
from bendmap.validation.settings import PAPER_THETA_DEG, PAPER_TL_G, ValidationSettings


def test_defaults_are_the_papers_grid():
    s = ValidationSettings()
    assert s.theta_deg == PAPER_THETA_DEG == (8.0, 12.0, 16.0)
    assert s.tl_g == PAPER_TL_G == (150.0, 400.0, 800.0)
    assert s.approach == "bend" and s.repetitions == 1


@pytest.mark.parametrize("kw, match", [
    (dict(theta_deg=()), "theta_deg must hold at least one value"),
    (dict(theta_deg=(8, 25)), r"theta_deg: value 25 out of range 1e-09..19.1 deg"),
    (dict(theta_deg=(8, 8)), "theta_deg: values repeat"),
    (dict(theta_deg="abc"), "theta_deg must be a list of numbers"),
    (dict(tl_g=(-5,)), r"tl_g: value -5 out of range"),
    (dict(approach="sideways"), "unknown approach 'sideways'; valid: bend, release, mixed, "
                                "sequence"),
    (dict(repetitions=0), r"repetitions must be an integer in 1..100, got 0"),
    (dict(repetitions=1.5), r"repetitions must be an integer in 1..100"),
    (dict(settle_samples=-1), r"settle_samples must be an integer in 0..1000"),
    (dict(window_samples=0), r"window_samples must be an integer in 1..10000"),
    (dict(overshoot_deg=0.0), r"overshoot_deg must be in 0..10"),
    (dict(settle_s=float("nan")), r"settle_s must be in 0..60"),
])
def test_every_option_is_validated(kw, match):
    with pytest.raises(DataError, match=match):
        ValidationSettings(**kw)
