"""Tests of bendmap.statics.map: the interpolated map, feasibility, forward/inverse."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bendmap.errors import DataError, InfeasibleError
from bendmap.naming import unit_names
from bendmap.reference import reference_map, reference_sweeps
from bendmap.statics.curve import ts_from_curve
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.map import REASONS, map_from_sweeps, sweeps_sha256
from bendmap.sweeps.table import Sweeps, concat_sweeps
from synth_sweeps import cubic_for, sweeps_of

UNITS = [(n, u) for n in (1, 2, 3) for u in unit_names(n)]


@pytest.fixture(scope="module")
def smap():
    return reference_map()


def test_reference_map_covers_every_unit_and_branch(smap):
    assert smap.sizes() == (1, 2, 3)
    for n, u in UNITS:
        for d in ("bend", "release"):
            um = smap.unit_map(n, u, d)
            assert um.levels_g.tolist() == [100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0]
    assert smap.source_sha256 == sweeps_sha256(reference_sweeps())


@pytest.mark.parametrize("n,unit", UNITS)
def test_interpolation_reproduces_each_level_curve(smap, n, unit):
    um = smap.unit_map(n, unit)
    for tl, fit in zip(um.levels_g, um.curves, strict=True):
        th = np.linspace(fit.theta_min_deg, fit.theta_max_deg, 41)
        got = smap.ts_from_theta(th, np.full_like(th, tl), n_units=n, unit=unit)
        np.testing.assert_allclose(got, ts_from_curve(fit, th), rtol=0, atol=1e-9)


def test_between_levels_is_linear_in_tl(smap):
    um = smap.unit_map(3, "middle")
    th = 10.0
    a, b = (ts_from_curve(c, th) for c in um.curves[2:4])  # 300 and 500 g
    got = smap.ts_from_theta(th, 350.0, n_units=3, unit="middle")
    assert got == pytest.approx(a + 0.25 * (b - a), abs=1e-9)


def test_scalar_and_array_inverse_agree(smap):
    th = np.array([6.0, 9.5, 14.0])
    tl = np.array([150.0, 420.0, 990.0])
    arr = smap.ts_from_theta(th, tl, n_units=2, unit="proximal")
    sc = [smap.ts_from_theta(float(a), float(b), n_units=2, unit="proximal")
          for a, b in zip(th, tl, strict=True)]
    np.testing.assert_allclose(arr, sc, rtol=0, atol=1e-9)


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(UNITS), st.floats(0.0, 1.0), st.floats(0.0, 1.0),
       st.sampled_from(["bend", "release"]))
def test_forward_inverts_inverse(n_unit, a, b, direction):
    n, unit = n_unit
    smap = reference_map()
    um = smap.unit_map(n, unit, direction)
    tl = float(um.levels_g[0] + a * (um.levels_g[-1] - um.levels_g[0]))
    lo, hi = um.theta_range_deg(tl)
    assert lo == pytest.approx(np.interp(tl, um.levels_g, um.theta_onset_deg), abs=1e-12)
    assert hi == pytest.approx(np.interp(tl, um.levels_g, um.theta_max_deg), abs=1e-12)
    theta = min(max(lo + b * (hi - lo), lo), hi)
    ts = smap.ts_from_theta(theta, tl, n_units=n, unit=unit, direction=direction)
    back = smap.theta_from_ts(tl, ts, n_units=n, direction=direction)[unit]
    assert abs(back - theta) <= 1e-6
    arr = smap.theta_from_ts(np.array([tl, tl]), np.array([ts, ts]), n_units=n,
                             direction=direction)[unit]
    assert np.all(np.abs(arr - theta) <= 1e-6)  # the vectorised path too


def test_forward_below_onset_is_straight_and_saturates_at_stop(smap):
    um = smap.unit_map(1, "unit")
    out = smap.theta_from_ts(np.array([500.0, 500.0]), np.array([500.0, 1e4]), n_units=1)
    assert out["unit"][0] == 0.0
    assert out["unit"][1] == pytest.approx(np.interp(500.0, um.levels_g, um.theta_max_deg))


def test_ts_calibrated_max_is_where_the_last_unit_saturates(smap):
    """Above it every unit is at its largest calibrated angle: the forward is held there."""
    top = smap.ts_calibrated_max_g(500.0, n_units=3)
    held = smap.theta_from_ts(500.0, [top, top + 1.0, 2.0 * top], n_units=3)
    for u in unit_names(3):
        assert held[u][0] == held[u][1] == held[u][2]
    below = smap.theta_from_ts(500.0, top - 20.0, n_units=3)
    assert any(below[u] < held[u][0] for u in unit_names(3))
    assert smap.ts_calibrated_max_g(500.0, n_units=1) < top  # one unit saturates sooner
    with pytest.raises(InfeasibleError, match="T_l=1100 g is outside the calibrated levels"):
        smap.ts_calibrated_max_g(1100.0, n_units=3)


def test_theta_range_raises_outside_the_levels_unless_extrapolating(smap):
    um = smap.unit_map(3, "distal")
    with pytest.raises(InfeasibleError, match=r"n_units=3, unit=distal, direction=bend: "
                                              r"T_l=1100 g is outside the calibrated levels "
                                              r"\[100, 1000\] g") as ei:
        um.theta_range_deg(np.array([500.0, 1100.0]))
    assert ei.value.reason == "tl_range" and ei.value.closest == {"tl_g": 1000.0}
    lo, hi = um.theta_range_deg(1100.0, extrapolate=True)  # the end interval continued
    lv, on, mx = um.levels_g, um.theta_onset_deg, um.theta_max_deg
    w = (1100.0 - lv[-2]) / (lv[-1] - lv[-2])
    assert lo == pytest.approx(on[-2] + w * (on[-1] - on[-2]), abs=1e-12)
    assert hi == pytest.approx(mx[-2] + w * (mx[-1] - mx[-2]), abs=1e-12)


def test_feasibility_boundaries(smap):
    um = smap.unit_map(3, "distal")
    tl = 600.0
    lo, hi = um.theta_range_deg(tl)
    th = np.array([lo - 1e-9, lo, hi, hi + 1e-9, 10.0, 10.0])
    tls = np.array([tl, tl, tl, tl, 99.9, 1000.1])
    codes = smap.feasibility(th, tls, n_units=3, unit="distal")
    assert [REASONS[c] for c in codes] == ["below_onset", "ok", "ok", "above_max", "tl_range",
                                           "tl_range"]
    ts = smap.ts_from_theta(th, tls, n_units=3, unit="distal", errors="nan")
    assert np.isnan(ts).tolist() == [True, False, False, True, True, True]


def test_scalar_infeasible_raises_with_reason_and_closest(smap):
    with pytest.raises(InfeasibleError, match=r"below the onset angle .* \(pre-bending") as ei:
        smap.ts_from_theta(0.5, 400.0, n_units=1, unit="unit")
    assert ei.value.reason == "below_onset"
    um = smap.unit_map(1, "unit")
    assert ei.value.closest["theta_deg"] == pytest.approx(np.interp(400.0, um.levels_g,
                                                                     um.theta_onset_deg))
    with pytest.raises(InfeasibleError, match=r"T_l=1200 g is outside the calibrated levels "
                                              r"\[100, 1000\] g") as ei:
        smap.ts_from_theta(10.0, 1200.0, n_units=1, unit="unit")
    assert ei.value.reason == "tl_range" and ei.value.closest["tl_g"] == 1000.0
    with pytest.raises(InfeasibleError, match="above the largest angle"):
        smap.ts_from_theta(25.0, 400.0, n_units=1, unit="unit")
    with pytest.raises(InfeasibleError, match=r"query 1; 1 of 2 infeasible"):
        smap.ts_from_theta([10.0, 25.0], 400.0, n_units=1, unit="unit")


def test_extrapolation_is_explicit(smap):
    v = smap.ts_from_theta(10.0, 1100.0, n_units=1, unit="unit", extrapolate=True)
    a = smap.ts_from_theta(10.0, 900.0, n_units=1, unit="unit")
    b = smap.ts_from_theta(10.0, 1000.0, n_units=1, unit="unit")
    assert v == pytest.approx(b + (b - a), abs=1e-9)


def test_bad_arguments(smap):
    with pytest.raises(DataError, match=r"unknown unit 'middle' for n_units=2; valid: distal, "
                                        r"proximal"):
        smap.ts_from_theta(10.0, 400.0, n_units=2, unit="middle")
    with pytest.raises(DataError, match="errors must be one of raise, nan"):
        smap.ts_from_theta(10.0, 400.0, n_units=1, unit="unit", errors="ignore")
    with pytest.raises(DataError, match=r"map has no curves for n_units=4"):
        smap.ts_from_theta(10.0, 400.0, n_units=4, unit="distal")
    with pytest.raises(DataError, match=r"T_s must be >= 0 g"):
        smap.theta_from_ts(400.0, -1.0, n_units=1)
    with pytest.raises(InfeasibleError, match="outside the calibrated levels"):
        smap.theta_from_ts(50.0, 400.0, n_units=1)


def test_map_needs_two_levels():
    sw = reference_sweeps()
    one = sw.take((sw.n_units == 1) & (sw.tl_g == 500.0))
    with pytest.raises(DataError, match=r"1 T_l level\(s\); the map needs at least 2"):
        map_from_sweeps(one)


# ----- synthetic sweeps with known polynomial curves ---------------------------------------

TLS = (100.0, 300.0, 600.0, 1000.0)


@pytest.fixture(scope="module")
def synth():
    curves = {(u, tl): cubic_for(tl, 1.0 + 0.2 * k) for tl in TLS
              for k, u in enumerate(unit_names(2))}
    sw = sweeps_of(curves, n_units=2)
    return curves, map_from_sweeps(sw, FitSettings(orders=(3,), piecewise=False))


def test_map_recovers_polynomial_curves_exactly(synth):
    curves, smap = synth
    th = np.linspace(3.0, 19.0, 25)
    for (unit, tl), coef in curves.items():
        got = smap.ts_from_theta(th, tl, n_units=2, unit=unit)
        np.testing.assert_allclose(got, np.polynomial.Polynomial(coef)(th), rtol=1e-10, atol=1e-7)
    um = smap.unit_map(2, "distal")
    np.testing.assert_allclose(um.theta_onset_deg, 3.0, atol=1e-9)
    np.testing.assert_allclose(um.theta_max_deg, 19.0, atol=1e-12)
    assert all(c.r2 == pytest.approx(1.0, abs=1e-12) for c in um.curves)


def test_map_interpolates_linearly_between_known_curves(synth):
    curves, smap = synth
    p0 = np.polynomial.Polynomial(curves[("proximal", 300.0)])
    p1 = np.polynomial.Polynomial(curves[("proximal", 600.0)])
    th = np.array([4.0, 9.0, 17.5])
    got = smap.ts_from_theta(th, 400.0, n_units=2, unit="proximal")
    np.testing.assert_allclose(got, p0(th) + (1 / 3) * (p1(th) - p0(th)), rtol=1e-10)


def test_forward_on_synthetic_map(synth):
    curves, smap = synth
    p = np.polynomial.Polynomial(curves[("distal", 600.0)])
    out = smap.theta_from_ts(600.0, p(np.array([5.0, 12.0])), n_units=2)
    np.testing.assert_allclose(out["distal"], [5.0, 12.0], atol=1e-9)
    assert set(out) == {"distal", "proximal"}
    # the proximal unit is stiffer (larger T_s at each angle), so it bends less
    assert np.all(out["proximal"] < out["distal"])


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(UNITS), st.floats(100.0, 1000.0), st.floats(0.0, 4000.0),
       st.floats(0.0, 500.0))
def test_forward_is_monotone_in_ts(n_unit, tl, ts, dts):
    n, unit = n_unit
    smap = reference_map()
    a = smap.theta_from_ts(tl, ts, n_units=n)[unit]
    b = smap.theta_from_ts(tl, ts + dts, n_units=n)[unit]
    assert b >= a - 1e-9


def test_forward_arrays_shapes_nan_and_extrapolation(smap):
    tl = np.array([[50.0, 400.0], [700.0, 1200.0]])
    out = smap.theta_from_ts(tl, 1500.0, n_units=3, errors="nan")
    for u in ("distal", "middle", "proximal"):
        assert out[u].shape == (2, 2)
        assert np.isnan(out[u][0, 0]) and np.isnan(out[u][1, 1])
        assert np.isfinite(out[u][0, 1]) and np.isfinite(out[u][1, 0])
        assert out[u][0, 1] == pytest.approx(smap.theta_from_ts(400.0, 1500.0, n_units=3)[u],
                                             abs=1e-9)
    ext = smap.theta_from_ts(1100.0, 2500.0, n_units=1, extrapolate=True)["unit"]
    assert 0.0 < ext < 25.0
    # the extrapolated forward map inverts the extrapolated inverse map
    assert smap.ts_from_theta(ext, 1100.0, n_units=1, unit="unit", extrapolate=True) == \
        pytest.approx(2500.0, abs=1e-6)
    with pytest.raises(InfeasibleError, match="T_l=1100 g is outside"):
        smap.theta_from_ts(1100.0, 2500.0, n_units=1)  # not without the opt-in
    with pytest.raises(InfeasibleError, match=r"query 1: T_l=1200 g is outside") as ei:
        smap.theta_from_ts(tl.ravel()[2:], 1500.0, n_units=3)
    assert ei.value.closest == {"tl_g": 1000.0, "ts_g": 1500.0}
    assert ei.value.reason == "tl_range"
    with pytest.raises(InfeasibleError, match="must be finite"):
        smap.theta_from_ts(np.nan, 1500.0, n_units=1)


def test_release_branch_is_fitted_and_below_it_the_residual_angle(smap):
    for n, u in UNITS:
        um = smap.unit_map(n, u, "release")
        assert all(c.direction == "release" for c in um.curves)
        assert np.all(um.theta_max_deg > um.theta_onset_deg)
    um = smap.unit_map(1, "unit", "release")
    lo, hi = um.theta_range_deg(500.0)
    ts = smap.ts_from_theta((lo + hi) / 2, 500.0, n_units=1, unit="unit", direction="release")
    back = smap.theta_from_ts(500.0, ts, n_units=1, direction="release")["unit"]
    assert back == pytest.approx((lo + hi) / 2, abs=1e-6)
    rest = smap.theta_from_ts(500.0, 0.0, n_units=1, direction="release")["unit"]
    assert rest == pytest.approx(np.interp(500.0, um.levels_g, um.theta_rest_deg))
    assert smap.directions(3) == ("bend", "release")


def test_repeated_sweeps_per_level_use_median_onsets(synth):
    curves, _ = synth
    sw = sweeps_of(curves, n_units=2)
    cols = sw.columns()
    shifted = Sweeps(**{**cols, "sweep_id": cols["sweep_id"] + 100}, source="x")
    both = concat_sweeps([sw, shifted])
    smap = map_from_sweeps(both, FitSettings(orders=(3,), piecewise=False))
    um = smap.unit_map(2, "distal")
    assert um.curves[0].n_samples == 2 * map_from_sweeps(
        sw, FitSettings(orders=(3,), piecewise=False)).unit_map(2, "distal").curves[0].n_samples
    np.testing.assert_allclose(um.theta_onset_deg, 3.0, atol=1e-9)


def test_repeated_sweeps_with_different_onsets_give_the_median_onset(synth):
    curves, _ = synth
    copies = []
    for k, theta_on in enumerate((3.0, 4.0, 6.0)):  # the median trial bends at 4 deg
        cols = sweeps_of(curves, n_units=2, theta_on=theta_on).columns()
        copies.append(Sweeps(**{**cols, "sweep_id": cols["sweep_id"] + 100 * k}, source="x"))
    smap = map_from_sweeps(concat_sweeps(copies), FitSettings(orders=(3,), piecewise=False))
    for unit in unit_names(2):
        um = smap.unit_map(2, unit)
        want = [np.polynomial.Polynomial(curves[(unit, tl)])(4.0) for tl in TLS]
        np.testing.assert_allclose(um.ts_onset_g, want, rtol=1e-9)  # not the mean, not the max
        np.testing.assert_allclose(um.theta_onset_deg, 4.0, atol=1e-9)


def test_no_onset_names_the_group():
    sw = reference_sweeps()
    one = sw.take((sw.n_units == 1) & (sw.direction == "bend"))
    cols = one.columns()
    flat = np.where(one.tl_g == 300.0, 0.0, cols["theta_deg"])
    bad = Sweeps(**{**cols, "theta_deg": flat}, source="flat.csv")
    with pytest.raises(DataError, match=r"flat\.csv: n_units=1, unit=unit, direction=bend, "
                                        r"sweep_id=\d+: no bending onset at T_l=300 g"):
        map_from_sweeps(bad)


def test_angle_range_is_clipped_to_the_stop(synth):
    curves, free = synth
    sw = sweeps_of(curves, n_units=2)
    clipped = map_from_sweeps(sw, FitSettings(orders=(3,), piecewise=False), stop_deg=18.5)
    um, um_free = clipped.unit_map(2, "distal"), free.unit_map(2, "distal")
    np.testing.assert_allclose(um.theta_max_deg, 18.5)  # the sweeps reach 19.0
    np.testing.assert_allclose(um.curves[0].theta_max_deg, 18.5)
    np.testing.assert_array_equal(um.theta_onset_deg, um_free.theta_onset_deg)
    with pytest.raises(InfeasibleError):
        clipped.ts_from_theta(18.8, 300.0, n_units=2, unit="distal")
    wide = map_from_sweeps(sw, FitSettings(orders=(3,), piecewise=False), stop_deg=25.0)
    np.testing.assert_array_equal(wide.unit_map(2, "distal").theta_max_deg, um_free.theta_max_deg)
    with pytest.raises(DataError, match="stop_deg must be a positive angle.*got -1"):
        map_from_sweeps(sw, stop_deg=-1)


def test_repr_is_short_and_says_what_is_inside(smap):
    text = repr(smap)
    assert len(text) < 200, len(text)
    assert text.startswith("StaticsMap(sizes=(1, 2, 3), unit_maps=12 (bend, release)")
    um = repr(smap.unit_map(3, "middle"))
    assert len(um) < 200 and "unit=middle" in um and "levels_g=[100, 200" in um


def test_release_settings_keep_the_orders_the_samples_allow():
    from bendmap.statics.fit_settings import FitSettings
    from bendmap.statics.map import release_settings

    st = FitSettings()  # orders 3, 4, 5: 7 samples for order 5
    assert release_settings(st, 7) is st and release_settings(st, 40) is st
    assert release_settings(st, 2) is st  # fit_curve refuses it with its own message
    assert [release_settings(st, n).orders for n in (3, 4, 5, 6)] == [(1,), (2,), (3,), (3, 4)]
    assert release_settings(st, 6).criterion == st.criterion


def test_a_high_friction_robot_whose_release_branch_has_few_samples_is_fitted(caplog):
    """A study robot (no as-built scatter: these explicit parameters) whose 3-unit distal
    joint has three times the shipped twin's friction: it releases from T_l = 1000 g in steps
    so large that the branch has too few samples for order 5; the map fits that level with the
    orders its samples allow (and says so) instead of failing the robot. (Written first on
    robot 29 of seed 2, a draw of the twin before its re-calibration with a 3-sample branch;
    the re-calibrated twin's smaller slips give no such draw in the first 60 robots, so the
    property gets a robot built for it.)"""
    import logging
    import re

    from bendmap.statics.map import release_settings
    from bendmap.studies.montecarlo import MonteCarloConfig, RobotRow, _fitted
    from bendmap.studies.scatter import AsBuiltScatter
    from bendmap.twin.params import shipped_twin_params

    p = shipped_twin_params()
    sticky = p.with_values(friction_scale=p.friction_scale[:3] + (3.0,) + p.friction_scale[4:])
    cfg = MonteCarloConfig(n_units=3, robots=1, seed=2, base=sticky,
                           scatter=AsBuiltScatter(0.0, 0.0, 0.0))
    with caplog.at_level(logging.WARNING, logger="bendmap.statics.map"):
        robot = _fitted(0, cfg)
    assert not isinstance(robot, RobotRow)  # a failed robot comes back as its row
    warned = [r.getMessage() for r in caplog.records if "samples, fitted with orders" in
              r.getMessage()]
    assert len(warned) == 1 and "n_units=3, unit=distal, release, T_l=1000 g: " in warned[0]
    n = int(re.search(r"(\d+) samples", warned[0]).group(1))
    orders = release_settings(FitSettings(), n).orders
    assert max(orders) < 5 and f"orders {orders}" in warned[0]
    um = robot.statics.unit_map(3, "distal", "release")
    assert um.levels_g[-1] == 1000.0 and max(um.curves[-1].orders) <= max(orders)


def test_a_bending_branch_with_few_samples_is_fitted_with_the_orders_they_allow(caplog):
    """At a high T_l a joint reaches the stop in a few stick-slip jumps (an 8-section robot's
    proximal sections at 5.5 kg have 3 samples per bending sweep): such a level is fitted with
    a lower order (and says so) instead of failing the whole map."""
    import logging

    curves = {("unit", tl): cubic_for(tl) for tl in TLS}
    sw = sweeps_of(curves, n_units=1, n_rise=4, n_stop=1)
    with caplog.at_level(logging.WARNING, logger="bendmap.statics.map"):
        smap = map_from_sweeps(sw, FitSettings(orders=(3, 4, 5)))
    warned = [r.getMessage() for r in caplog.records if "samples, fitted with orders" in
              r.getMessage()]
    assert len(warned) == len(TLS) and "n_units=1, unit=unit, bend, T_l=100 g" in warned[0]
    um = smap.unit_map(1, "unit")
    assert max(max(c.orders) for c in um.curves) < 5
    ts, want = (float(smap.ts_from_theta(10.0, 300.0, n_units=1, unit="unit")),
                np.polynomial.Polynomial(curves[("unit", 300.0)])(10.0))
    assert abs(ts - want) < 0.1 * want  # a line through 3 samples of the cubic


def _release_sweep(tl, ts_top, *, stuck=False, rest_deg=2.0, stop_deg=19.0, m=40):
    """(ts_g, theta_deg) of a releasing sweep, T_s falling from ``ts_top`` to ``tl``: theta
    falls linearly from the stop to ``rest_deg``, or (``stuck``) stays at the stop until the
    last three samples, which are at rest (the joint drops in one slip)."""
    ts = np.linspace(ts_top, tl, m)
    th = np.linspace(stop_deg, rest_deg, m)
    if stuck:
        th = np.where(np.arange(m) < m - 3, stop_deg, rest_deg)
    return ts, th


def test_a_releasing_branch_that_does_not_move_is_left_out_with_a_warning(caplog):
    """A joint that stays at the stop while T_s is released at the top level and drops in
    one slip at its end: that level has no releasing branch to fit. It is left out, said in a
    warning; every other level and branch is fitted (it used to fail the whole map). (Written
    first on the Monte-Carlo study's robot 270 of seed 2 on the twin before its
    re-calibration; that draw no longer has the property, so the sweeps are built for it.)"""
    bend = sweeps_of({("unit", tl): cubic_for(tl) for tl in TLS}, n_units=1)
    cols = {k: [] for k in ("n_units", "unit", "direction", "tl_g", "ts_g", "theta_deg",
                            "sweep_id", "sample")}
    for sid, tl in enumerate(TLS):
        ts, th = _release_sweep(tl, np.polynomial.Polynomial(cubic_for(tl))(19.0),
                                stuck=tl == TLS[-1])
        for k, v in (("n_units", 1), ("unit", "unit"), ("direction", "release"), ("tl_g", tl),
                     ("sweep_id", sid)):
            cols[k] += [v] * ts.size
        cols["ts_g"] += list(ts)
        cols["theta_deg"] += list(th)
        cols["sample"] += list(range(ts.size))
    from bendmap.sweeps.columns import sweeps_from_columns

    sw = concat_sweeps([bend, sweeps_from_columns({k: np.asarray(v) for k, v in cols.items()})])
    with caplog.at_level("WARNING", logger="bendmap.statics.map"):
        smap = map_from_sweeps(sw)
    said = [r.getMessage() for r in caplog.records if "does not move" in r.getMessage()]
    assert len(said) == 1, said
    assert "n_units=1, unit=unit, release, T_l=1000 g" in said[0]
    assert "level left out" in said[0]
    assert tuple(smap.unit_map(1, "unit", "release").levels_g) == TLS[:-1]
    assert tuple(smap.unit_map(1, "unit", "bend").levels_g) == TLS
