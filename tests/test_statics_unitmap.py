"""Tests of one unit's statics (``bendmap.statics.unitmap.UnitMap``) on a hand-made map.

Level 100 g: T_s = 100 + 10 theta on [2, 10] deg; level 200 g: T_s = 300 + 20 theta on
[4, 8] deg. At T_l = 150 g the feasible range is [3, 9] deg and T_s = 200 + 15 theta.
"""

import importlib.util
import math

import numpy as np
import pytest

from _hand_curves import line
from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.unitmap import REASONS, UnitMap


def _map(**over):
    kw = dict(n_units=1, unit="unit", direction="bend", levels_g=[100.0, 200.0],
              ts_onset_g=[120.0, 380.0], theta_onset_deg=[2.0, 4.0], theta_max_deg=[10.0, 8.0],
              theta_rest_deg=[0.0, 0.0],
              curves=(line(100.0, 10.0, 2.0, 10.0), line(300.0, 20.0, 4.0, 8.0)))
    kw.update(over)
    return UnitMap(**kw)


@pytest.fixture(scope="module")
def um():
    return _map()


def test_inverse_by_hand(um):
    assert um.ts_from_theta(5.0, 150.0) == pytest.approx(275.0, abs=1e-9)
    assert um.ts_from_theta(6.0, 100.0) == pytest.approx(160.0, abs=1e-9)
    got = um.ts_from_theta(np.array([3.0, 9.0]), np.array([150.0, 150.0]))
    np.testing.assert_allclose(got, [245.0, 335.0], atol=1e-9)
    assert isinstance(um.ts_from_theta(5.0, 150.0), float)


def test_forward_after_inverse_returns_the_angle(um):
    th = np.linspace(3.0, 9.0, 25)
    ts = um.ts_from_theta(th, np.full(th.shape, 150.0))
    np.testing.assert_allclose(um.theta_from_ts(np.full(th.shape, 150.0), ts), th, atol=1e-9)
    assert um.theta_from_ts(150.0, 275.0) == pytest.approx(5.0, abs=1e-9)


def test_forward_rests_below_the_onset_saturates_above_and_is_monotone(um):
    assert um.theta_from_ts(150.0, 200.0) == 0.0  # below T_s(3 deg) = 245 g: straight
    assert um.theta_from_ts(150.0, 5000.0) == pytest.approx(9.0)  # at the stop
    th = um.theta_from_ts(np.full(200, 150.0), np.linspace(100.0, 500.0, 200))
    assert np.all(np.diff(th) >= 0.0)


def test_feasibility_codes(um):
    codes = um.feasibility(np.array([5.0, 2.5, 9.5, 5.0, math.nan]),
                           np.array([150.0, 150.0, 150.0, 250.0, 150.0]))
    assert [REASONS[c] for c in codes] == ["ok", "below_onset", "above_max", "tl_range",
                                           "not_finite"]
    np.testing.assert_allclose(um.theta_range_deg(150.0), (3.0, 9.0))


@pytest.mark.parametrize("theta, tl, reason, match", [
    (2.5, 150.0, "below_onset", r"theta=2.5 deg is below the onset angle 3 deg at T_l=150 g"),
    (9.5, 150.0, "above_max", r"theta=9.5 deg is above the largest angle 9 deg at T_l=150 g"),
    (5.0, 250.0, "tl_range", r"T_l=250 g is outside the calibrated levels \[100, 200\] g"),
])
def test_infeasible_scalars_raise_with_reason(um, theta, tl, reason, match):
    with pytest.raises(InfeasibleError, match=match) as info:
        um.ts_from_theta(theta, tl)
    assert info.value.reason == reason
    assert str(info.value).startswith("n_units=1, unit=unit, direction=bend: ")


def test_nan_mode_and_explicit_extrapolation(um):
    got = um.ts_from_theta(np.array([5.0, 2.5]), np.array([150.0, 150.0]), errors="nan")
    assert got[0] == pytest.approx(275.0) and math.isnan(got[1])
    with pytest.raises(InfeasibleError, match=r"query 1"):
        um.ts_from_theta(np.array([5.0, 2.5]), np.array([150.0, 150.0]))
    # w = 1.5: -0.5 (100 + 10 theta) + 1.5 (300 + 20 theta) = 400 + 25 theta
    assert um.ts_from_theta(5.0, 250.0, extrapolate=True) == pytest.approx(525.0, abs=1e-9)
    with pytest.raises(DataError, match="errors must be one of raise, nan, got 'quiet'"):
        um.ts_from_theta(5.0, 150.0, errors="quiet")
    with pytest.raises(DataError, match="T_s must be >= 0 g, got -1"):
        um.theta_from_ts(150.0, -1.0)


@pytest.mark.parametrize("over, match", [
    (dict(levels_g=[100.0], ts_onset_g=[1.0], theta_onset_deg=[2.0], theta_max_deg=[9.0],
          theta_rest_deg=[0.0], curves=(line(100.0, 10.0, 2.0, 10.0),)),
     "1 T_l level\\(s\\); the map needs at least 2 to interpolate"),
    (dict(levels_g=[200.0, 100.0]), "T_l levels must be strictly ascending"),
    (dict(theta_max_deg=[10.0, 4.0]), "theta_max_deg must exceed theta_onset_deg at every level"),
    (dict(theta_rest_deg=[0.0]), r"theta_rest_deg has shape \(1,\), expected \(2,\)"),
])
def test_construction_is_validated(over, match):
    with pytest.raises(DataError, match="n_units=1, unit=unit, direction=bend: " + match):
        _map(**over)


def test_level_arrays_are_read_only(um):
    with pytest.raises(ValueError, match="read-only"):
        um.levels_g[0] = 0.0


def test_scalar_inverse_has_the_array_paths_bits_on_the_reference_map():
    from bendmap.reference import reference_map
    smap = reference_map()
    rng = np.random.default_rng(7)
    for um in smap.unit_maps:
        tl = rng.uniform(um.levels_g[0] - 50.0, um.levels_g[-1] + 50.0, 300)
        lo, hi = um.theta_range_deg(tl, extrapolate=True)
        theta = lo - 2.0 + rng.uniform(0.0, 1.0, 300) * (hi - lo + 4.0)  # all four pieces
        for extrapolate in (False, True):
            arr = um.ts_from_theta(theta, tl, errors="nan", extrapolate=extrapolate)
            one = [um.ts_from_theta(a, b, errors="nan", extrapolate=extrapolate)
                   for a, b in zip(theta.tolist(), tl.tolist(), strict=True)]
            np.testing.assert_array_equal(one, arr)
        ok = np.flatnonzero(np.isfinite(um.ts_from_theta(theta, tl, errors="nan")))
        i = int(ok[0])
        want = float(um.ts_from_theta(theta[i:i + 1], tl[i:i + 1])[0])
        for a, b in ((theta[i], tl[i]), (np.asarray(theta[i]), np.asarray(tl[i]))):
            assert um.ts_from_theta(a, b) == want  # numpy scalars and 0-d arrays
    um = smap.unit_map(3, "middle")
    assert um.ts_from_theta(12, 400) == um.ts_from_theta(12.0, 400.0)
    with pytest.raises(DataError, match="errors must be one of raise, nan, got 'x'"):
        um.ts_from_theta(12.0, 400.0, errors="x")


def test_feasibility_codes_follow_the_overwrite_rule_on_the_reference_map():
    """The vectorised codes equal the rule written out: 1 below the onset, then 2 above the
    largest angle, then 3 outside the levels, then 4 not finite (later reasons win), with the
    bounds from blend_levels; and the inverse is NaN exactly where the code is not 0."""
    from bendmap.reference import reference_map
    from bendmap.statics.levels import blend_levels, interval_from_tl

    rng = np.random.default_rng(3)
    for um in reference_map().unit_maps[:4]:
        n = 20_000
        tl = rng.uniform(um.levels_g[0] - 100, um.levels_g[-1] + 100, n)
        th = rng.uniform(-10.0, 80.0, n)
        tl[::7] = um.levels_g[rng.integers(0, um.levels_g.size, tl[::7].size)]
        th[::11] = um.theta_onset_deg[0]
        th[::13] = um.theta_max_deg[-1]
        tl[::97], th[::89], tl[::101], th[::103] = np.nan, np.inf, -np.inf, np.nan
        j, w = interval_from_tl(tl, um.levels_g)
        with np.errstate(invalid="ignore"):
            lo = blend_levels(j, w, um.theta_onset_deg)
            hi = blend_levels(j, w, um.theta_max_deg)
        want = np.zeros(n, dtype=np.int8)
        want[th < lo] = 1
        want[th > hi] = 2
        want[(tl < um.levels_g[0]) | (tl > um.levels_g[-1])] = 3
        want[~(np.isfinite(th) & np.isfinite(tl))] = 4
        got = um.feasibility(th, tl)
        assert np.array_equal(got, want)
        assert set(np.unique(got).tolist()) == {0, 1, 2, 3, 4}
        with np.errstate(invalid="ignore"):
            ts = um.ts_from_theta(th, tl, errors="nan")
        assert np.array_equal(np.isnan(ts), got != 0)


@pytest.mark.skipif(importlib.util.find_spec("numba") is None, reason="numba not installed")
def test_compiled_batched_inverse_has_the_numpy_path_s_bits_on_the_reference_map(monkeypatch):
    """bendmap.statics._numba_inverse against the numpy path: every T_s and every NaN the same
    (all four pieces, outside the levels, at the levels, non-finite; raise, nan, extrapolate)."""
    from bendmap.reference import reference_map

    rng = np.random.default_rng(11)
    for um in reference_map().unit_maps:
        n = 5000
        tl = rng.uniform(um.levels_g[0] - 100, um.levels_g[-1] + 100, n)
        lo, hi = um.theta_range_deg(np.clip(tl, um.levels_g[0], um.levels_g[-1]))
        th = lo - 3.0 + rng.uniform(0.0, 1.0, n) * (hi - lo + 6.0)
        tl[::7] = um.levels_g[rng.integers(0, um.levels_g.size, tl[::7].size)]
        tl[::97], th[::89], tl[::101], th[::103] = np.nan, np.inf, -np.inf, np.nan
        got = {}
        for kernel in ("numba", "numpy"):
            monkeypatch.setenv("BENDMAP_KERNEL", kernel)
            with np.errstate(invalid="ignore"):
                got[kernel] = [um.ts_from_theta(th, tl, errors="nan"),
                               um.ts_from_theta(th, tl, errors="nan", extrapolate=True),
                               um.ts_from_theta(th.reshape(50, 100), tl.reshape(50, 100),
                                                errors="nan")]
            with pytest.raises(InfeasibleError) as err, np.errstate(invalid="ignore"):
                um.ts_from_theta(th, tl)
            got[kernel].append(str(err.value))
        for a, b in zip(got["numba"][:3], got["numpy"][:3], strict=True):
            np.testing.assert_array_equal(a, b)
        assert got["numba"][3] == got["numpy"][3]
        assert np.isfinite(got["numba"][0]).sum() > n // 3  # feasible queries were compared
