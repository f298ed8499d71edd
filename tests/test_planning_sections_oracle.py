import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.planning.paths import arc_path
from bendmap.planning.sections_history import sections_history_planner
from bendmap.planning.sections_insertion import REST_TL_G
from bendmap.planning.sections_oracle import ORACLE_VARIANTS, floor_from_plan
from bendmap.planning.sections_verify import verify_sections_plan

STEP_MM = 17.5
ARC = arc_path(70, 90)
SCALES_G = (200.0,)
STEP_G = 25.0  # coarser tension increments than the verifier's default: a fast test


def _assert_is_its_verification(floor, plan, desc, refine_g=None):
    """The floor's figures are the verifier's (relax-insert) on its own schedule, step by
    step; the verifier's default refinement unless ``refine_g``."""
    kw = {} if refine_g is None else {"refine_g": refine_g}
    again = verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, step_g=STEP_G,
                                 approach="relax-insert", **kw)
    got = np.array([s.reached.rss_mm for s in again.steps])
    out = np.isfinite(floor.rss_mm)
    assert got[out] == pytest.approx(floor.rss_mm[out], abs=1e-9)


@pytest.fixture(scope="module")
def start(sections2_release):
    desc, rel = sections2_release
    return sections_history_planner(ARC, rel, desc, step_mm=STEP_MM)


@pytest.fixture(scope="module")
def floors(start, sections2_release):
    desc, _ = sections2_release
    return {v: floor_from_plan(start, ARC, desc, variant=v, step_mm=STEP_MM, step_g=STEP_G,
                               scales_g=() if v == "static" else SCALES_G, n_spread=8)
            for v in ORACLE_VARIANTS}


def test_history_floor_is_never_worse_than_the_plan_it_starts_from(start, floors,
                                                                   sections2_release):
    """With history (relax-insert), the floor's mean is at most what the start plan reaches,
    and its figures are the verifier's on its own schedule, step by step."""
    desc, _ = sections2_release
    floor, plan = floors["history"]
    reached = verify_sections_plan(start, ARC, desc, step_mm=STEP_MM, step_g=STEP_G,
                                   approach="relax-insert")
    assert floor.start_mean_rss_mm == pytest.approx(reached.summary()["reached_mean_rss_mm"])
    assert floor.mean_rss_mm <= floor.start_mean_rss_mm + 1e-12
    _assert_is_its_verification(floor, plan, desc)
    assert plan.summary()["reached_mean_rss_mm"] == pytest.approx(floor.mean_rss_mm, abs=1e-9)
    assert plan.planner == "oracle-history" and plan.info["start"] == "sections-history"


@pytest.mark.parametrize("variant", ["rest", "static"])
def test_rest_floor_is_at_most_the_start_plan_from_rest_at_every_step(floors, variant):
    """From rest, the start plan's command is among the re-run ones, so no step is worse;
    ``static`` (here its spread starts alone, no pattern rounds) finds better too."""
    floor, plan = floors[variant]
    assert plan.planner == f"oracle-{variant}" and floor.variant == variant
    out = np.isfinite(floor.rss_mm)
    assert out.sum() >= 4
    assert np.all(floor.rss_mm[out] <= floor.start_rss_mm[out] + 1e-12)
    assert floor.mean_rss_mm < floor.start_mean_rss_mm  # the search finds something better


def test_floor_schedule_keeps_the_limits_and_the_inactive_sections_at_rest(floors, start):
    for floor, plan in floors.values():
        assert floor.tensions_g.shape == (len(start.steps), 4)
        assert floor.tensions_g.min() >= 100.0 and floor.tensions_g.max() <= 6000.0
        for s, x in zip(plan.steps, floor.tensions_g, strict=True):
            assert s.tl_g + s.ts_g == tuple(x.tolist())
            for j in range(s.n_active, 2):
                assert s.tl_g[j] == s.ts_g[j] == REST_TL_G


def test_floor_refuses_an_unknown_variant_and_a_plan_of_another_path(start, sections2_release):
    desc, _ = sections2_release
    with pytest.raises(DataError, match="unknown oracle variant 'best'"):
        floor_from_plan(start, ARC, desc, variant="best", step_mm=STEP_MM)
    with pytest.raises(DataError, match="steps"):
        floor_from_plan(start, ARC, desc, step_mm=STEP_MM / 2)


def test_refined_history_floor_is_the_refined_verification_of_its_schedule(start,
                                                                            sections2_release):
    """With ``refine_g``, the floor's re-runs and carried state move the twin as the refined
    verifier does: its figures are that verification of its schedule, and the start plan's
    are the start plan's refined reached."""
    desc, _ = sections2_release
    floor, plan = floor_from_plan(start, ARC, desc, variant="history", step_mm=STEP_MM,
                                  step_g=STEP_G, scales_g=(), refine_g=12.5)
    reached = verify_sections_plan(start, ARC, desc, step_mm=STEP_MM, step_g=STEP_G,
                                   approach="relax-insert", refine_g=12.5)
    assert floor.start_mean_rss_mm == pytest.approx(reached.summary()["reached_mean_rss_mm"])
    _assert_is_its_verification(floor, plan, desc, refine_g=12.5)
    unrefined = verify_sections_plan(start, ARC, desc, step_mm=STEP_MM, step_g=STEP_G,
                                     approach="relax-insert", refine_g=None)
    assert unrefined.summary()["reached_mean_rss_mm"] != pytest.approx(
        floor.start_mean_rss_mm, abs=1e-6)  # the refinement is in effect


@pytest.fixture(scope="module")
def global_floor(start, sections2_release):
    desc, _ = sections2_release
    return floor_from_plan(start, ARC, desc, variant="global", step_mm=STEP_MM, step_g=STEP_G,
                           scales_g=SCALES_G, n_global=16)


def test_global_floor_is_never_worse_than_the_local_floor_and_is_its_verification(
        start, floors, global_floor, sections2_release):
    """``global`` is at most the ``history`` floor (computed inside, the same figure) and its
    figures are the verifier's (relax-insert) on its own schedule, step by step."""
    desc, _ = sections2_release
    floor, plan = global_floor
    local, _ = floors["history"]
    assert floor.variant == "global" and floor.n_global == 16
    assert floor.local_mean_rss_mm == pytest.approx(local.mean_rss_mm, abs=1e-12)
    assert floor.mean_rss_mm <= local.mean_rss_mm + 1e-12
    assert floor.n_ramps > local.n_ramps  # the Sobol rounds were run
    _assert_is_its_verification(floor, plan, desc)
    assert plan.summary()["reached_mean_rss_mm"] == pytest.approx(floor.mean_rss_mm, abs=1e-9)
    assert plan.planner == "oracle-global"
    for s, x in zip(plan.steps, floor.tensions_g, strict=True):
        assert s.tl_g + s.ts_g == tuple(x.tolist())


def test_global_floor_takes_extra_commands_and_refuses_bad_ones(start, global_floor,
                                                               sections2_release):
    """The commands of ``extra_g`` are scored and re-run at every step: given the global
    floor's own schedule (no Sobol points, no pattern rounds), the first step out starts from
    the same state and is at most that schedule's there."""
    desc, _ = sections2_release
    floor, _ = global_floor
    again, _ = floor_from_plan(start, ARC, desc, variant="global", step_mm=STEP_MM,
                               step_g=STEP_G, scales_g=(), n_global=0,
                               extra_g=floor.tensions_g[None])
    assert again.n_global == 0 and not again.fell_back
    k = int(np.flatnonzero(np.isfinite(floor.rss_mm))[0])
    assert again.rss_mm[k] <= floor.rss_mm[k] + 1e-9
    with pytest.raises(DataError, match=r"extra_g has shape \(3, 4\)"):
        floor_from_plan(start, ARC, desc, variant="global", step_mm=STEP_MM,
                        extra_g=np.zeros((3, 4)))
    with pytest.raises(DataError, match="n_global=-1"):
        floor_from_plan(start, ARC, desc, variant="global", step_mm=STEP_MM, n_global=-1)


def test_beam_floor_is_the_verification_of_its_schedule_and_refuses_a_beam_from_rest(
        start, sections2_release):
    """With a beam of 2 the chosen schedule is still exactly what the verifier reaches with
    it (relax-insert); a beam means nothing without history and is refused there."""
    desc, _ = sections2_release
    floor, plan = floor_from_plan(start, ARC, desc, variant="history", step_mm=STEP_MM,
                                  step_g=STEP_G, scales_g=SCALES_G, beam=2)
    assert floor.beam == 2 and floor.mean_rss_mm <= floor.start_mean_rss_mm + 1e-12
    _assert_is_its_verification(floor, plan, desc)
    for bad in ({"variant": "rest", "beam": 2}, {"variant": "history", "beam": 0},
                {"variant": "global", "beam": 9}):
        with pytest.raises(DataError, match="beam="):
            floor_from_plan(start, ARC, desc, step_mm=STEP_MM, **bad)
