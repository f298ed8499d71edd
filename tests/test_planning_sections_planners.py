import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.planning.paths import arc_path, s_curve_path
from bendmap.planning.sections_bound import sections_free_joint_bound
from bendmap.planning.sections_registry import SMOOTH_MAX_DT_G, get_sections_planner, plan_sections
from bendmap.planning.sections_verify import verify_sections_plan
from bendmap.robot import default_robot
from bendmap.statics.sections import sections_map_from_sweeps
from bendmap.twin.section_sweeps import section_sweeps_from_twin

STEP_MM = 8.75  # half-unit steps keep the tests fast (the planners default to quarter units)
DESC = default_robot(2)
ARC = arc_path(70, 90)


@pytest.fixture(scope="module")
def smap():
    return sections_map_from_sweeps(section_sweeps_from_twin(DESC), DESC.hole_radius_mm)


@pytest.fixture(scope="module")
def plans(smap):
    return {name: get_sections_planner(name)(ARC, smap, DESC, step_mm=STEP_MM)
            for name in ("straight", "sections-algorithm1", "sections-warm", "sections-warm-smooth")}


def test_every_planner_beats_or_equals_straight(plans):
    straight = plans["straight"].summary()["mean_rss_mm"]
    assert straight > 10.0  # the arc is far from straight
    for name in ("sections-algorithm1", "sections-warm", "sections-warm-smooth"):
        assert plans[name].summary()["mean_rss_mm"] <= straight, name


def test_scalable_planner_beats_generalised_algorithm1(plans, smap):
    """Planning every active section together beats holding the others at their previous
    tensions (generalised Algorithm 1) by at least 25 % where the sections must bend
    differently: the S-curve (measured 3.13 against 8.33 mm). On the 90 deg arc the margin is
    smaller on the break-loose twin (1.58 against 1.96 mm): the scalable planners plan as before
    (1.60 -> 1.58), Algorithm 1's grid no longer misses step 8 (4.37 -> 0.97 mm), so there it
    is only required not to lose."""
    mean = {n: p.summary()["mean_rss_mm"] for n, p in plans.items()}
    assert mean["sections-warm"] < mean["sections-algorithm1"]
    scurve = s_curve_path(70, 45)
    s_mean = {n: get_sections_planner(n)(scurve, smap, DESC, step_mm=STEP_MM).summary()
              ["mean_rss_mm"] for n in ("sections-warm", "sections-algorithm1")}
    assert s_mean["sections-warm"] < 0.75 * s_mean["sections-algorithm1"]


def test_bound_is_below_every_plan(plans):
    bound = sections_free_joint_bound(ARC, DESC, step_mm=STEP_MM)
    for name, plan in plans.items():
        for b, s in zip(bound, plan.steps, strict=True):
            assert b <= s.rss_mm + 1e-6, (name, s.step)
    assert max(bound) < 3.0  # free joints follow a 70 mm arc closely


def test_tension_limits_and_step_bounds(plans):
    for name in ("sections-warm", "sections-warm-smooth"):
        for s in plans[name].steps:
            assert max(s.tl_g + s.ts_g) <= 6000.0 and min(s.tl_g + s.ts_g) >= 100.0
    assert plans["sections-warm-smooth"].summary()["max_dt_g"] <= SMOOTH_MAX_DT_G + 1e-6
    assert plans["sections-warm"].summary()["max_dt_g"] > SMOOTH_MAX_DT_G  # the bound binds


def test_verified_on_the_twin(plans, smap):
    straight = verify_sections_plan(plans["straight"], ARC, DESC, step_mm=STEP_MM)
    for s in straight.steps:
        assert s.reached is not None and s.reached.rss_mm == pytest.approx(s.rss_mm, abs=1e-6)
    warm = plan_sections("sections-warm", s_curve_path(70, 45), smap, DESC, step_mm=STEP_MM)
    summ = warm.summary()
    assert np.isfinite(summ["reached_mean_rss_mm"]) and summ["bound_mean_rss_mm"] > 0
    assert summ["reached_mean_rss_mm"] < straight.summary()["reached_mean_rss_mm"]
    data = warm.to_dict()
    assert len(data["steps"][-1]["tl_g"]) == 2 and "reached" in data["steps"][-1]
    assert warm.to_csv_text().splitlines()[0].startswith("step,depth_mm,n_outside,n_active")


def test_verify_rejects_a_plan_of_another_robot(plans):
    with pytest.raises(DataError, match=r"has 12 steps of 2 sections; the path and robot give 24"):
        verify_sections_plan(plans["straight"], ARC, DESC)


def test_relax_approach_lets_go_of_what_friction_kept(plans):
    """``relax`` (every section to rest before each step) is an execution of its own: it
    reaches other angles than ``direct``; unknown approaches are refused with the valid ones."""
    plan = plans["sections-warm"]
    relax = verify_sections_plan(plan, ARC, DESC, step_mm=STEP_MM, approach="relax")
    direct = verify_sections_plan(plan, ARC, DESC, step_mm=STEP_MM, approach="direct")
    r_relax = [s.reached.rss_mm for s in relax.steps]
    assert all(np.isfinite(r_relax)) and r_relax != [s.reached.rss_mm for s in direct.steps]
    with pytest.raises(DataError, match="unknown approach 'zz'; valid: direct, auto, relax, "
                                        "relax-insert"):
        verify_sections_plan(plan, ARC, DESC, step_mm=STEP_MM, approach="zz")


def test_relax_insert_relaxes_before_the_robot_advances(plans):
    """``relax-insert`` relaxes at the previous depth: a joint leaves the channel with every
    section at rest. A schedule that holds a step's tensions and then relaxes as the next joint
    leaves: with ``relax`` that joint is free while the held tensions come down (it bends and
    friction keeps some of it), with ``relax-insert`` it comes out at rest and stays straight."""
    import dataclasses

    from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps

    plan = plans["sections-warm"]
    steps = sections_insertion_steps(ARC, DESC, step_mm=STEP_MM)
    k = next(i for i, st in enumerate(steps) if st.n_outside == 4)  # s2's first joint leaves
    held = plan.steps[k - 1]
    rest = (REST_TL_G,) * DESC.n_sections
    rows = [s if i < k else dataclasses.replace(s, tl_g=held.tl_g if i == k - 1 else rest,
                                                ts_g=held.ts_g if i == k - 1 else rest)
            for i, s in enumerate(plan.steps)]
    sched = dataclasses.replace(plan, steps=tuple(rows))
    by = {a: verify_sections_plan(sched, ARC, DESC, step_mm=STEP_MM, approach=a).steps[k]
          for a in ("relax", "relax-insert")}
    assert held.ts_g[0] - held.tl_g[0] > 500.0  # s1 pulled hard at the step before
    assert by["relax-insert"].reached.theta_deg[3] == 0.0
    assert abs(by["relax"].reached.theta_deg[3]) > 0.5


def test_map_only_plans_are_executed_from_rest_unless_limited_per_step(plans, smap):
    """A map-only plan scores every step from rest, so it is planned for ``relax-insert``
    (what ``plan_sections`` verifies it with); one limited to ``|dT|`` per step moves from step
    to step (``auto``)."""
    assert plans["sections-warm"].info["approach"] == "relax-insert"
    assert plans["sections-warm-smooth"].info["approach"] == "auto"
    verified = plan_sections("sections-warm", ARC, smap, DESC, step_mm=STEP_MM)
    own = verify_sections_plan(plans["sections-warm"], ARC, DESC, step_mm=STEP_MM,
                               approach="relax-insert")
    assert [s.reached.rss_mm for s in verified.steps] == [s.reached.rss_mm for s in own.steps]
    auto = verify_sections_plan(plans["sections-warm"], ARC, DESC, step_mm=STEP_MM,
                                approach="auto")
    assert [s.reached.rss_mm for s in auto.steps] != [s.reached.rss_mm for s in own.steps]
