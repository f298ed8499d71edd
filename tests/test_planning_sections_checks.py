import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.planning.paths import arc_path, polyline_path
from bendmap.planning.sections_checks import check_tension_limits, kink_warnings, kinks_from_path
from bendmap.planning.sections_ftl import sections_ftl_planner
from bendmap.planning.sections_planners import sections_warm_planner
from bendmap.planning.sections_registry import plan_sections
from bendmap.robot import default_robot

STEP_MM = 8.75
DESC = default_robot(2)
KINKED = polyline_path([[0.0, 0.0], [60.0, 0.0], [60.0 + 80.0 * np.cos(np.radians(60)),
                                                  80.0 * np.sin(np.radians(60))]])


def test_a_tension_limit_below_the_lowest_level_leaves_nothing_to_plan():
    with pytest.raises(InfeasibleError, match=r"tension limit 50.0 g is below section s1's "
                       r"lowest calibrated T_l level 100 g: every step is infeasible"):
        check_tension_limits(DESC, 50.0)
    with pytest.raises(InfeasibleError, match="tension limit nan g"):
        check_tension_limits(DESC, float("nan"))
    assert check_tension_limits(DESC, 100.0) == 100.0


def test_a_non_positive_tension_change_bound_is_refused():
    with pytest.raises(DataError, match=r"max_dt_g \(largest tension change per step\) must be "
                       r"> 0 g, got 0.0"):
        check_tension_limits(DESC, 6000.0, 0.0)


@pytest.mark.parametrize("planner", [sections_ftl_planner, sections_warm_planner])
def test_planners_refuse_limits_that_make_every_step_infeasible(planner):
    with pytest.raises(InfeasibleError, match="every step is infeasible"):
        planner(arc_path(70, 90), object(), DESC, step_mm=STEP_MM, tension_limit_g=40.0)


def test_a_gentle_arc_has_no_kink_and_a_sharp_corner_has():
    assert kinks_from_path(arc_path(70, 90), DESC, step_mm=STEP_MM) == ()
    kinks = kinks_from_path(KINKED, DESC, step_mm=STEP_MM)
    assert kinks and all(abs(k.turn_deg) > k.max_bend_deg for k in kinks)
    first = kinks[0]
    # the corner (s = 60 mm) is first met once the tip is a unit height past it
    assert 60.0 < first.depth_mm <= 60.0 + 2 * 17.5 + STEP_MM
    assert 60.0 - 17.5 <= first.s_mm <= 60.0 + 17.5


def test_a_kinked_path_is_planned_anyway_with_a_warning_naming_the_step(sections2):
    desc, smap = sections2
    plan = plan_sections("sections-ftl", KINKED, smap, desc, step_mm=STEP_MM, verify=False)
    kinks = kinks_from_path(KINKED, desc, step_mm=STEP_MM)
    assert len(plan.warnings) >= 1
    first = plan.warnings[0]
    assert first.startswith(f"step {kinks[0].step} (depth {kinks[0].depth_mm:.1f} mm): the path turns")
    assert "a joint bends at most 19.1 deg, so no plan follows it" in first
    step = plan.steps[kinks[0].step - 1]
    assert f"best plan rss {step.rss_mm:.2f} mm here" in first and np.isfinite(step.rss_mm)
    assert plan.to_dict()["warnings"] == list(plan.warnings)
    assert "warning: step" in plan.format_table()
    assert kink_warnings(kinks, plan) == plan.warnings


def test_a_followable_path_gets_no_warning(sections2):
    desc, smap = sections2
    plan = plan_sections("straight", arc_path(70, 90), smap, desc, step_mm=STEP_MM, verify=False)
    assert plan.warnings == () and plan.to_dict()["warnings"] == []
