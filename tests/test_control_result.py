import math

import pytest

import bendmap.control.settings as settings
from bendmap.control.result import REASONS, TargetResult
from bendmap.errors import DataError


def _result(**kw):
    args = dict(unit="u1", theta_target_deg=10.0, tl_g=300.0, ts_g=900.0,
                theta_deg={"u1": 10.05, "u2": 3.0}, commands=3, reason="reached")
    args.update(kw)
    return TargetResult(**args)


def test_a_result_names_a_known_reason():
    with pytest.raises(DataError, match=r"TargetResult.reason 'lost'; valid: reached, budget"):
        _result(reason="lost")
    assert REASONS[0] == "reached" and "infeasible" in REASONS


def test_reached_and_the_driving_units_error():
    r = _result()
    assert r.reached
    assert r.error_deg == pytest.approx(0.05)
    assert not _result(reason="budget").reached
    nothing = _result(theta_deg={}, ts_g=math.nan, commands=0, reason="tl_range")
    assert math.isnan(nothing.error_deg)


def test_the_measured_angles_are_read_only():
    angles = {"u1": 1.0}
    r = _result(theta_deg=angles)
    angles["u1"] = 2.0  # the result keeps its own copy
    assert r.theta_deg["u1"] == 1.0
    with pytest.raises(TypeError):
        r.theta_deg["u1"] = 3.0  # type: ignore[index]


def test_still_importable_from_settings():
    assert settings.TargetResult is TargetResult and settings.REASONS is REASONS
