import numpy as np
import pytest

from _planning_fakes import FakeRobot, FakeStatics
from bendmap.errors import DataError
from bendmap.planning import arc_path
from bendmap.planning.algorithm1 import algorithm1
from bendmap.planning.evaluate import plan_from_columns, read_config_csv
from bendmap.planning.verify import verify_plan
from bendmap.robot import Robot

ARC = arc_path(40, 82.3)


def test_fake_robot_is_a_robot():
    r = FakeRobot(2)
    assert isinstance(r, Robot)
    r.relax()  # the Robot contract: T_s = T_l, every unit straight
    assert r.tensions_g[0] == r.tensions_g[1]
    assert r.measure_theta_deg() == {"distal": 0.0, "proximal": 0.0}
    r.apply(500.0, 1200.0)  # proximal onset at 1.2 * 500 + 300 = 900 g, distal 900 g later
    assert r.tensions_g == (500.0, 1200.0)
    th = r.measure_theta_deg()
    assert th["distal"] == 0.0
    assert th["proximal"] == pytest.approx(1.0 + 0.004 * 500.0 + (1200.0 - 900.0) / 60.0)


def test_ideal_robot_reaches_the_plan():
    plan = algorithm1(ARC, FakeStatics())
    v = verify_plan(plan, ARC, FakeRobot)
    for s in v.steps:
        np.testing.assert_allclose(s.reached.theta_deg, s.theta_deg, atol=1e-9)
        assert s.reached.rss_mm == pytest.approx(s.rss_mm, abs=1e-9)
    summ = v.summary(4)
    assert summ["reached_rss_mean_mm"] == pytest.approx(summ["rss_mean_mm"])
    assert "reached" in v.to_dict()["steps"][5]
    assert v.to_csv_text().splitlines()[0].endswith("reached_mean_pct,reached_max_pct")


def test_biased_robot_scores_what_it_reached(tmp_path):
    plan = algorithm1(ARC, FakeStatics())
    v = verify_plan(plan, ARC, lambda n: FakeRobot(n, bias_deg=2.0))
    s4 = v.steps[3]
    assert s4.reached.theta_deg[2] == pytest.approx(s4.theta_deg[2] - 2.0)
    # the reached angles, scored by plan evaluation, give the same figures
    cfg = tmp_path / "reached.csv"
    cfg.write_text("step,theta_distal_deg,theta_middle_deg,theta_proximal_deg\n" + "\n".join(
        f"{s.step},{s.reached.theta_deg[0]!r},{s.reached.theta_deg[1]!r},{s.reached.theta_deg[2]!r}"
        for s in v.steps) + "\n")
    scored = plan_from_columns(read_config_csv(cfg), ARC)
    for a, b in zip(scored.steps, v.steps, strict=True):
        assert a.rss_mm == pytest.approx(b.reached.rss_mm, abs=1e-9)


def test_history_protocol_on_unit_transitions():
    log = []
    plan = algorithm1(ARC, FakeStatics())
    verify_plan(plan, ARC, lambda n: FakeRobot(n, log=log))
    sizes = [e[0] for e in log if e[1] == "relax"]
    assert sizes == [1, 2, 3]
    i = log.index((2, "relax"))
    s7, s8 = plan.steps[6], plan.steps[7]
    assert log[i + 1] == (2, "apply", s7.tl_g, s7.ts_g)  # previous tensions first
    assert log[i + 2] == (2, "apply", s8.tl_g, s8.ts_g)


def test_plan_without_tensions_rejected(tmp_path):
    cfg = tmp_path / "c.csv"
    cfg.write_text("step,theta_distal_deg,theta_middle_deg,theta_proximal_deg\n4,0,0,10\n")
    plan = plan_from_columns(read_config_csv(cfg), ARC)
    with pytest.raises(DataError, match="plan 'evaluate' step 4 has no tensions to apply"):
        verify_plan(plan, ARC, FakeRobot)


def test_relax_approach_releases_before_each_step():
    log = []
    plan = algorithm1(ARC, FakeStatics())
    verify_plan(plan, ARC, lambda n: FakeRobot(n, log=log), approach="relax")
    s4, s5 = plan.steps[3], plan.steps[4]
    i = log.index((1, "apply", s4.tl_g, s4.ts_g))
    assert log[i + 1] == (1, "apply", s4.tl_g, s4.tl_g)  # T_s released to T_l first
    assert log[i + 2] == (1, "apply", s5.tl_g, s5.ts_g)
    with pytest.raises(DataError, match="unknown approach 'jump'; valid: direct, relax"):
        verify_plan(plan, ARC, FakeRobot, approach="jump")


def test_on_the_twin_history_matters_and_relax_restores_the_map():
    """Where a step unloads the bend (T_s falls or T_l rises, the rule of ``auto``), friction
    keeps the units bent on the direct approach, and relaxing first restores the map.

    The unloading steps are found in the plan: on the twin before the break-loose
    re-calibration Algorithm 1 lowered T_s at step 8; on today's reference map it raises T_l
    there (100 -> 719 g) and lowers T_s at step 12, with the same effect on the twin."""
    from bendmap.reference import reference_map
    from bendmap.twin.robot import TwinRobot

    plan = algorithm1(ARC, reference_map())
    direct = verify_plan(plan, ARC, TwinRobot)
    relax = verify_plan(plan, ARC, TwinRobot, approach="relax")
    assert isinstance(TwinRobot(1), Robot)
    for s in relax.steps[3:]:
        # approached on the bending branch, the twin lands near where the map says
        assert abs(s.reached.rss_mm - s.rss_mm) < 1.0
        assert max(s.reached.theta_deg) <= 19.1 + 0.05
    unloading = [k for k in range(4, len(plan.steps))
                 if plan.steps[k].ts_g < plan.steps[k - 1].ts_g
                 or plan.steps[k].tl_g > plan.steps[k - 1].tl_g]
    assert unloading  # the schedule goes up and down
    for k in unloading:
        assert direct.steps[k].reached.rss_mm > relax.steps[k].reached.rss_mm + 1.0, k + 1


def test_auto_approach_relaxes_only_before_unloading_moves(tmp_path):
    from bendmap.planning.actuator import actuator_planner

    assert actuator_planner(ARC, FakeStatics(), refine=False).info["approach"] == "auto"
    cfg = tmp_path / "c.csv"
    cfg.write_text("step,theta_distal_deg,theta_middle_deg,theta_proximal_deg,tl_g,ts_g\n"
                   "4,0,0,10,100,900\n5,0,0,15,100,1200\n6,0,0,12,100,1000\n"
                   "7,0,0,12,300,1000\n")
    plan = plan_from_columns(read_config_csv(cfg), ARC)
    log = []
    verify_plan(plan, ARC, lambda n: FakeRobot(n, log=log), approach="auto")
    applies = [e[2:] for e in log if e[1] == "apply"]
    # relax (T_s -> T_l) before step 6 (T_s falls) and before step 7 (T_l rises), not before 5
    assert applies == [(100, 900), (100, 1200), (100, 100), (100, 1000), (100, 100), (300, 1000)]
    with pytest.raises(DataError, match="unknown approach 'x'"):
        actuator_planner(ARC, FakeStatics(), approach="x")
