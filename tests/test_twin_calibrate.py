"""Calibration: the objective, model selection, and the shipped report."""

import json
from importlib import resources

import numpy as np
import pytest

from bendmap.errors import InfeasibleError
from bendmap.twin.branch import bend_events, ts_at_theta_from_events
from bendmap.twin.calibrate import (
    VARIANTS,
    FitResult,
    error_table,
    fit_variant,
    params_from_vector,
    residuals_from_params,
    select_model,
    vector_from_params,
)
from bendmap.twin.chain import theta_from_history
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import TwinParams, shipped_twin_params
from bendmap.twin.robot import TwinRobot
from bendmap.twin.targets import paper_targets

P = shipped_twin_params()


def _shipped_doc():
    return json.loads(resources.files("bendmap").joinpath("data", "twin_params.json")
                      .read_text("utf-8"))


def test_shipped_calibration_reproduces_its_report():
    doc = _shipped_doc()
    assert error_table(P) == doc["error_table"]
    report = resources.files("bendmap").joinpath("data", "twin_calibration.md").read_text("utf-8")
    for row in doc["error_table"]:
        assert f"| {row['table']} | {row['n_units'] or '1-3'} | {row['n_rows']} | " \
               f"{row['ts_rel_rms_pct']:.2f} |" in report
    chosen = [s for s in doc["selection"] if s["variant"] == P.variant]
    assert len(chosen) == 1
    assert f"{P.variant} **(selected)**" in report


def test_targets_cover_tables_1_to_7():
    t = paper_targets()
    counts = {k: int((t.table == k).sum()) for k in range(1, 8)}
    assert counts == {1: 6, 2: 13, 3: 18, 4: 9, 5: 18, 6: 27, 7: 10}
    # Table 7's step 12 has three bent units: a 3-unit point
    m = (t.table == 7) & (t.n_units == 3)
    assert list(t.unit[m]) == ["distal", "middle", "proximal"]
    np.testing.assert_array_equal(t.theta_deg[m], [17.76, 15.44, 17.53])
    r = residuals_from_params(P, t)
    assert r.shape == (len(t) + 37,)
    assert np.isfinite(r).all()


@pytest.mark.parametrize("p", [P, P.with_values(breakaway_ratio=1.6, kinetic_ratio=0.85)],
                         ids=["shipped", "break-loose"])
def test_event_branch_matches_the_stepped_simulation(p):
    js = joint_set_from_params(p, [1, 1, 1])
    tl = np.array([150.0, 400.0, 800.0])
    ev = bend_events(js, tl)
    for j in range(3):
        one = joint_set_from_params(p, [1])
        hist = np.array([[tl[j], tl[j]], [tl[j], ev.onset_ts_g[j] - 1.0]])
        assert theta_from_history(one, hist).theta_deg[0] == 0.0
        hist = np.array([[tl[j], tl[j]], [tl[j], ev.onset_ts_g[j] + 1.0]])
        th = theta_from_history(one, hist).theta_deg[0]
        assert th == pytest.approx(ev.theta_after_deg[j], abs=0.05)
    # T_s at 12 deg from the events vs the first T_s where a 1 g ramp passes 12 deg
    ts12 = ts_at_theta_from_events(ev, np.full(3, 12.0))
    for j in range(3):
        robot = TwinRobot(1, p)
        robot.apply(tl[j], tl[j])
        robot.relax()
        ts, th = tl[j], 0.0
        while th < 12.0:
            ts += 2.0
            robot.apply(tl[j], ts)
            th = robot.true_theta_deg()["unit"]
        # the staircase mid-line lies within one stick-slip step of the first crossing
        assert abs(ts - ts12[j]) < 40.0


def test_branch_below_the_first_landing_is_infeasible():
    js = joint_set_from_params(P, [1])
    ev = bend_events(js, np.array([500.0]))
    with pytest.raises(InfeasibleError, match="outside the bending branch"):
        ts_at_theta_from_events(ev, np.array([0.5]))
    assert np.isnan(ts_at_theta_from_events(ev, np.array([0.5]), extrapolate=True)[0])


def _fake(variant, aicc, adequate=True):
    return FitResult(variant, TwinParams(), 1.0, 100, aicc, aicc, adequate, 1)


def test_model_selection_keeps_the_simplest_adequate_variant():
    v = VARIANTS
    # within the tolerance of the best criterion: the simpler one wins
    picked = select_model([_fake(v[0], -100.0), _fake(v[2], -150.0), _fake(v[-1], -151.5)])
    assert picked.variant.name == v[2].name
    # clearly better: the richer one wins
    picked = select_model([_fake(v[0], -100.0), _fake(v[2], -150.0), _fake(v[-1], -160.0)])
    assert picked.variant.name == v[-1].name
    # an inadequate variant is not kept while an adequate one exists
    picked = select_model([_fake(v[2], -170.0, adequate=False), _fake(v[-1], -160.0)])
    assert picked.variant.name == v[-1].name
    # none adequate: the criterion alone decides
    picked = select_model([_fake(v[2], -170.0, False), _fake(v[-1], -160.0, False)])
    assert picked.variant.name == v[2].name


def test_params_from_vector_sets_position_factors():
    v = [x for x in VARIANTS if "fs_middle_3" in x.free][0]
    x = np.ones(len(v.free))
    x[v.free.index("friction_radius_mm")] = 4.0
    x[v.free.index("fs_middle_3")] = 0.8
    p = params_from_vector(v, x, P)
    assert p.friction_radius_mm == 4.0 and p.variant == v.name
    assert p.friction_scale == (1.0, 1.0, 1.0, 1.0, 0.8, 1.0)
    np.testing.assert_array_equal(vector_from_params(v, p), x)


def test_shipped_parameters_are_a_fixed_point_of_the_calibration():
    # the full rerun is `python3 scripts/calibrate_twin.py --check` (minutes); here: the
    # optimiser started at the shipped point of the selected variant stays there
    v = [x for x in VARIANTS if x.name == P.variant][0]
    again = fit_variant(v, n_starts=0, warm=P)
    doc = _shipped_doc()
    shipped = [s for s in doc["selection"] if s["variant"] == P.variant][0]
    # it may polish a little (iteration cap), never get worse; clearance and engagement
    # trade off along a flat valley, so compare what the twin predicts, not raw values
    assert shipped["rss"] * 0.99 <= again.rss <= shipped["rss"] * (1 + 1e-9)
    for a, b in zip(error_table(again.params), doc["error_table"], strict=True):
        assert abs(a["ts_rel_rms_pct"] - b["ts_rel_rms_pct"]) < 0.5
