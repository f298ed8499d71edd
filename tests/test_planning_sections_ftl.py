import numpy as np
import pytest

from bendmap.planning.paths import arc_path, s_curve_path
from bendmap.planning.sections_bound import sections_free_joint_bound
from bendmap.planning.sections_ftl import bounds_of_steps, sections_ftl_planner
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps
from bendmap.planning.sections_registry import SMOOTH_MAX_DT_G, get_sections_planner

STEP_MM = 8.75
ARC = arc_path(70, 90)


class CountingMap:
    """A map that counts its forward calls and queries."""

    def __init__(self, smap):
        self.smap, self.calls, self.queries = smap, 0, 0

    def forward(self, tl_g, ts_g, **kw):
        self.calls += 1
        self.queries += int(np.prod(np.shape(tl_g)[:-1]))
        return self.smap.forward(tl_g, ts_g, **kw)


@pytest.fixture(scope="module")
def plans(sections2):
    desc, smap = sections2
    return {name: get_sections_planner(name)(ARC, smap, desc, step_mm=STEP_MM)
            for name in ("sections-algorithm1", "sections-ftl", "sections-ftl-smooth")}


def test_ftl_beats_generalised_algorithm1_and_stays_above_the_bound(plans, sections2):
    """``sections-ftl`` plans at least 25 % below generalised Algorithm 1 where the sections
    must bend differently (the S-curve), and not above it on the 90 deg arc. On the arc the
    margin was 25 % only while Algorithm 1 missed step 8 (8.59 mm on the twin before the
    break-loose re-calibration; 0.99 mm on today's): ``sections-ftl`` plans the same (1.57 ->
    1.56 mm), at the map's optimum on every step (a 2^15-point Sobol search over the tensions
    with a random polish finds nothing better), so the margin left there (1.56 against 1.90) is
    Algorithm 1's, not a planner's loss."""
    desc, smap = sections2
    ftl = plans["sections-ftl"]
    assert ftl.summary()["mean_rss_mm"] < plans["sections-algorithm1"].summary()["mean_rss_mm"]
    scurve = s_curve_path(70, 45)
    s_ftl = sections_ftl_planner(scurve, smap, desc, step_mm=STEP_MM)
    s_alg = get_sections_planner("sections-algorithm1")(scurve, smap, desc, step_mm=STEP_MM)
    assert s_ftl.summary()["mean_rss_mm"] < 0.75 * s_alg.summary()["mean_rss_mm"]
    for path, plan in ((ARC, ftl), (scurve, s_ftl)):
        bound = sections_free_joint_bound(path, desc, step_mm=STEP_MM)
        for b, s in zip(bound, plan.steps, strict=True):
            assert b <= s.rss_mm + 1e-6, s.step


def test_ftl_respects_limits_and_keeps_inside_sections_relaxed(plans):
    for name in ("sections-ftl", "sections-ftl-smooth"):
        for s in plans[name].steps:
            assert max(s.tl_g + s.ts_g) <= 6000.0 and min(s.tl_g + s.ts_g) >= 100.0
            for j in range(s.n_active, len(s.tl_g)):
                assert s.tl_g[j] == s.ts_g[j] == REST_TL_G
    smooth = plans["sections-ftl-smooth"].summary()
    assert smooth["max_dt_g"] <= SMOOTH_MAX_DT_G + 1e-6
    assert plans["sections-ftl"].summary()["max_dt_g"] > SMOOTH_MAX_DT_G  # the bound binds
    assert smooth["mean_rss_mm"] < 2 * plans["sections-ftl"].summary()["mean_rss_mm"] + 1.0


def test_ftl_asks_the_map_a_few_large_questions(sections2):
    """At most three forward calls per step (the sequential sweep) plus a fixed number for the
    batched phases, each with many queries (half- vs quarter-unit steps)."""
    desc, smap = sections2
    for step_mm in (STEP_MM, STEP_MM / 2):
        cm = CountingMap(smap)
        plan = sections_ftl_planner(ARC, cm, desc, step_mm=step_mm)
        n_steps = sum(s.n_outside > 0 for s in plan.steps)
        assert cm.calls <= 3 * n_steps + 60
        assert cm.queries > 100 * n_steps  # the coarse start alone asks ~100 per step


def test_ftl_is_reproducible_and_seeded(sections2):
    desc, smap = sections2
    a = sections_ftl_planner(s_curve_path(70, 45), smap, desc, step_mm=STEP_MM)
    b = sections_ftl_planner(s_curve_path(70, 45), smap, desc, step_mm=STEP_MM)
    assert [s.ts_g for s in a.steps] == [s.ts_g for s in b.steps]


def test_bounds_of_steps_fix_the_sections_still_inside(sections2):
    desc, _ = sections2
    steps = tuple(st for st in sections_insertion_steps(ARC, desc, step_mm=STEP_MM) if st.n_outside)
    lo, hi = bounds_of_steps(desc, steps, 6000.0)
    assert steps[0].n_active == 1 and lo[0, 1] == hi[0, 1] == lo[0, 3] == hi[0, 3] == REST_TL_G
    assert steps[-1].n_active == 2 and (hi[-1] > lo[-1]).all()
    assert lo[-1, 0] == desc.sections[0].tl_levels_g[0] and hi[-1, 2] == 6000.0
    assert hi[-1, 1] == min(desc.sections[1].tl_levels_g[-1], 6000.0)
