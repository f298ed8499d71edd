import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.planning.paths import arc_path
from bendmap.planning.sections_history import (
    HISTORY_APPROACHES,
    predicted_theta_from_plan,
    predicted_theta_from_schedule,
    sections_history_planner,
)
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps
from bendmap.planning.sections_registry import needs_release, plan_sections

STEP_MM = 8.75
ARC = arc_path(70, 90)


@pytest.fixture(scope="module")
def plans(sections2_release):
    desc, rel = sections2_release
    return {a: sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, approach=a)
            for a in HISTORY_APPROACHES}


def test_history_plan_predicts_its_own_schedule(plans, sections2_release):
    """The plan's angles are the history-aware prediction of its direct schedule."""
    desc, rel = sections2_release
    plan = plans["direct"]
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    x = np.array([s.tl_g + s.ts_g for s in plan.steps])
    pred = predicted_theta_from_schedule(rel, steps, x)
    assert np.nan_to_num(pred) == pytest.approx(np.array([s.theta_deg for s in plan.steps]),
                                                abs=1e-9)
    assert plan.info["approach"] == "direct" and plans["relax"].info["approach"] == "relax"
    assert sections_history_planner.__kwdefaults__["approach"] == "relax-insert"
    for s in plan.steps:
        assert max(s.tl_g + s.ts_g) <= 6000.0 and min(s.tl_g + s.ts_g) >= 100.0
        for j in range(s.n_active, len(s.tl_g)):
            assert s.tl_g[j] == s.ts_g[j] == REST_TL_G


@pytest.mark.parametrize("approach", HISTORY_APPROACHES)
def test_history_plan_is_the_prediction_of_its_schedule_with_its_approach(plans, approach,
                                                                          sections2_release):
    """Every approach: the plan's angles are what the history-aware forward predicts for its
    whole schedule executed that way (relaxing at the new depth or the previous one, or not
    at all), and relaxing or not predicts different angles."""
    desc, rel = sections2_release
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    plan = plans[approach]
    x = np.array([s.tl_g + s.ts_g for s in plan.steps])
    pred = predicted_theta_from_plan(rel, steps, x, approach)
    assert pred == pytest.approx(np.array([s.theta_deg for s in plan.steps]), abs=1e-9)
    other = "relax-insert" if approach == "direct" else "direct"
    assert np.abs(predicted_theta_from_plan(rel, steps, x, other) - pred).max() > 0.1


def test_history_plan_reaches_closer_on_the_twin_than_the_map_only_plan(sections2_release):
    """On the twin, with the approach it planned for, the history-aware plan reaches closer to
    the path than sections-ftl with its best approach (relax)."""
    desc, rel = sections2_release
    hist = plan_sections("sections-history", ARC, rel, desc, step_mm=STEP_MM)
    ftl = plan_sections("sections-ftl", ARC, rel.smap, desc, step_mm=STEP_MM, approach="relax")
    h, f = hist.summary(), ftl.summary()
    assert h["reached_mean_rss_mm"] < f["reached_mean_rss_mm"]
    assert h["bound_mean_rss_mm"] <= h["mean_rss_mm"] + 1e-9


def test_history_planner_needs_release_branches_and_a_known_approach(sections2_release):
    desc, rel = sections2_release
    assert needs_release("sections-history") and not needs_release("sections-ftl")
    with pytest.raises(DataError, match="needs releasing branches"):
        sections_history_planner(ARC, rel.smap, desc, step_mm=STEP_MM)
    with pytest.raises(DataError, match="unknown approach 'auto' for sections-history; valid: "
                                        "direct, relax, relax-insert"):
        sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, approach="auto")


def test_release_cache_fits_once_into_one_map_file(sections2_release, tmp_path, monkeypatch):
    from bendmap.planning import sections_registry as reg
    from bendmap.statics.io_sections import load_sections_release, save_sections_map

    desc, rel = sections2_release
    calls = []

    def fake_fit(d, smap=None):
        calls.append(smap)
        return rel

    monkeypatch.setattr(reg, "_fit_from_twin", fake_fit)
    assert reg.cached_sections_map(desc, tmp_path).mu == rel.smap.mu  # first call: fits both
    first = reg.cached_sections_release(desc, tmp_path)
    second = reg.cached_sections_release(desc, tmp_path)
    assert len(calls) == 1 and calls[0] is None
    (cache,) = tmp_path.iterdir()  # one file: the v2 map with its releasing branches
    assert cache.name.startswith("sections-map-")
    assert len(load_sections_release(cache).branches) == len(rel.branches)
    assert [b.rest_deg.tolist() for b in second.branches] == [b.rest_deg.tolist()
                                                               for b in first.branches]
    save_sections_map(rel.smap, cache)  # a cached map without branches (an older bendmap)
    reg.cached_sections_release(desc, tmp_path)  # the map is read, only the branches refitted
    assert len(calls) == 2 and calls[1] is not None
    assert len(load_sections_release(cache).branches) == len(rel.branches)


def test_map_cache_is_refitted_when_the_twin_is_recalibrated(sections2_release, tmp_path,
                                                             monkeypatch):
    """A cache filled by the old twin must not be served once the shipped twin parameters
    change (the key holds them, not only the robot and the bendmap version)."""
    from bendmap.planning import sections_registry as reg
    from bendmap.twin import params as twin_params

    desc, rel = sections2_release
    calls = []
    monkeypatch.setattr(reg, "_fit_from_twin", lambda d, smap=None: calls.append(d) or rel)
    old = twin_params.shipped_twin_params()
    monkeypatch.setattr(twin_params, "shipped_twin_params",
                        lambda: old.with_values(kinetic_ratio=0.52, breakaway_ratio=1.0))
    reg.cached_sections_release(desc, tmp_path)  # the old twin fills the cache
    reg.cached_sections_release(desc, tmp_path)
    assert len(calls) == 1
    monkeypatch.setattr(twin_params, "shipped_twin_params", lambda: old)  # re-calibrated
    reg.cached_sections_release(desc, tmp_path)
    assert len(calls) == 2  # refitted, not served from the old twin's file
    assert len(list(tmp_path.iterdir())) == 2


def test_the_calibration_wrap_is_set_on_a_copy_of_the_cached_fit(sections2_release):
    """The wrap is a setting of the forward, not of the fit: the same cached map serves both,
    and the history planner plans on the map it is given (its angles are that map's
    prediction of its schedule)."""
    from bendmap.planning.sections_registry import with_calibration_wrap

    desc, rel = sections2_release
    on = with_calibration_wrap(rel, True)
    assert on.smap.calibration_wrap and not rel.smap.calibration_wrap
    assert on.branches is rel.branches and with_calibration_wrap(on, True) is on
    assert with_calibration_wrap(rel.smap, True).calibration_wrap
    assert with_calibration_wrap(rel.smap, False) is rel.smap
    with pytest.raises(DataError, match="with_calibration_wrap takes a sections map, got dict"):
        with_calibration_wrap({}, True)
    plan = sections_history_planner(ARC, on, desc, step_mm=STEP_MM)
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    x = np.array([s.tl_g + s.ts_g for s in plan.steps])
    pred = predicted_theta_from_plan(on, steps, x, "relax-insert")
    assert pred == pytest.approx(np.array([s.theta_deg for s in plan.steps]), abs=1e-9)
    off = predicted_theta_from_plan(rel, steps, x, "relax-insert")
    assert np.abs(off - pred).max() > 0.5  # the joints leaving the channel slip earlier


def test_onset_shift_scores_the_deep_steps_on_shifted_maps_and_reports_the_nominal(
        sections2_release):
    desc, rel = sections2_release
    base = sections_history_planner(ARC, rel, desc, step_mm=STEP_MM)
    plan = sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, onset_shift=0.05,
                                    shift_from_sections=1)
    assert plan.info["onset_shift"] == 0.05 and "onset_shift" not in base.info
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    x = np.array([s.tl_g + s.ts_g for s in plan.steps])
    pred = predicted_theta_from_plan(rel, steps, x, "relax-insert")
    assert pred == pytest.approx(np.array([s.theta_deg for s in plan.steps]), abs=1e-9)
    assert np.abs(x - np.array([s.tl_g + s.ts_g for s in base.steps])).max() > 1.0
    same = sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, onset_shift=0.05,
                                    shift_from_sections=3)  # two sections: no deep step
    assert [s.ts_g for s in same.steps] == [s.ts_g for s in base.steps]
    with pytest.raises(DataError, match="onset_shift=-0.1 is outside 0..0.5"):
        sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, onset_shift=-0.1)
    early = sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, onset_shift=0.05,
                                     shift_from_sections=1, shift_sides="earlier")
    assert early.info["shift_sides"] == "earlier" and plan.info["shift_sides"] == "both"
    assert np.abs(np.array([s.tl_g + s.ts_g for s in early.steps]) - x).max() > 1.0
    with pytest.raises(DataError, match="unknown shift_sides 'later'; valid: both, earlier"):
        sections_history_planner(ARC, rel, desc, step_mm=STEP_MM, onset_shift=0.05,
                                 shift_sides="later")


def test_the_default_cache_folder_follows_bendmap_cache_then_xdg(monkeypatch, tmp_path):
    from pathlib import Path

    from bendmap.planning.sections_registry import default_cache_folder

    monkeypatch.setenv("BENDMAP_CACHE", str(tmp_path / "b"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert default_cache_folder() == tmp_path / "b" / "bendmap"
    monkeypatch.delenv("BENDMAP_CACHE")
    assert default_cache_folder() == tmp_path / "x" / "bendmap"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert default_cache_folder() == Path.home() / ".cache" / "bendmap"
