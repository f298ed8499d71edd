"""Multi-section figures: the coloured shape follows the planar kinematics; error bars."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.geometry import joint_xy_from_theta
from bendmap.robot import default_robot
from bendmap.viz.sections import plot_section_errors, plot_section_shape, section_xy_from_theta


def test_section_points_are_the_chain_kinematics():
    desc = default_robot(4)
    theta = np.linspace(-6.0, 10.0, 12)
    parts = section_xy_from_theta(desc, theta)
    assert [len(p) for p in parts] == [4, 4, 4, 4]
    joints = joint_xy_from_theta(theta)  # tip first, base last
    np.testing.assert_allclose(parts[3][0], [0.0, 0.0])  # s4 starts at the base
    np.testing.assert_allclose(parts[0][-1], joints[0])  # s1 ends at the tip
    np.testing.assert_allclose(parts[1][-1], parts[0][0])  # sections join
    straight = section_xy_from_theta(desc, np.zeros(12))
    assert straight[0][-1, 0] == pytest.approx(12 * desc.sections[0].unit.height_mm)
    with pytest.raises(DataError, match="expected 12 finite unit angles, got shape"):
        section_xy_from_theta(desc, np.zeros(11))


def test_shape_figure_colours_each_section():
    desc = default_robot(3)
    theta = np.full(9, 5.0)
    ax = plot_section_shape(desc, theta)
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    assert [ln.get_label() for ln in lines] == ["s1", "s2", "s3"]
    assert len({ln.get_color() for ln in lines}) == 3
    np.testing.assert_allclose(lines[0].get_xydata(), section_xy_from_theta(desc, theta)[0])


def test_error_bars_hold_the_numbers():
    ax = plot_section_errors({"composed": {1: 1.0, 4: 1.4}, "isolated": {1: 1.0, 4: 9.0}})
    heights = [p.get_height() for p in ax.patches]
    assert heights == [1.0, 1.4, 1.0, 9.0]
    assert [t.get_text() for t in ax.get_xticklabels()] == ["S = 1", "S = 4"]
    with pytest.raises(DataError, match="no methods given"):
        plot_section_errors({})


# --- the figures of a multi-section plan (issue 13 item 7) -------------------------------------

def _synthetic_plan(desc, path, planner="synthetic"):
    """A plan of ``desc`` along ``path``: outside joints bent by a few degrees, made-up tensions
    (per section and step distinct), scores from the geometry."""
    from bendmap.planning.scoring import scores_from_theta
    from bendmap.planning.sections_insertion import sections_insertion_steps
    from bendmap.planning.sections_result import SectionsPlan, SectionsPlanStep

    unit = desc.sections[0].unit
    rows = []
    for st in sections_insertion_steps(path, desc):
        theta = np.where(st.outside, 3.0 + 0.5 * np.arange(len(st.outside)), 0.0)
        sc = scores_from_theta(theta, st.insertion, unit=unit).as_dict()
        rows.append(SectionsPlanStep(
            step=st.step, depth_mm=st.insertion.depth_mm, n_outside=st.n_outside,
            n_active=st.n_active, theta_deg=tuple(theta.tolist()),
            tl_g=tuple(300.0 * (j + 1) + st.step for j in range(desc.n_sections)),
            ts_g=tuple(400.0 * (j + 1) + 2 * st.step for j in range(desc.n_sections)),
            **{k: sc[k] for k in ("rss_mm", "mean_mm", "max_mm", "mean_pct", "max_pct")}))
    return SectionsPlan(planner, tuple(desc.unit_names), tuple(rows))


@pytest.fixture(scope="module")
def two_section_plan():
    from bendmap.planning.paths import arc_path

    desc, path = default_robot(2), arc_path(70.0, 90.0)
    xy = np.asarray(path.xy_from_s(np.linspace(0.0, path.length_mm, 200)))
    return desc, xy, _synthetic_plan(desc, path)


def _lines(ax, label):
    return [ln for ln in ax.get_lines() if ln.get_label() == label]


def test_insertion_shapes_are_the_plan_geometry_at_a_step(two_section_plan):
    from bendmap.geometry import insertion_sample_xy_from_theta, sample_s_mm_from_depth
    from bendmap.viz.sections import plot_section_insertion

    desc, xy, plan = two_section_plan
    ax = plot_section_insertion(desc, xy, plan, every=4)
    st = plan.steps[15]  # step 16: 70 mm deep, 4 of 6 units out, s2 straddles the origin
    assert (st.step, st.n_outside) == (16, 4)
    pts = insertion_sample_xy_from_theta(st.theta_deg, st.depth_mm)  # (6, 4, 2) distal first
    s = sample_s_mm_from_depth(st.depth_mm, 6)
    # s2 (units 5, 4, 3, proximal first): the origin, then its sample points beyond it
    keep = s[[5, 4, 3]].ravel() > 0
    want_s2 = np.vstack([[0.0, 0.0], pts[[5, 4, 3]].reshape(-1, 2)[keep]])
    (line,) = _lines(ax, "_s2 step 16")
    np.testing.assert_allclose(line.get_xydata(), want_s2, atol=1e-9)
    # s1 (units 2, 1, 0): from s2's tip (the base joint of unit 2) through all its points
    want_s1 = np.vstack([pts[3, -1], pts[[2, 1, 0]].reshape(-1, 2)])
    (line,) = _lines(ax, "_s1 step 16")
    np.testing.assert_allclose(line.get_xydata(), want_s1, atol=1e-9)
    assert line.get_xydata()[-1, 1] > 10.0  # the tip is bent off the axis


def test_every_k_selects_the_steps_drawn(two_section_plan):
    from bendmap.viz.sections import plot_section_insertion, steps_every

    desc, xy, plan = two_section_plan
    assert len(plan.steps) == 24
    assert steps_every(plan, 4) == (4, 8, 12, 16, 20, 24)
    assert steps_every(plan, 5) == (5, 10, 15, 20, 24)  # the last step always
    assert steps_every(plan, 1) == tuple(range(1, 25))
    ax = plot_section_insertion(desc, xy, plan, every=5)
    assert [t.get_text() for t in ax.texts] == ["5", "10", "15", "20", "24"]
    drawn = {ln.get_label().split()[-1] for ln in ax.get_lines()
             if ln.get_label().startswith("_s") and "step" in ln.get_label()}
    assert drawn == {"5", "10", "15", "20"}  # step 24 carries the legend labels s1, s2
    assert len(_lines(ax, "s1")) == 1 and len(_lines(ax, "s2")) == 1


def test_inside_part_is_grey_on_the_axis_and_explained(two_section_plan):
    from bendmap.viz.sections import (
        CHANNEL_STUB_MM,
        INSIDE_COLOUR,
        SECTION_COLOURS,
        plot_section_insertion,
        section_insertion_xy,
    )

    desc, xy, plan = two_section_plan
    # geometry: at step 16 s2's inside part runs on the axis from its base joint to the origin
    st = plan.steps[15]
    outside, inside = section_insertion_xy(desc, st.theta_deg, st.depth_mm)[1]
    np.testing.assert_allclose(inside[[0, -1]], [[st.depth_mm - 6 * 17.5, 0.0], [0.0, 0.0]])
    assert np.allclose(inside[:, 1], 0.0) and (np.diff(inside[:, 0]) > 0).all()
    np.testing.assert_allclose(outside[0], [0.0, 0.0])
    ax = plot_section_insertion(desc, xy, plan, every=4)
    label = f"inside the channel (drawn to x = -{CHANNEL_STUB_MM:g} mm)"
    inside = [ln for ln in ax.get_lines() if ln.get_label() in (label, "_inside")]
    # s1 at steps 4, 8 and s2 at 8, 12, 16, 20 (at 12 s1's base joint is at the origin; at 4
    # s2 lies from x = -87.5 to -35 mm, wholly beyond the drawn stub)
    assert len(inside) == 6
    for ln in inside:
        assert ln.get_color() == INSIDE_COLOUR
        d = ln.get_xydata()
        assert (d[:, 0] <= 1e-9).all() and (d[:, 0] >= -CHANNEL_STUB_MM).all()
        assert np.allclose(d[:, 1], 0.0)
    coloured = [ln for ln in ax.get_lines() if ln.get_color() in SECTION_COLOURS]
    assert coloured and all(ln.get_xdata().min() >= -1e-9 for ln in coloured)
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert label in legend and "channel (x ≤ 0)" in legend
    assert "synthetic" in ax.get_title()
    assert f"{plan.summary()['mean_rss_mm']:.2f} mm planned" in ax.get_title()


def test_colours_agree_between_the_panels(two_section_plan):
    from bendmap.viz.sections import SECTION_COLOURS, plot_section_plan

    desc, xy, plan = two_section_plan
    ins, ten = plot_section_plan(desc, xy, plan)
    assert ins.get_title().startswith("(a) ") and ten.get_title().startswith("(b) ")
    assert ten.get_ylabel() == "tension [gf]"
    for j in range(2):
        colour = SECTION_COLOURS[j]
        (shape,) = _lines(ins, f"s{j + 1}")
        (tl,) = _lines(ten, f"s{j + 1} $T_l$")
        (ts,) = _lines(ten, f"s{j + 1} $T_s$")
        assert shape.get_color() == tl.get_color() == ts.get_color() == colour
        assert (tl.get_linestyle(), ts.get_linestyle()) == ("--", "-")
        np.testing.assert_array_equal(tl.get_ydata(), [s.tl_g[j] for s in plan.steps])
        np.testing.assert_array_equal(ts.get_ydata(), [s.ts_g[j] for s in plan.steps])
        np.testing.assert_array_equal(ts.get_xdata(), np.arange(1, 25))


@pytest.mark.parametrize("every", [0, -4, 2.5, True])
def test_bad_every_is_refused(two_section_plan, every):
    from bendmap.viz.sections import plot_section_insertion, plot_section_plan

    desc, xy, plan = two_section_plan
    with pytest.raises(DataError, match=r"^every must be a whole number of steps >= 1, got "):
        plot_section_insertion(desc, xy, plan, every=every)
    with pytest.raises(DataError, match=r"^every must be a whole number"):
        plot_section_plan(desc, xy, plan, every=every)


def test_plan_of_another_robot_is_refused(two_section_plan):
    from bendmap.viz.sections import plot_section_insertion, plot_section_plan

    _, xy, plan = two_section_plan
    msg = (r"^plan 'synthetic' is of 6 units in 2 sections, not of this robot \(9 units in 3 "
           r"sections of 3,3,3\)$")
    with pytest.raises(DataError, match=msg):
        plot_section_insertion(default_robot(3), xy, plan)
    with pytest.raises(DataError, match=msg):
        plot_section_plan(default_robot(3), xy, plan)
    with pytest.raises(DataError, match=r"reference path: expected an \(n >= 2, 2\) array"):
        plot_section_insertion(default_robot(2), xy[:, :1], plan)


def test_reached_shapes_are_drawn_dashed_when_verified(two_section_plan):
    import dataclasses

    from bendmap.planning.result import Reached
    from bendmap.viz.sections import plot_section_insertion, section_insertion_xy

    desc, xy, plan = two_section_plan
    ax = plot_section_insertion(desc, xy, plan)  # not verified: nothing dashed
    assert not [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    # "reached": every outside joint 2 deg more than planned
    steps = []
    for s in plan.steps:
        th = tuple(t + 2.0 if i < s.n_outside else 0.0 for i, t in enumerate(s.theta_deg))
        steps.append(dataclasses.replace(s, reached=Reached(th, 1.0, 1.0, 1.0, 1.0, 1.0)))
    verified = dataclasses.replace(plan, steps=tuple(steps))
    ax = plot_section_insertion(desc, xy, verified, every=8)
    (line,) = _lines(ax, "_reached s1 step 16")
    want = section_insertion_xy(desc, steps[15].reached.theta_deg, 70.0)[0][0]
    np.testing.assert_allclose(line.get_xydata(), want)
    assert line.get_linestyle() == "--"
    assert {ln.get_label() for ln in ax.get_lines() if ln.get_label().startswith("_reached s")} \
        == {f"_reached s{j} step {k}" for j in (1, 2) for k in (8, 16, 24)} - {"_reached s2 step 8"}
    assert "reached on the twin (dashed)" in [t.get_text() for t in ax.get_legend().get_texts()]
    assert "1.00 mm reached" in ax.get_title()
    ax = plot_section_insertion(desc, xy, verified, reached=False)
    assert not _lines(ax, "_reached s1 step 16")
