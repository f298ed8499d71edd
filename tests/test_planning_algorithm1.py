import numpy as np
import pytest

from _planning_fakes import STOP_DEG, FakeStatics
from bendmap.errors import InfeasibleError
from bendmap.planning import arc_path, polyline_path
from bendmap.planning.algorithm1 import (
    algorithm1,
    algorithm1_grids,
    algorithm1_loop,
    theta_nominal_deg_from_path,
)

ARC = arc_path(40, 82.3)


def test_theta_nominal_is_chord_over_first_unit():
    assert theta_nominal_deg_from_path(ARC) == pytest.approx(12.5335, abs=1e-4)
    # = half the angle the arc subtends over one unit height
    assert theta_nominal_deg_from_path(ARC) == pytest.approx(np.degrees(17.5 / 40 / 2), rel=1e-12)


def test_grids_match_the_paper():
    theta, tl = algorithm1_grids(12.5335)
    assert theta.size == 17 and tl.size == 17
    np.testing.assert_allclose(np.diff(theta), 1.25)
    np.testing.assert_allclose(np.diff(tl), 56.25)
    assert tl[0] == 100 and tl[-1] == 1000 and tl[11] == 718.75
    np.testing.assert_allclose(theta[[6, 12, 13, 14]], [10.0335, 17.5335, 18.7835, 20.0335])


def test_one_unit_steps_pick_table7_angles_with_fake_map():
    # with one unit outside the fit depends only on theta_proximal: grid + stop decide
    plan = algorithm1(ARC, FakeStatics())
    chosen = [round(s.theta_deg[2], 2) for s in plan.steps[3:7]]
    assert chosen == [10.03, 17.53, 18.78, 18.78]
    assert all(s.tl_g == 100.0 for s in plan.steps[3:7])  # first feasible T_l wins ties
    assert all(s.theta_deg[:2] == (0.0, 0.0) for s in plan.steps[3:7])
    assert [s.n_outside for s in plan.steps] == [0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3]


def test_vectorised_equals_literal_loop():
    for path in (ARC, arc_path(25, 150), arc_path(80, 60)):
        a = algorithm1(path, FakeStatics(), m=8, n=6)
        b = algorithm1_loop(path, FakeStatics(), m=8, n=6)
        for sa, sb in zip(a.steps, b.steps, strict=True):
            assert sa.tl_g == sb.tl_g and sa.ts_g == pytest.approx(sb.ts_g, abs=1e-9)
            np.testing.assert_allclose(sa.theta_deg, sb.theta_deg, atol=1e-9)
            assert sa.rss_mm == pytest.approx(sb.rss_mm, abs=1e-9)


def test_planned_angles_respect_the_map():
    fake = FakeStatics()
    for s in algorithm1(ARC, fake).steps:
        assert max(s.theta_deg) <= STOP_DEG
        if s.n_outside:
            assert s.ts_g > s.tl_g


def test_no_feasible_cell_raises():
    # nominal 55 deg: the whole grid (45..65 deg) is beyond the stop
    tight = arc_path(9, 360)
    with pytest.raises(InfeasibleError, match=r"algorithm1: no feasible grid cell at step 4 \(1 "
                                              r"unit\(s\) outside\): theta_proximal"):
        algorithm1(tight, FakeStatics())


def test_straight_path_straight_plan():
    plan = algorithm1(polyline_path([[0, 0], [80, 0]]), FakeStatics(), delta_theta_deg=10)
    # nominal 0 deg: grid -10..10; the fake onset at T_l = 100 g is 1.4 deg, so 1.25 is skipped
    assert plan.info["theta_nominal_deg"] == 0.0
    assert plan.steps[3].theta_deg[2] == pytest.approx(2.5)
