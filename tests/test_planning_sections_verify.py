import numpy as np
import pytest

import bendmap.twin.multisection as multisection
from bendmap.errors import DataError
from bendmap.planning.paths import arc_path
from bendmap.planning.sections_history import sections_history_planner
from bendmap.planning.sections_verify import twin_joints, verify_sections_plan

ARC = arc_path(70, 90)
STEP_MM = 17.5  # six steps of the 2-section fixture


@pytest.fixture(scope="module")
def plan(sections2_release):
    desc, rel = sections2_release
    return sections_history_planner(ARC, rel, desc, step_mm=STEP_MM)


def _reached(plan, desc, **options):
    v = verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, approach="relax-insert", **options)
    return v.summary()["reached_mean_rss_mm"]


def test_twin_joints_copies_share_the_verification_twins_tendon_friction(sections2_release):
    """A batch of the verification twin is that twin repeated (one friction draw), and a
    different seed draws another twin."""
    desc, _ = sections2_release
    one = twin_joints(desc, seed=3)
    many = twin_joints(desc, seed=3, batch=5)
    assert many.batch == 5 and many.mu.shape[0] == 5
    assert np.array_equal(many.mu, np.repeat(one.mu, 5, axis=0))
    assert not np.array_equal(twin_joints(desc, seed=4).mu, one.mu)
    for a, b in zip(one.jsets, many.jsets, strict=True):
        assert np.array_equal(np.tile(a.fric_mm, 5), b.fric_mm)
        assert np.array_equal(np.tile(a.rod_k, 5), b.rod_k)


def test_refined_verification_converges_to_uniformly_fine_increments(plan, sections2_release):
    """10 g increments refined to 1 g where a joint slips reach what uniform 1 g increments
    reach (to 0.1 mm of mean rss), where the unrefined 10 g are more than 0.3 mm off."""
    desc, _ = sections2_release
    fine = _reached(plan, desc, step_g=1.0, refine_g=None)
    refined = _reached(plan, desc, step_g=10.0, refine_g=1.0)
    coarse = _reached(plan, desc, step_g=10.0, refine_g=None)
    assert refined == pytest.approx(fine, abs=0.1)
    assert abs(coarse - fine) > 0.3


def test_refine_off_moves_the_twin_in_plain_increments(plan, sections2_release, monkeypatch):
    """``refine_g=None`` hands every move to the twin unrefined (the stepping of the figures
    before refinement); a ``refine_g`` reaches every move and changes what is reached."""
    desc, _ = sections2_release
    seen: list[object] = []
    depth = [0]
    plain = multisection.move_sections

    def spy(*args, **kwargs):  # records the verifier's calls, not the twin's own sub-moves
        if not depth[0]:
            seen.append(kwargs.get("refine_g"))
        depth[0] += 1
        try:
            return plain(*args, **kwargs)
        finally:
            depth[0] -= 1

    monkeypatch.setattr(multisection, "move_sections", spy)
    off = verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, approach="relax-insert",
                               step_g=25.0, refine_g=None)
    assert seen and all(r is None for r in seen)
    seen.clear()
    on = verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, approach="relax-insert",
                              step_g=25.0, refine_g=5.0)
    assert seen and all(r == 5.0 for r in seen)
    th_off = np.array([s.reached.theta_deg for s in off.steps])
    th_on = np.array([s.reached.theta_deg for s in on.steps])
    assert np.abs(th_off - th_on).max() > 0.1  # the refinement changes what the twin reaches


def test_a_bad_refine_is_refused(plan, sections2_release):
    desc, _ = sections2_release
    with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 10\] g"):
        verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, refine_g=0.0)


def test_located_verification_converges_to_uniformly_fine_increments(plan, sections2_release):
    """10 g increments with each slip located to 1 g reach what uniform 1 g increments reach
    to 0.2 mm of mean rss (the unrefined 10 g: more than 0.3 mm off) and every step's angles
    to 0.5 deg (located and uniform 1 g are each up to 0.22 / 0.41 deg from uniform 1/16 g);
    ``locate_g=None`` is the plain stepping, bit for bit."""
    desc, _ = sections2_release

    def run(**options):
        v = verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, approach="relax-insert",
                                 **options)
        return v.summary()["reached_mean_rss_mm"], np.array([s.reached.theta_deg
                                                             for s in v.steps])

    fine, th_fine = run(step_g=1.0)
    located, th_located = run(step_g=10.0, locate_g=1.0)
    coarse, th_coarse = run(step_g=10.0)
    assert located == pytest.approx(fine, abs=0.2)
    assert abs(coarse - fine) > 0.3
    np.testing.assert_allclose(th_located, th_fine, atol=0.5)
    assert np.array_equal(run(step_g=10.0, locate_g=None)[1], th_coarse)


def test_a_bad_locate_is_refused(plan, sections2_release):
    desc, _ = sections2_release
    with pytest.raises(DataError, match=r"locate_g must be in \(0, step_g = 10\] g"):
        verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, locate_g=0.0)
    with pytest.raises(DataError, match=r"locate_g=1 and refine_g=1 were both given"):
        verify_sections_plan(plan, ARC, desc, step_mm=STEP_MM, locate_g=1.0, refine_g=1.0)
