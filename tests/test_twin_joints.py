"""The twin's joints as flat parameter arrays (``bendmap.twin.joints``)."""

import numpy as np
import pytest

from bendmap.naming import N_PER_G
from bendmap.twin.joints import joint_set_from_params, positions_of_chain
from bendmap.twin.params import POSITIONS, shipped_twin_params

P = shipped_twin_params()


def test_each_chain_size_takes_its_joint_positions_distal_first():
    assert positions_of_chain(1) == ["unit"]
    assert positions_of_chain(2) == ["distal_2", "proximal_2"]
    assert positions_of_chain(4) == ["distal_3", "middle_3", "middle_3", "proximal_3"]


def test_chains_are_flattened_chain_by_chain_with_their_depths_and_scales():
    js = joint_set_from_params(P, [1, 3])
    assert len(js) == 4
    assert js.depth.tolist() == [0.0, 2.0, 1.0, 0.0]  # units between the joint and the proximal end
    idx = [POSITIONS.index(n) for n in ("unit", "distal_3", "middle_3", "proximal_3")]
    fs = np.asarray(P.friction_scale)[idx]
    np.testing.assert_allclose(js.fric_mm, P.mu_static * P.friction_radius_mm * fs)
    np.testing.assert_allclose(js.rod_k, P.rod_k_nmm_per_deg * np.asarray(P.rod_scale)[idx])
    assert js.seat_n == pytest.approx(P.seat_g * N_PER_G)
    assert js.max_deg == P.max_bend_deg and js.breakaway == P.breakaway_ratio


def test_scatter_multipliers_scale_their_joints_only():
    base = joint_set_from_params(P, [2])
    js = joint_set_from_params(P, [2], friction_mult=np.array([2.0, 1.0]),
                               rod_mult=np.array([1.0, 0.5]), clearance_mult=np.array([1.0, 3.0]))
    np.testing.assert_allclose(js.fric_mm, base.fric_mm * [2.0, 1.0])
    np.testing.assert_allclose(js.preload_nmm, base.preload_nmm * [2.0, 1.0])
    np.testing.assert_allclose(js.rod_k, base.rod_k * [1.0, 0.5])
    np.testing.assert_allclose(js.wedge_k, base.wedge_k * [1.0, 0.5])
    np.testing.assert_allclose(js.clear_deg, base.clear_deg * [1.0, 3.0])


def test_the_arrays_are_read_only_and_scalars_broadcast():
    js = joint_set_from_params(P.with_values(seat_ratio=0.0), [3])
    assert js.seat_ratio.shape == (3,) and not js.seating
    with pytest.raises(ValueError, match="read-only"):
        js.fric_mm[0] = 0.0
