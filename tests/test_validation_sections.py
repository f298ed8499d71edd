"""Section-bend validation on the multi-section twin: composed vs isolated (issue 12)."""

import json

import numpy as np
import pytest

from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.sections import SectionsMap
from bendmap.validation.section_io import (
    render_section_markdown,
    section_result_from_dict,
    section_result_to_dict,
    write_section_result,
)
from bendmap.validation.section_targets import SECTION_TARGETS, SectionTarget, targets_for
from bendmap.validation.sections import TRIAL_REFINE_G, run_section_validation, ts_for_target

#: coupled targets: the distal tendons' load bends the proximal section too
TARGETS = (SectionTarget((20.0, 20.0), (200.0, 200.0)), SectionTarget((30.0, 25.0), (200.0, 200.0)),
           SectionTarget((-20.0, -20.0), (500.0, 200.0)))


@pytest.fixture(scope="module")
def results(sections2):
    robot, smap = sections2
    return {m: run_section_validation(smap, m, description=robot, targets=TARGETS, seed=3)
            for m in ("composed", "isolated")}


def test_composed_is_accurate_and_isolated_worse_on_coupled_targets(results):
    comp, iso = results["composed"].summary(), results["isolated"].summary()
    assert comp["n_points"] == 6 and comp["n_not_commanded"] == 0
    assert comp["mean_abs_error_deg"] < 2.5
    assert iso["n_points"] >= 2
    assert iso["mean_abs_error_deg"] > 2 * comp["mean_abs_error_deg"]
    # the isolated proximal section ignores the distal tendons passing through it
    s2 = results["isolated"].summary(2)
    assert s2["mean_abs_error_deg"] > 5.0


def test_same_seed_same_twin_for_both_methods(results, sections2):
    robot, smap = sections2
    again = run_section_validation(smap, "composed", description=robot, targets=TARGETS, seed=3)
    assert again == results["composed"]
    other = run_section_validation(smap, "composed", description=robot, targets=TARGETS, seed=4)
    assert other.rows != again.rows


def test_rows_say_what_was_commanded(results):
    rows = results["composed"].rows
    assert [(r.target, r.section) for r in rows] == [(i, j) for i in range(3) for j in (1, 2)]
    r = rows[2]
    assert r.bend_target_deg == 30.0 and r.tl_g == 200.0 and r.ts_g > r.tl_g
    assert r.abs_error_deg == pytest.approx(abs(r.bend_measured_deg - 30.0))
    assert r.pct_error == pytest.approx(100 * r.abs_error_deg / 30.0)


def test_json_round_trip_and_files(results, tmp_path):
    res = results["isolated"]
    doc = json.loads(json.dumps(section_result_to_dict(res)))
    assert set(doc["summary"]) >= {"mean_abs_error_deg", "mean_pct_error"}
    back = section_result_from_dict(doc)  # NaN rows (not commanded) compare through the dict
    assert section_result_to_dict(back) == section_result_to_dict(res)
    assert [r.status for r in back.rows] == [r.status for r in res.rows]
    paths = write_section_result(res, tmp_path)
    assert paths["json"].name == "validation_s2_isolated.json"
    md = paths["md"].read_text()
    assert md == render_section_markdown(res) and "**all sections**" in md
    with pytest.raises(DataError, match="not a bendmap.section_validation/1 document"):
        section_result_from_dict({"schema": "x"})


def test_composed_can_command_from_rest_along_the_ramp(sections2, sections2_release):
    """``release=``: the composed method's T_s are the ramp-aware commander's from rest (its
    prediction lands on every target), and it says so in ``meta``; isolated is unchanged."""
    from bendmap.statics.section_commander import SectionsState, command_from_state

    robot, smap = sections2
    rel = sections2_release[1]
    res = run_section_validation(smap, "composed", description=robot, targets=TARGETS[:2],
                                 seed=3, release=rel)
    assert res.meta["composed_command"] == "ramp" and res.summary()["n_points"] == 4
    t = TARGETS[1]
    cmd = command_from_state(rel, SectionsState(t.tl_g, t.tl_g, (0.0,) * 6), t.section_bend_deg,
                             t.tl_g, n_sub=8)
    assert [r.ts_g for r in res.rows[2:]] == list(cmd.ts_g)
    np.testing.assert_allclose(cmd.section_bend_deg, t.section_bend_deg, atol=0.1)
    assert res.summary()["mean_abs_error_deg"] < 2.5
    iso = run_section_validation(smap, "isolated", description=robot, targets=TARGETS[:2],
                                 seed=3, release=rel)
    assert "composed_command" not in iso.meta
    other = SectionsMap(smap.section_maps, smap.arm_mm, smap.mu)
    with pytest.raises(DataError, match="the releasing branches belong to another map"):
        ts_for_target(other, "composed", t, rel)


def test_composed_along_the_ramp_with_stuck_tendons(sections2, sections2_release):
    """``stuck_tendons=True``: the commander's prediction with the tendons' stuck tensions
    (``statics.section_tendons``) gives the T_s, and ``meta`` says so."""
    from bendmap.statics.section_commander import SectionsState, command_from_state

    robot, smap = sections2
    rel = sections2_release[1]
    res = run_section_validation(smap, "composed", description=robot, targets=TARGETS[1:2],
                                 seed=3, release=rel, stuck_tendons=True)
    assert res.meta["composed_command"] == "ramp, stuck tendons"
    t = TARGETS[1]
    cmd = command_from_state(rel, SectionsState(t.tl_g, t.tl_g, (0.0,) * 6), t.section_bend_deg,
                             t.tl_g, n_sub=8, stuck_tendons=True)
    assert [r.ts_g for r in res.rows] == list(cmd.ts_g)
    np.testing.assert_allclose(cmd.section_bend_deg, t.section_bend_deg, atol=0.1)
    assert res.summary()["mean_abs_error_deg"] < 2.5


def test_the_trial_twin_refines_its_slipping_increments(sections2):
    """``refine_g``: the trials' twin redoes the increments in which a joint slips in
    sub-increments, so a noise-free trial lands where a uniformly fine stepping of the same
    command lands (its plain 2 g increments are off by a fraction of a stair); ``meta`` says
    which."""
    from bendmap.twin.propagation import PropagationParams
    from bendmap.twin.section_robot import MultiSectionTwin

    robot, smap = sections2
    res = {r: run_section_validation(smap, "composed", description=robot, targets=TARGETS,
                                     seed=3, noise_free=True, refine_g=r) for r in (None, 0.25)}
    assert [r.ts_g for r in res[0.25].rows] == [r.ts_g for r in res[None].rows]
    fine = []
    for i, t in enumerate(TARGETS):
        twin = MultiSectionTwin(robot, propagation=PropagationParams(mu_sd=0.0), step_g=0.25)
        twin.apply(t.tl_g, t.tl_g)
        twin.relax()
        twin.apply(t.tl_g, [r.ts_g for r in res[None].rows if r.target == i])
        fine += twin.section_bend_deg()
    np.testing.assert_allclose([r.bend_measured_deg for r in res[0.25].rows], fine, atol=0.1)
    assert np.max(np.abs([r.bend_measured_deg for r in res[None].rows] - np.array(fine))) > 0.5
    assert res[0.25].meta["refine_g"] == 0.25 and res[None].meta["refine_g"] is None
    default = run_section_validation(smap, "composed", description=robot, targets=TARGETS,
                                     seed=3, noise_free=True)
    assert TRIAL_REFINE_G is None and default == res[None]  # opt-in: the plain 2 g twin


def test_the_grids_s_bend_is_reached_on_three_sections(sections3):
    """Target 4's T_l was chosen so the composed maps reach the S-bend: on the noise-free
    three-section test map the composed inverse reaches it (the T_l before, 1000, 200, 200 g,
    is refused there)."""
    smap = sections3[1]
    ts = ts_for_target(smap, "composed", targets_for(3)[4])
    np.testing.assert_allclose(smap.forward(targets_for(3)[4].tl_g, ts).section_bend_deg,
                               targets_for(3)[4].section_bend_deg, atol=0.05 + 1e-9)
    before = SectionTarget(targets_for(3)[4].section_bend_deg, (1000.0, 200.0, 200.0))
    with pytest.raises(InfeasibleError):
        ts_for_target(smap, "composed", before)


def test_grid_and_methods_are_checked(sections2):
    grid = targets_for(2)
    assert len(grid) == len(SECTION_TARGETS) and all(len(t.tl_g) == 2 for t in grid)
    signs = np.sign([b for t in targets_for(4) for b in t.section_bend_deg])
    assert (signs > 0).any() and (signs < 0).any()
    assert targets_for(6)[1].section_bend_deg[4:] == SECTION_TARGETS[1].section_bend_deg[:2]
    with pytest.raises(DataError, match="must be in -60..60 deg, not 0"):
        SectionTarget((0.0,), (200.0,))
    with pytest.raises(DataError, match="2 bends and 1 T_l values"):
        SectionTarget((10.0, 10.0), (200.0,))
    smap = sections2[1]
    with pytest.raises(DataError, match="unknown method 'paper' for a multi-section robot; "
                                        "valid: composed, isolated"):
        ts_for_target(smap, "paper", TARGETS[0])
    with pytest.raises(DataError, match="target of 1 sections for a map of 2"):
        ts_for_target(smap, "composed", SectionTarget((10.0,), (200.0,)))


def test_a_refused_target_is_commanded_at_the_closest_when_asked(sections2):
    """``closest=True``: the composed inverse's refusal is commanded at its ``closest`` T_s,
    counted in the means with status ``closest``; without it the row is left out."""
    from bendmap.errors import InfeasibleError

    robot, smap = sections2
    refused = SectionTarget((22.4, 9.7), (249.0, 784.0))  # no T_s reaches it on this map
    with pytest.raises(InfeasibleError) as info:
        ts_for_target(smap, "composed", refused)
    grid = (TARGETS[0], refused)
    skip = run_section_validation(smap, "composed", description=robot, targets=grid, seed=3)
    near = run_section_validation(smap, "composed", description=robot, targets=grid, seed=3,
                                  closest=True)
    assert [r.status for r in skip.rows[2:]] == ["infeasible"] * 2
    assert [r.status for r in near.rows[2:]] == ["closest"] * 2
    np.testing.assert_allclose([r.ts_g for r in near.rows[2:]], info.value.closest["ts_g"])
    assert all(np.isfinite(r.bend_measured_deg) for r in near.rows)
    assert near.rows[:2] == skip.rows[:2]  # the solved target is commanded as before
    assert skip.summary()["n_points"] == 2 and near.summary()["n_points"] == 4
    assert near.summary()["n_not_commanded"] == 0 and near.meta["refused"] == "closest"
    assert near.summary()["n_closest"] == 2 and skip.summary()["n_closest"] == 0
    # isolated refuses section by section: no T_s for every section, so it stays refused
    iso = run_section_validation(smap, "isolated", description=robot, targets=(refused,),
                                 seed=3, closest=True)
    assert {r.status for r in iso.rows} <= {"ok", "closest", "infeasible"}
    assert all(r.status != "closest" for r in iso.rows)


def test_a_refusal_without_one_finite_t_s_per_section_stays_refused():
    """``isolated`` refuses section by section: its ``closest`` holds one section's T_s, so
    even with ``closest=True`` the row stays refused; a full finite vector is commanded."""
    from bendmap.errors import InfeasibleError
    from bendmap.validation.sections import _refused

    one = InfeasibleError("s2", reason="above_max", closest={"ts_g": [900.0]})
    ts, status = _refused(one, 2, True)
    assert status == "above_max" and np.isnan(ts).all() and ts.shape == (2,)
    nan = InfeasibleError("x", reason="infeasible", closest={"ts_g": [900.0, float("nan")]})
    assert _refused(nan, 2, True)[1] == "infeasible"
    full = InfeasibleError("x", reason="infeasible", closest={"ts_g": [900.0, 700.0]})
    ts, status = _refused(full, 2, True)
    assert status == "closest" and ts.tolist() == [900.0, 700.0]
    assert _refused(full, 2, False)[1] == "infeasible"


def test_without_targets_the_grid_is_the_documented_one_scaled_to_the_robot(sections2):
    """targets=None: the documented grid scaled to the robot's sections, as the command line
    runs it (a robot of other units got the unscaled grid from the library)."""
    import dataclasses

    from bendmap.robot import RobotDescription
    from bendmap.validation.section_targets import targets_for, targets_for_robot

    robot, smap = sections2
    short = RobotDescription(tuple(dataclasses.replace(
        s, unit=dataclasses.replace(s.unit, max_bend_deg=15.0)) for s in robot.sections))
    grid = targets_for_robot(short)
    assert grid != targets_for(2)
    res = run_section_validation(smap, "isolated", description=short, seed=0, noise_free=True)
    got = sorted({(r.target, r.section, r.bend_target_deg) for r in res.rows})
    assert got == sorted((i, j + 1, b) for i, t in enumerate(grid)
                         for j, b in enumerate(t.section_bend_deg))
