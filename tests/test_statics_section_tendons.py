"""The tendons' stuck tensions along a ramp (bendmap.statics.section_tendons), on the
two-section map of noise-free twin sweeps (conftest)."""

from __future__ import annotations

import numpy as np
import pytest

from bendmap.statics.section_chain import ramp_directions, theta_from_chain
from bendmap.statics.section_commander import SectionsState, command_from_state
from bendmap.statics.section_release import theta_after_ramp
from bendmap.statics.section_tendons import (
    TendonRamp,
    band_from_entry,
    haul_from_dtheta,
    ramp_with_tendons,
)

TL_G = 400.0


def test_band_edges_for_a_moving_tendon_and_the_clip_for_one_at_rest():
    act = np.array([[100.0, 100.0, 100.0, 100.0]])
    prev = np.array([[50.0, 50.0, 103.0, np.nan]])
    h = np.array([[1.0, -1.0, 0.0, 0.0]])
    w = np.array([0.2])
    e = np.exp(0.15 * 0.2)
    got = band_from_entry(act, prev, h, 0.15, w)
    np.testing.assert_allclose(got, [[100 / e, 100 * e, 103.0, 100.0]])
    got = band_from_entry(act, np.array([[0.0, 0.0, 0.0, 500.0]]), np.zeros((1, 4)), 0.15, w)
    np.testing.assert_allclose(got, [[100 / e] * 3 + [100 * e]])  # clipped to the edges


def test_a_tendon_moves_with_its_paths_bend():
    starts = np.array([0, 2])
    dtheta = np.array([[1.0, 0.0, -0.5, 0.0], [0.0, 0.0, 0.0, 0.0], [-2.0, 0.0, 0.5, 0.0]])
    # pair 1's path: both sections; pair 2's: the proximal one
    np.testing.assert_array_equal(haul_from_dtheta(starts, dtheta),
                                  [[1.0, -1.0], [0.0, 0.0], [-1.0, 1.0]])


@pytest.fixture(scope="module")
def bent(sections2_release):
    """A ramp from rest to a positive bend of both sections at T_l = 400 g."""
    _, rel = sections2_release
    tl, ts = np.full((1, 2), TL_G), np.array([[1000.0, 800.0]])
    return rel, tl, ts, ramp_with_tendons(rel, tl[0], tl[0], np.zeros(6), tl, ts, 8)


def test_from_rest_the_ramp_ends_on_the_composed_forward(bent):
    rel, tl, ts, r = bent
    assert isinstance(r, TendonRamp) and r.theta_deg.shape == (8, 1, 6)
    np.testing.assert_allclose(r.theta_deg[-1], theta_from_chain(rel.smap.chain, tl, ts),
                               atol=1e-9)
    np.testing.assert_allclose(r.theta_deg[-1], theta_after_ramp(rel, tl[0], tl[0],
                                                                 np.zeros(6), tl, ts, 8),
                               atol=1e-9)
    np.testing.assert_array_equal(r.haul[-1], [[1.0, 1.0]])  # both hauled in at the end
    w = np.deg2rad(np.abs(r.theta_deg[-1, 0, 3:]).sum())
    # hauled in: s1's T_s on its lower capstan edge at s1's entry (s2's wrap proximal of
    # it), its T_l on the upper; at s2's entry (the base) both at their actuators
    np.testing.assert_allclose(r.entry_ts_g[-1, 0, 0, 0], ts[0, 0] * np.exp(-rel.smap.mu * w))
    np.testing.assert_allclose(r.entry_tl_g[-1, 0, 0, 0], TL_G * np.exp(rel.smap.mu * w))
    np.testing.assert_allclose(r.entry_ts_g[-1, 0, :, 1], ts[0])
    assert np.isnan(r.entry_ts_g[-1, 0, 1, 0])  # pair 2 does not cross s1


@pytest.mark.parametrize("drop_g", [5.0, 120.0])
def test_a_falling_tendon_whose_path_is_held_keeps_its_tension_inside_the_band(bent, drop_g):
    rel, tl, ts, r = bent
    mu = rel.smap.mu
    ts2 = ts - np.array([[drop_g, 0.0]])  # s1's actuator falls a little: every joint holds
    r2 = ramp_with_tendons(rel, tl[0], ts[0], r.theta_deg[-1], tl, ts2, 4,
                           r.entry_ts_g[-1], r.entry_tl_g[-1], r.haul[-1])
    np.testing.assert_allclose(r2.theta_deg[:, 0], np.repeat(r.theta_deg[-1], 4, 0),
                               atol=1e-12)  # held by friction (the releasing band)
    np.testing.assert_array_equal(r2.haul[:, 0, 0], 0.0)  # so s1's tendons are at rest
    e = np.exp(mu * np.deg2rad(np.abs(r.theta_deg[-1, 0, 3:]).sum()))
    prev = r.entry_ts_g[-1, 0, 0, 0]
    for k in range(4):  # T_k = clip(T_k-1, T_act,k / e, T_act,k e): the formula, step by step
        act = ts[0, 0] - drop_g * (k + 1) / 4
        prev = min(max(prev, act / e), act * e)
        np.testing.assert_allclose(r2.entry_ts_g[k, 0, 0, 0], prev, rtol=1e-12)
    act_end = ts2[0, 0]
    # the old rule (every pair on the edge of its ramp direction) takes it hauled in
    assert ramp_directions(rel.smap.chain, tl, ts2)[0, 0] == 1.0
    old = act_end / e  # its lower edge
    assert prev > old + 0.5 * drop_g / e
    if drop_g > act_end * (e * e - 1):  # a drop past the band's width ends on its upper edge
        np.testing.assert_allclose(prev, act_end * e)
    else:  # a small drop: the tendon keeps the tension it had
        np.testing.assert_allclose(prev, r.entry_ts_g[-1, 0, 0, 0])


def test_the_commander_with_stuck_tendons_lands_from_rest(sections2_release):
    _, rel = sections2_release
    rest = SectionsState.relaxed(rel, TL_G)
    cmd = command_from_state(rel, rest, [30.0, 25.0], TL_G, stuck_tendons=True)
    np.testing.assert_allclose(cmd.section_bend_deg, [30.0, 25.0], atol=0.25)
    old = command_from_state(rel, rest, [30.0, 25.0], TL_G)
    np.testing.assert_allclose(cmd.ts_g, old.ts_g, rtol=0.02)  # from rest: the same branch
