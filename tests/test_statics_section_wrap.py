"""The calibration-wrap correction of the composed map (``statics.section_wrap``)."""

import dataclasses

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.statics.section_release import SectionsRelease
from bendmap.statics.section_wrap import calibration_wrap_rad, pair_at_calibration_wrap
from bendmap.statics.sections import SectionsMap
from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state
from bendmap.twin.noise import NOISE_FREE
from bendmap.twin.propagation import PropagationParams


def _wrapped(rel):
    return SectionsRelease(dataclasses.replace(rel.smap, calibration_wrap=True), rel.branches)


def test_a_section_bent_as_in_its_calibration_is_unchanged(sections2):
    _, smap = sections2
    one = SectionsMap(smap.section_maps[:1], smap.arm_mm[:1], smap.mu)
    on = dataclasses.replace(one, calibration_wrap=True)
    tl = np.repeat([[200.0], [500.0], [900.0]], 60, axis=0)
    ts = np.tile(np.linspace(100.0, 2500.0, 60), 3)[:, None]
    a, b = one.forward(tl, ts).theta_deg, on.forward(tl, ts).theta_deg
    assert np.abs(a).max() > 15.0  # the sweep reaches the stop and bends both ways
    assert (a < -5.0).any()
    np.testing.assert_allclose(b, a, atol=1e-6)


def test_a_joint_whose_section_is_in_the_channel_slips_where_the_twin_does(sections2_release):
    desc, rel = sections2_release
    on = _wrapped(rel)
    ts = np.arange(300.0, 1000.0, 5.0)
    tl = np.full((len(ts), 2), 300.0)
    x = np.column_stack([ts, np.full(len(ts), 300.0)])
    old, new = rel.forward_free(tl, x, 1)[:, 0], on.forward_free(tl, x, 1)[:, 0]
    assert (new >= old - 1e-9).all()
    onset_old, onset_new = ts[np.argmax(old > 0.5)], ts[np.argmax(new > 0.5)]
    assert onset_new < onset_old
    # the twin, s1's middle and proximal joints (and s2) held straight, ramped from rest
    joints = joints_from_description(desc, propagation=PropagationParams(mu=0.15, mu_sd=0.0),
                                     noise=NOISE_FREE)
    clamp = (np.arange(6) > 0)[None]
    state = relaxed_state(joints, np.full((1, 2, 2), 300.0), clamp)
    onset_twin = np.nan
    for t in ts:
        state = move_sections(joints, state, np.array([[[300.0, t], [300.0, 300.0]]]),
                              step_g=5.0, clamp=clamp)
        if state.theta_deg[0, 0] > 0.5:
            onset_twin = t
            break
    assert abs(onset_new - onset_twin) < abs(onset_old - onset_twin)
    # a whole section out bends as in its calibration: nothing changes
    np.testing.assert_allclose(on.forward_free(tl, x, 3), rel.forward_free(tl, x, 3), atol=1e-6)


def test_the_pair_moves_by_the_wrap_difference(sections2):
    _, smap = sections2
    units = smap.chain.units[0]
    ts, tl, w = np.array([900.0, 300.0]), np.array([300.0, 900.0]), np.array([0.0, 0.0])
    same = pair_at_calibration_wrap((), smap.mu, ts, tl, w)
    assert same[0] is ts and same[1] is tl
    s2, l2 = pair_at_calibration_wrap(units[1:], smap.mu, ts, tl, w)
    w_cal = calibration_wrap_rad(units[1:], np.minimum(l2, s2), np.maximum(l2, s2))
    assert (w_cal > 0).all()  # the calibration had the proximal units bent
    assert s2[0] > ts[0] and l2[0] < tl[0]  # the larger tendon gains, the side is kept
    assert l2[1] > tl[1] and s2[1] < ts[1]
    np.testing.assert_allclose(s2[0] * l2[0], ts[0] * tl[0], rtol=1e-12)


def test_the_inverse_refuses_a_map_with_the_correction(sections2):
    _, smap = sections2
    on = dataclasses.replace(smap, calibration_wrap=True)
    assert "calibration_wrap=True" in repr(on)
    with pytest.raises(DataError, match="^sections inverse: .*calibration_wrap=False"):
        on.ts_from_section_bend([10.0, 5.0], [300.0, 300.0])
    with pytest.raises(DataError, match="calibration"):
        on.ts_from_section_bends([[10.0, 5.0]], [300.0, 300.0])
