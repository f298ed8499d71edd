"""Choosing the interpolation over T_l per unit and branch, and the paper's method on a map."""

import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.methods import BendmapMethod, PaperMethod
from bendmap.hysteresis.selection import (
    SURFACE_MARGIN,
    LevelsBranch,
    levels_lolo_rms,
    select_branch_models,
)
from bendmap.hysteresis.surface import SurfaceFit
from bendmap.statics.io_hysteresis import save_hysteresis_map
from bendmap.statics.map import map_from_sweeps
from bendmap.validation.protocol import run_validation
from bendmap.validation.settings import ValidationSettings
from robot_doubles import FrictionRobot, double_sweeps


@pytest.fixture(scope="module")
def data():
    sweeps = double_sweeps(2, step_g=40.0, noise_deg=0.08, seed=3)
    return sweeps, map_from_sweeps(sweeps), hysteresis_map_from_sweeps(sweeps)


def test_choice_follows_the_smaller_leave_one_level_out_error(data):
    sweeps, statics, hmap = data
    chosen, report = select_branch_models(hmap, statics, sweeps)
    assert set(report) == {f"2:{u}:{d}" for u in ("distal", "proximal")
                           for d in ("bend", "release")}
    for key, entry in report.items():
        _, unit, direction = key.split(":")
        s, lv = entry["surface_lolo_rms_g"], entry["levels_lolo_rms_g"]
        assert np.isfinite(s) and np.isfinite(lv) and 0 < s < 100 and 0 < lv < 100
        s_deg, l_deg = entry["surface_lolo_rms_deg"], entry["levels_lolo_rms_deg"]
        assert 0 < s_deg < 5 and 0 < l_deg < 5  # angle errors the T_s errors cause [deg]
        assert entry["chosen"] == ("surface" if s_deg < (1 - SURFACE_MARGIN) * l_deg else "levels")
        model = getattr(chosen.branches(2, unit), direction)
        assert isinstance(model, SurfaceFit if entry["chosen"] == "surface" else LevelsBranch)


def test_levels_branch_is_the_papers_interpolation(data, tmp_path):
    sweeps, statics, hmap = data
    lb = LevelsBranch(statics, 2, "distal", "bend")
    th = np.array([8.0, 12.0, 16.0])
    np.testing.assert_allclose(lb.ts_g(th, 400.0), statics.ts_from_theta(
        th, 400.0, n_units=2, unit="distal"))
    ts = lb.ts_g(th, 400.0)
    np.testing.assert_allclose(lb.theta_from_ts(400.0, ts, 3.0, 18.0), th, atol=1e-9)
    # a map holding the paper's curves is saved with its statics map, not on its own
    br = hmap.branches(2, "distal")
    from dataclasses import replace

    from bendmap.hysteresis.branchmap import HysteresisMap
    mixed = HysteresisMap(units={**hmap.units, (2, "distal"): replace(br, bend=lb)})
    with pytest.raises(DataError, match="saved with its statics map"):
        save_hysteresis_map(tmp_path / "h.json", mixed)


def test_levels_lolo_matches_a_direct_computation(data):
    sweeps, statics, _ = data
    from bendmap.statics.curve import ts_from_curve
    from bendmap.sweeps.branches import branch_points

    th, tl, ts = branch_points(sweeps, 2, "proximal", "bend")
    um = statics.unit_map(2, "proximal", "bend")
    sq = []
    for i in range(1, um.levels_g.size - 1):  # each interior level from its two neighbours
        a, b = um.curves[i - 1], um.curves[i + 1]
        sel = (tl == um.levels_g[i]) & (th >= max(a.theta_min_deg, b.theta_min_deg)) & (
            th <= min(a.theta_max_deg, b.theta_max_deg))
        w = (um.levels_g[i] - um.levels_g[i - 1]) / (um.levels_g[i + 1] - um.levels_g[i - 1])
        pred = (1 - w) * ts_from_curve(a, th[sel]) + w * ts_from_curve(b, th[sel])
        sq.append((pred - ts[sel]) ** 2)
    direct = np.sqrt(np.mean(np.concatenate(sq)))
    assert levels_lolo_rms(statics, 2, "proximal", "bend", th, tl, ts) == pytest.approx(
        direct, rel=1e-12)
    # in angle: each residual divided by the blended slope dT_s/dtheta (floored)
    from bendmap.hysteresis.selection import SLOPE_FLOOR_G_PER_DEG
    from bendmap.statics.curve import dts_dtheta_from_curve

    sq = []
    for i in range(1, um.levels_g.size - 1):
        a, b = um.curves[i - 1], um.curves[i + 1]
        sel = (tl == um.levels_g[i]) & (th >= max(a.theta_min_deg, b.theta_min_deg)) & (
            th <= min(a.theta_max_deg, b.theta_max_deg))
        w = (um.levels_g[i] - um.levels_g[i - 1]) / (um.levels_g[i + 1] - um.levels_g[i - 1])
        pred = (1 - w) * ts_from_curve(a, th[sel]) + w * ts_from_curve(b, th[sel])
        slope = (1 - w) * dts_dtheta_from_curve(a, th[sel]) + w * dts_dtheta_from_curve(b, th[sel])
        sq.append(((pred - ts[sel]) / np.maximum(slope, SLOPE_FLOOR_G_PER_DEG)) ** 2)
    assert levels_lolo_rms(statics, 2, "proximal", "bend", th, tl, ts, in_deg=True) == (
        pytest.approx(np.sqrt(np.mean(np.concatenate(sq))), rel=1e-12))
    assert 1.0 < direct < 100.0


def test_paper_method_on_a_real_statics_map_noise_free(data):
    """Noise-free robot: the paper method's errors are the map's own prediction errors."""
    sweeps, statics, hmap = data
    s = ValidationSettings(settle_samples=0, window_samples=1)
    res = run_validation(FrictionRobot(2), PaperMethod(statics), s)
    truth = FrictionRobot(2)
    for r in res.rows:
        k = truth.k[truth.unit_names.index(r.unit)]
        exact = truth._inv(truth.ts_bend, r.ts_g, r.tl_g, k)
        assert r.abs_error_deg == pytest.approx(abs(exact - r.theta_target_deg), abs=1e-6)
    mixed = ValidationSettings(approach="mixed", settle_samples=0, window_samples=1)
    paper = run_validation(FrictionRobot(2), PaperMethod(statics), mixed)
    ours = run_validation(FrictionRobot(2), BendmapMethod(select_branch_models(
        hmap, statics, sweeps)[0]), mixed)
    p_rel = paper.approach_summaries()["release"]["mean_abs_error_deg"]
    o_rel = ours.approach_summaries()["release"]["mean_abs_error_deg"]
    assert p_rel > 1.0 and o_rel < 0.1 * p_rel


def test_one_query_on_the_levels_kernel_equals_the_generic_bisection(data):
    from bendmap.hysteresis.surface import theta_by_bisection

    _, statics, _ = data
    rng = np.random.default_rng(5)
    for unit in ("distal", "proximal"):
        for direction in ("bend", "release"):
            br = LevelsBranch(statics, 2, unit, direction)
            for tl, ts in zip(rng.uniform(60.0, 1100.0, 40), rng.uniform(100.0, 3000.0, 40),
                              strict=True):
                lo, hi = np.float64(0.5), np.float64(19.0)
                fast = br.theta_from_ts(float(tl), np.float64(ts), lo, hi)
                slow = theta_by_bisection(br.ts_g, float(tl), float(ts), lo, hi)
                assert fast == slow and np.ndim(fast) == 0
                # the study's fast fit bisects fewer halvings, on the same kernel path
                assert br.theta_from_ts(float(tl), np.float64(ts), lo, hi, halvings=36) == \
                    theta_by_bisection(br.ts_g, float(tl), float(ts), lo, hi, halvings=36)
    arrays = br.theta_from_ts(np.array([400.0, 800.0]), np.array([900.0, 1500.0]), 0.5, 19.0)
    assert arrays.shape == (2,) and np.all((arrays > 0.5) & (arrays < 19.0))
    with pytest.raises(InfeasibleError, match="must be finite"):  # the generic path's error
        br.theta_from_ts(float("nan"), 900.0, 0.5, 19.0)


def test_the_compiled_levels_bisection_is_the_python_one_bit_for_bit(data, monkeypatch):
    pytest.importorskip("numba")
    _, statics, _ = data
    rng = np.random.default_rng(11)
    tls = rng.uniform(-200.0, 1400.0, 60)  # inside the levels and both ends continued
    tss = rng.uniform(-100.0, 3500.0, 60)
    got = {}
    for kernel in ("numba", "numpy"):
        monkeypatch.setenv("BENDMAP_KERNEL", kernel)
        got[kernel] = [LevelsBranch(statics, 2, unit, d).theta_from_ts(
            float(tl), float(ts), 0.5, 19.0)
            for unit in ("distal", "proximal") for d in ("bend", "release")
            for tl, ts in zip(tls, tss, strict=True)]
    assert [g.tobytes() for g in got["numba"]] == [g.tobytes() for g in got["numpy"]]
    assert all(type(g) is np.float64 for g in got["numba"])
    assert len({float(g) for g in got["numba"]}) > 100  # not all saturated at one end
