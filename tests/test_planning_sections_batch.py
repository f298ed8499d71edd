import numpy as np
import pytest

from bendmap.geometry import joint_xy_from_theta
from bendmap.planning.paths import arc_path, polyline_path
from bendmap.planning.sections_batch import (
    INFEASIBLE_MM,
    StepBatch,
    batched_lm,
    costs_from_tensions,
    residuals_from_tensions,
)
from bendmap.planning.sections_ftl import bounds_of_steps
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    rss_from_tensions,
    sections_insertion_steps,
    unit_of,
)

STEP_MM = 8.75


def _batch(desc, path, limit_g=6000.0):
    steps = tuple(st for st in sections_insertion_steps(path, desc, step_mm=STEP_MM) if st.n_outside)
    lo, hi = bounds_of_steps(desc, steps, limit_g)
    return StepBatch(steps, lo, hi, unit_of(desc))


def test_residual_norm_is_the_rss_of_each_step(sections2):
    desc, smap = sections2
    batch = _batch(desc, arc_path(70, 90))
    rng = np.random.default_rng(1)
    k = len(batch.steps)
    step_of = rng.integers(0, k, 40)
    x = rng.uniform(batch.lo_g[step_of], batch.hi_g[step_of])
    rss = np.sqrt(costs_from_tensions(smap, batch, step_of, x))
    n_feasible = 0
    for q in range(len(x)):
        st = batch.steps[step_of[q]]
        want = float(rss_from_tensions(smap, st, x[q, :2], x[q, 2:], batch.unit))
        if np.isfinite(want):
            n_feasible += 1
            assert rss[q] == pytest.approx(want, rel=1e-9, abs=1e-9)
        else:  # outside the map's levels: every counted point at the infeasible residual
            n_pts = len(st.insertion.reference_xy_mm)
            assert rss[q] == pytest.approx(INFEASIBLE_MM * np.sqrt(2 * n_pts))
    assert 20 < n_feasible < len(x)  # both kinds of query were checked


def test_queries_the_map_cannot_answer_get_the_infeasible_residual(sections2):
    desc, smap = sections2
    batch = _batch(desc, arc_path(70, 90))
    last = len(batch.steps) - 1
    x = np.array([[5000.0, 5000.0, 5000.0, 5000.0], [300.0, 300.0, 400.0, 400.0]])
    r = residuals_from_tensions(smap, batch, np.array([last, last]), x)
    n_pts = len(batch.steps[last].insertion.reference_xy_mm)
    assert np.all(r[0, :2 * n_pts] == INFEASIBLE_MM)
    assert np.all(np.abs(r[1]) < INFEASIBLE_MM / 10)


def test_inactive_sections_are_fixed_relaxed(sections2):
    desc, smap = sections2
    batch = _batch(desc, arc_path(70, 90))
    one = [i for i, st in enumerate(batch.steps) if st.n_active == 1]
    assert one and np.all(batch.lo_g[one][:, [1, 3]] == REST_TL_G)
    assert not batch.free[one][:, [1, 3]].any() and batch.free[one][:, [0, 2]].all()
    x, _ = batched_lm(smap, batch.select(np.array(one)), batch.hi_g[one])
    assert np.all(x[:, [1, 3]] == REST_TL_G)


def test_lm_recovers_tensions_a_path_through_the_robot_asks_for(sections2):
    """The path through the robot's own joints at known tensions: LM from a start 200-300 g
    away finds them (from the relaxed state it cannot: no bend, no gradient)."""
    desc, smap = sections2
    tl, ts = np.array([300.0, 500.0]), np.array([1400.0, 1700.0])
    theta = smap.forward(tl, ts).theta_deg
    assert theta.sum() > 20.0  # a real bend
    joints = joint_xy_from_theta(theta, unit=unit_of(desc))[::-1]  # base (origin) .. tip
    path = polyline_path(np.vstack([joints, joints[-1] + [[20.0, 0.0]] @ np.eye(2)]))
    batch = _batch(desc, path)
    last = np.array([len(batch.steps) - 1])
    sub = batch.select(last)
    start = np.array([[500.0, 300.0, 1200.0, 1900.0]])
    c0 = costs_from_tensions(smap, sub, np.array([0]), start)[0]
    x, cost = batched_lm(smap, sub, start, iterations=40)
    assert c0 > 100.0 and np.sqrt(cost[0]) < 0.05
    assert np.sqrt(costs_from_tensions(smap, sub, np.array([0]), x))[0] == pytest.approx(
        np.sqrt(cost[0]), abs=1e-9)


def test_lm_never_ends_worse_than_its_start(sections2):
    desc, smap = sections2
    batch = _batch(desc, arc_path(50, 150))
    rng = np.random.default_rng(2)
    x0 = rng.uniform(batch.lo_g, batch.hi_g)
    c0 = costs_from_tensions(smap, batch, np.arange(len(x0)), x0)
    x, cost = batched_lm(smap, batch, x0, iterations=3)
    assert np.all(cost <= c0 + 1e-9) and np.all((x >= batch.lo_g) & (x <= batch.hi_g))
