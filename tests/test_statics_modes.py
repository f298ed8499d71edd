"""Tests of bendmap.statics.modes: the control modes (two of the angles, T_l, T_s given)."""

import itertools

import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.naming import unit_names
from bendmap.reference import reference_map
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.map import map_from_sweeps
from bendmap.statics.modes import Solution, given_from_pairs, solve
from synth_sweeps import cubic_for, sweeps_of


@pytest.fixture(scope="module")
def smap():
    return reference_map()


def interior_state(smap, n):
    """A (tl, ts, thetas) at which every unit is strictly inside its feasible range."""
    for tl in (400.0, 600.0, 250.0, 800.0):
        for frac in (0.5, 0.4, 0.6, 0.3):
            um = smap.unit_map(n, unit_names(n)[-1])
            lo, hi = um.theta_range_deg(tl)
            ts = smap.ts_from_theta(lo + frac * (hi - lo), tl, n_units=n, unit=um.unit)
            th = smap.theta_from_ts(tl, ts, n_units=n)
            ranges = [smap.unit_map(n, u).theta_range_deg(tl) for u in th]
            if all(r[0] + 0.5 < th[u] < r[1] - 0.5 for u, r in zip(th, ranges, strict=True)):
                return tl, ts, th
    raise AssertionError("no interior state")  # pragma: no cover


@pytest.mark.parametrize("n", [1, 2, 3])
def test_every_mode_reproduces_a_known_state(smap, n):
    tl, ts, th = interior_state(smap, n)
    variables = {"tl": tl, "ts": ts, **{f"theta_{u}": v for u, v in th.items()}}
    pairs = list(itertools.combinations(variables, 2))
    assert len(pairs) == {1: 3, 2: 6, 3: 10}[n]
    modes = 0
    for a, b in pairs:
        sol = smap.solve(n, {a: variables[a], b: variables[b]})
        assert isinstance(sol, Solution)
        candidates = (sol.tl_g, *sol.alternatives_tl_g)
        assert any(abs(c - tl) < 1e-6 for c in candidates), (a, b)
        if abs(sol.tl_g - tl) < 1e-6:
            assert sol.ts_g == pytest.approx(ts, abs=1e-6)
            for u, v in th.items():
                assert sol.theta_deg[u] == pytest.approx(v, abs=1e-6)
        assert sol.residual_deg < 1e-8
        modes += 1
    assert modes == len(pairs)


def test_paper_mode_proximal_and_tl(smap):
    sol = solve(smap, 3, theta_proximal=12, tl=400)
    assert sol.theta_deg["proximal"] == pytest.approx(12.0, abs=1e-9)
    assert sol.ts_g == pytest.approx(smap.ts_from_theta(12.0, 400.0, n_units=3, unit="proximal"))
    assert list(sol.theta_deg) == ["distal", "middle", "proximal"]
    assert sol.given == {"theta_proximal_deg": 12.0, "tl_g": 400.0}


def test_names_with_units_and_plain_theta(smap):
    a = smap.solve(1, theta_deg=10.0, ts_g=1200.0)
    b = smap.solve(1, {"theta": 10.0, "ts": 1200.0})
    c = smap.solve(1, theta_unit=10.0, ts=1200.0)
    assert a.tl_g == b.tl_g == c.tl_g
    assert a.theta_deg["unit"] == pytest.approx(10.0, abs=1e-9)


def test_no_tl_solves_gives_closest_point(smap):
    um = smap.unit_map(1, "unit")
    hi_ts = float(um.ts_from_theta(10.0, um.levels_g[-1]))
    with pytest.raises(InfeasibleError, match=r"no T_l in \[100, 1000\] g gives T_s=9000 g at "
                                              r"theta_unit=10 deg.*closest: T_l=1000 g") as ei:
        smap.solve(1, theta=10.0, ts=9000.0)
    assert ei.value.reason == "no_solution"
    assert ei.value.closest["tl_g"] == 1000.0
    assert ei.value.closest["ts_g"] == pytest.approx(hi_ts)
    assert ei.value.closest["theta_unit_deg"] == pytest.approx(10.0, abs=1e-6)


def test_angle_never_feasible(smap):
    with pytest.raises(InfeasibleError, match=r"theta_distal=0.5 deg is below the onset angle at "
                                              r"every T_l") as ei:
        smap.solve(3, theta_distal=0.5, ts=800.0)
    assert ei.value.reason == "below_onset"
    assert ei.value.closest["theta_distal_deg"] > 0.5
    with pytest.raises(InfeasibleError, match="above the largest angle") as ei:
        smap.solve(3, theta_middle=24.0, tl=400.0)
    assert ei.value.reason == "above_max"


@pytest.mark.parametrize("given,match", [
    ({"tl": 400.0}, r"give exactly two of tl, ts, theta_distal, theta_middle, theta_proximal; "
                    r"got 1: tl_g"),
    ({"tl": 400.0, "ts": 900.0, "theta_distal": 5.0}, "got 3"),
    ({"tl": 400.0, "theta_elbow": 5.0}, r"unknown variable 'theta_elbow' for n_units=3; valid: "
                                        r"tl, ts, theta_distal"),
    ({"tl": 400.0, "tl_g": 500.0}, "variable tl_g given twice"),
    ({"tl": float("nan"), "ts": 900.0}, "must be finite"),
    ({"tl": -4.0, "ts": 900.0}, r"tension -4 g must be >= 0"),
    ({"tl": "heavy", "ts": 900.0}, r"value 'heavy' is not a number"),
])
def test_bad_given(smap, given, match):
    with pytest.raises(DataError, match=match):
        smap.solve(3, given)


def test_given_from_pairs():
    assert given_from_pairs(["theta_proximal=12", " tl = 400"], 3) == {
        "theta_proximal": 12.0, "tl": 400.0}
    with pytest.raises(DataError, match=r"--given 'tl400': expected NAME=VALUE"):
        given_from_pairs(["tl400"], 3)
    with pytest.raises(DataError, match=r"value 'abc' is not a number"):
        given_from_pairs(["tl=abc"], 3)


def test_tl_out_of_range_in_forward_mode(smap):
    with pytest.raises(InfeasibleError, match="outside the calibrated levels"):
        smap.solve(2, tl=50.0, ts=900.0)
    sol = smap.solve(2, tl=100.0, ts=900.0)  # the lowest calibrated level is inside
    fwd = smap.theta_from_ts(100.0, 900.0, n_units=2)
    assert np.isfinite(sol.theta_deg["distal"])
    assert sol.theta_deg == pytest.approx(fwd, abs=1e-9)


def test_two_angles_without_common_tl_on_known_curves():
    curves = {(u, tl): cubic_for(tl, 1.0 + 0.2 * k) for tl in (100.0, 500.0, 1000.0)
              for k, u in enumerate(unit_names(2))}
    smap = map_from_sweeps(sweeps_of(curves, n_units=2), FitSettings(orders=(3,),
                                                                     piecewise=False))
    # the proximal unit needs more T_s at any angle: 5 deg distal with 15 deg proximal never
    # share a T_s; 10 deg distal with 9.7 deg proximal do, at T_l = 692 g (from the cubics)
    with pytest.raises(InfeasibleError, match=r"no T_l in \[100, 1000\] g gives one T_s for "
                                              r"theta_distal=5 deg and theta_proximal=15 deg: "
                                              r"T_s,distal - T_s,proximal spans \[-") as ei:
        smap.solve(2, theta_distal=5.0, theta_proximal=15.0)
    c = ei.value.closest
    assert c["theta_distal_deg"] == pytest.approx(5.0, abs=1e-6)
    assert set(c) == {"tl_g", "ts_g", "theta_distal_deg", "theta_proximal_deg"}
    sol = smap.solve(2, theta_distal=10.0, theta_proximal=9.7)
    assert sol.theta_deg["proximal"] == pytest.approx(9.7, abs=1e-6)
    assert sol.theta_deg["distal"] == pytest.approx(10.0, abs=1e-6)
    assert sol.tl_g == pytest.approx(10.3752 / 0.015, rel=1e-3)
    p_d = np.polynomial.Polynomial(cubic_for(sol.tl_g, 1.0))
    assert sol.ts_g == pytest.approx(p_d(10.0), rel=1e-9)
