"""Bending/releasing branches of a hysteresis map, the dead band and the play model
(``bendmap.hysteresis.branchmap``); the map's JSON round trip."""


import json

import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.statics.io_hysteresis import load_hysteresis_map, save_hysteresis_map
from robot_doubles import FrictionRobot, double_sweeps


def test_branches_recovered_between_levels(hmap2):
    robot = FrictionRobot(2)
    for i, unit in enumerate(("distal", "proximal")):
        br = hmap2.branches(2, unit)
        for theta in (5.0, 8.0, 12.0, 16.0):
            for tl in (150.0, 400.0, 800.0):
                assert br.ts_from_theta(theta, tl, "bend") == pytest.approx(
                    robot.ts_bend(theta, tl, robot.k[i]), abs=1e-6)
                assert br.ts_from_theta(theta, tl, "release") == pytest.approx(
                    robot.ts_release(theta, tl, robot.k[i]), abs=1e-6)
        # the affine-in-T_l form of the physics is what cross-validation picks
        assert br.bend.tl_order == 1 and br.release.tl_order == 1


def test_dead_band_and_play_model(hmap1):
    br = hmap1.branches(1, "unit")
    lo, hi = br.dead_band_g(12.0, 400.0)
    assert lo < hi
    # inside the dead band the joint holds; past either edge it follows that branch
    assert br.theta_after(12.0, 400.0, 0.5 * (lo + hi)) == pytest.approx(12.0)
    assert br.theta_after(12.0, 400.0, br.ts_from_theta(9.0, 400.0, "release")) == \
        pytest.approx(9.0, abs=1e-6)
    assert br.theta_after(12.0, 400.0, br.ts_from_theta(14.0, 400.0, "bend")) == \
        pytest.approx(14.0, abs=1e-6)
    # relaxed and below breakaway: straight
    assert br.theta_after(0.0, 400.0, 420.0) == 0.0


def test_map_json_round_trip_and_errors(hmap2, tmp_path):
    path = tmp_path / "h.json"
    save_hysteresis_map(path, hmap2)
    back = load_hysteresis_map(path)
    for key, br in hmap2.units.items():
        b2 = back.branches(*key)
        assert b2.ts_from_theta(11.0, 333.0, "release") == br.ts_from_theta(11.0, 333.0,
                                                                             "release")
        np.testing.assert_array_equal(b2.bend_theta_onset_deg, br.bend_theta_onset_deg)
    doc = json.loads(path.read_text())
    doc["schema"] = "bendmap.hysteresis/99"
    path.write_text(json.dumps(doc))
    with pytest.raises(DataError, match="field 'schema' is 'bendmap.hysteresis/99'"):
        load_hysteresis_map(path)
    with pytest.raises(DataError, match="no release sweeps"):
        hysteresis_map_from_sweeps(double_sweeps(1, levels=(100.0, 500.0), release=False))


def test_map_files_with_the_old_range_keys_still_load(hmap2, tmp_path):
    path = tmp_path / "h.json"
    save_hysteresis_map(path, hmap2)
    doc = json.loads(path.read_text())
    assert "bend_theta_onset_deg" in doc["units"][0] and "bend_lo_deg" not in doc["units"][0]
    old = {"bend_theta_onset_deg": "bend_lo_deg", "bend_theta_max_deg": "bend_hi_deg",
           "release_theta_onset_deg": "release_lo_deg", "release_theta_max_deg": "release_hi_deg"}
    for u in doc["units"]:
        for new, was in old.items():
            u[was] = u.pop(new)
    path.write_text(json.dumps(doc))
    back = load_hysteresis_map(path)
    for key, br in hmap2.units.items():
        for new in old:
            np.testing.assert_array_equal(getattr(back.branches(*key), new), getattr(br, new))
    del doc["units"][0]["release_hi_deg"]
    path.write_text(json.dumps(doc))
    with pytest.raises(DataError, match="hysteresis map: malformed unit record"):
        load_hysteresis_map(path)


def test_branch_ranges_raise_outside_the_levels_unless_extrapolating(hmap1):
    br = hmap1.branches(1, "unit")
    lo_tl, hi_tl = float(br.levels_g[0]), float(br.levels_g[-1])
    with pytest.raises(InfeasibleError, match=r"n_units=1, unit=unit, direction=bend: "
                                              r"T_l=1100 g is outside the calibrated levels"):
        br.theta_range_deg(1100.0, "bend")
    with pytest.raises(InfeasibleError, match="outside the calibrated levels") as ei:
        br.theta_after(5.0, lo_tl - 1.0, 300.0)
    assert ei.value.reason == "tl_range" and ei.value.closest == {"tl_g": lo_tl}
    lo, hi = br.theta_range_deg(hi_tl + 100.0, "release", extrapolate=True)
    a = br.release_theta_onset_deg
    slope = (a[-1] - a[-2]) / (br.levels_g[-1] - br.levels_g[-2])
    assert float(lo) == pytest.approx(a[-1] + 100.0 * slope)  # continued, not clamped


def test_repr_is_short(hmap2):
    assert repr(hmap2) == f"HysteresisMap(sizes=(2,), units={len(hmap2.units)})"


def test_scalar_ranges_are_the_array_path_bit_for_bit(hmap1, hmap2):
    rng = np.random.default_rng(7)
    for br in (*hmap1.units.values(), *hmap2.units.values()):
        a, b = float(br.levels_g[0]), float(br.levels_g[-1])
        # inside, on every level, beyond both ends (extrapolated) and NaN
        tls = [*rng.uniform(a, b, 200).tolist(), *br.levels_g.tolist(),
               *rng.uniform(a - 300.0, b + 300.0, 50).tolist(), float("nan"), int(a) + 1]
        for tl in tls:
            for direction in ("bend", "release"):
                ext = not a <= tl <= b
                got = br.theta_range_deg(tl, direction, extrapolate=ext)
                want = br.theta_range_deg(np.asarray([tl], float), direction, extrapolate=ext)
                for g, w in zip(got, want, strict=True):
                    assert isinstance(g, np.ndarray) and g.shape == ()
                    np.testing.assert_array_equal(g, w[0])
                    assert g.tobytes() == w[0].tobytes() or np.isnan(w[0])
    br = hmap1.branches(1, "unit")
    with pytest.raises(InfeasibleError, match="direction=release: T_l=-5 g is outside"):
        br.theta_range_deg(-5.0, "release")
