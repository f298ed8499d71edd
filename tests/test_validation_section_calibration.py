"""The multi-section validation's calibration sweeps (``bendmap.validation.section_calibration``)."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.robot import default_robot
from bendmap.validation.section_calibration import calibration_sweeps


def test_calibration_sweeps_hold_several_sweeps_per_level():
    """``n_sweeps`` runs at consecutive seeds in one table, the sweep ids kept apart."""
    desc = default_robot(1)
    one, nxt = calibration_sweeps(desc, seed=5), calibration_sweeps(desc, seed=6)
    two = calibration_sweeps(desc, seed=5, n_sweeps=2)
    n = len(one)
    assert len(two) == n + len(nxt)
    assert np.array_equal(two.theta_deg[:n], one.theta_deg)
    assert np.array_equal(two.theta_deg[n:], nxt.theta_deg)
    ids_one, ids_two = np.unique(one.sweep_id), np.unique(two.sweep_id)
    assert len(ids_two) == len(ids_one) + len(np.unique(nxt.sweep_id))
    assert two.sweep_id[n:].min() > two.sweep_id[:n].max()
    for tl in np.unique(one.tl_g[one.experiment == "section"]):
        rows = (two.tl_g == tl) & (two.experiment == "section")
        assert len(np.unique(two.sweep_id[rows])) == 2 * len(np.unique(one.sweep_id[
            (one.tl_g == tl) & (one.experiment == "section")]))
    with pytest.raises(DataError, match=r"n_sweeps=0: sweeps per level must be an integer in "
                                        r"1\.\.20"):
        calibration_sweeps(desc, n_sweeps=0)


def test_calibration_sweeps_pass_their_refinement_to_the_sweeps():
    """``refine_g`` reaches the sweep generator; the default (``CALIBRATION_REFINE_G``, None)
    is the generator's plain increments."""
    from bendmap.robot import RobotDescription, Section
    from bendmap.twin.section_sweeps import section_sweeps_from_twin
    from bendmap.validation.section_calibration import CALIBRATION_REFINE_G

    desc = RobotDescription((Section(2, tl_levels_g=(100.0, 300.0)),))  # small: 2 sweeps
    refined = calibration_sweeps(desc, seed=5, refine_g=1.0)
    assert np.array_equal(refined.theta_deg,
                          section_sweeps_from_twin(desc, seed=5, refine_g=1.0).theta_deg)
    plain = calibration_sweeps(desc, seed=5)
    assert CALIBRATION_REFINE_G is None
    assert np.array_equal(plain.theta_deg, section_sweeps_from_twin(desc, seed=5).theta_deg)
    assert len(refined) != len(plain) or not np.array_equal(refined.theta_deg, plain.theta_deg)


def test_the_calibration_cache_keeps_refined_and_plain_maps_apart():
    """``refine_g`` is part of the cache key: asked after the plain map of the same robot and
    seed, the refined map is the fit of the refined sweeps (not the plain map served again)."""
    from bendmap.robot import RobotDescription, Section
    from bendmap.statics.sections import sections_map_from_sweeps
    from bendmap.validation.section_calibration import (
        calibrated_sections_map,
        calibrated_sections_release,
    )

    desc = RobotDescription((Section(2, tl_levels_g=(100.0, 300.0)),))
    plain = calibrated_sections_map(desc, seed=5)
    refined = calibrated_sections_map(desc, seed=5, refine_g=1.0)
    assert refined is not plain
    assert calibrated_sections_map(desc, seed=5, refine_g=1.0) is refined
    assert calibrated_sections_release(desc, seed=5, refine_g=1.0).smap is refined
    want = sections_map_from_sweeps(calibration_sweeps(desc, seed=5, refine_g=1.0),
                                    desc.hole_radius_mm)
    ts = [m.ts_from_section_bend([15.0], [200.0])[0] for m in (plain, refined, want)]
    assert ts[1] == ts[2] and ts[0] != ts[1]
