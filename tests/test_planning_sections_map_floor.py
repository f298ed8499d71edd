import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.planning.paths import arc_path
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps
from bendmap.planning.sections_map_floor import map_floor_from_path, rss_on_map

STEP_MM = 17.5
ARC = arc_path(70, 90)
MIRRORED = arc_path(70, -90)  # the same arc bending the other way


@pytest.fixture(scope="module")
def floors(sections2_release):
    desc, rel = sections2_release
    return {(n, both): map_floor_from_path(rel, ARC, desc, n_samples=n, n_refine=8,
                                           both_sides=both, step_mm=STEP_MM)
            for n in (64, 512) for both in (False, True)}


def test_floor_is_its_tensions_map_score_and_never_above_its_best_sample(floors,
                                                                        sections2_release):
    desc, rel = sections2_release
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    for f in floors.values():
        out = np.isfinite(f.rss_mm)
        assert out.sum() >= 4
        assert np.all(f.rss_mm[out] <= f.sample_rss_mm[out] + 1e-12)
        assert np.any(f.rss_mm[out] < f.sample_rss_mm[out] - 1e-3)  # the refinement gains
        for k in np.flatnonzero(out):
            want = rss_on_map(rel, steps[k], f.tensions_g[k][None], desc)[0]
            assert f.rss_mm[k] == pytest.approx(want, abs=1e-12)
        assert f.mean_rss_mm == pytest.approx(np.mean(f.rss_mm[out]))


def test_floor_keeps_each_box_and_the_inactive_sections_at_rest(floors, sections2_release):
    desc, _ = sections2_release
    steps = sections_insertion_steps(ARC, desc, step_mm=STEP_MM)
    lv_hi = np.array([s.tl_levels_g[-1] for s in desc.sections])
    for (_, both), f in floors.items():
        x = f.tensions_g
        assert x.min() >= 100.0 - 1e-9 and x.max() <= 6000.0 + 1e-9
        small = np.minimum(x[:, :2], x[:, 2:])
        assert np.all(small <= lv_hi + 1e-9)  # the smaller tension in the calibrated levels
        if not both:
            assert np.all(x[:, :2] <= lv_hi + 1e-9)  # the planners' box: T_l in the levels
        for st, row in zip(steps, x, strict=True):
            assert np.all(row[st.n_active:2] == REST_TL_G)
            assert np.all(row[2 + st.n_active:] == REST_TL_G)


def test_best_sample_never_rises_with_the_sample_count(sections2_release):
    """The samples of one seed are nested: the raw best of 512 is at most that of 64."""
    desc, rel = sections2_release
    few, many = (map_floor_from_path(rel, ARC, desc, n_samples=n, n_refine=0, step_mm=STEP_MM)
                 for n in (64, 512))
    out = np.isfinite(few.rss_mm)
    assert np.all(many.sample_rss_mm[out] <= few.sample_rss_mm[out] + 1e-12)
    assert np.any(many.sample_rss_mm[out] < few.sample_rss_mm[out] - 1e-3)
    assert np.array_equal(few.rss_mm[out], few.sample_rss_mm[out])  # nothing refined


def test_both_sides_follows_a_path_bending_the_other_way(sections2_release):
    """On the mirrored arc the planners' box bends negative only up to the highest calibrated
    T_l; with both sides the larger tension may be T_l up to 6 kg and the floor is lower."""
    desc, rel = sections2_release
    one, both = (map_floor_from_path(rel, MIRRORED, desc, n_samples=256, n_refine=8,
                                     both_sides=b, step_mm=STEP_MM) for b in (False, True))
    assert both.mean_rss_mm < one.mean_rss_mm
    lv_hi = np.array([s.tl_levels_g[-1] for s in desc.sections])
    assert np.any(both.tensions_g[:, :2] > lv_hi)  # used a T_l the planners' box refuses


def test_floor_refuses_bad_sample_counts_and_a_map_without_releasing_branches(
        sections2, sections2_release):
    desc, rel = sections2_release
    with pytest.raises(DataError, match="n_samples=100 must be a power of two"):
        map_floor_from_path(rel, ARC, desc, n_samples=100)
    with pytest.raises(DataError, match="n_refine=-1"):
        map_floor_from_path(rel, ARC, desc, n_refine=-1)
    with pytest.raises(DataError, match="SectionsRelease"):
        map_floor_from_path(sections2[1], ARC, desc)
