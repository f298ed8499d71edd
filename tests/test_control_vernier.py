import numpy as np
import pytest

from bendmap.control.particles import ParticleChain
from bendmap.control.settings import ControlSettings
from bendmap.control.vernier import (
    best_path,
    candidate_paths,
    feed_forward_candidates,
    scored_feed_forward,
)
from bendmap.errors import DataError
from bendmap.sweeps.table import TENSION_RANGE_G


def test_candidates_end_at_the_targets_t_l_inside_the_limits():
    paths = candidate_paths(400.0, 1200.0, 1300.0)
    lo, hi = TENSION_RANGE_G
    assert any(len(p) == 2 for p in paths) and any(len(p) == 1 for p in paths)
    for p in paths:
        assert p[-1][0] == 400.0
        assert all(lo <= tl <= hi and tl <= ts <= 1300.0 for tl, ts in p)
    assert all(len(p) == 1 for p in candidate_paths(400.0, 1200.0, 1300.0, detours=False))


def test_best_path_lands_the_particles_on_the_target_or_gives_none():
    """A detour where it is more likely to hit than any single T_s.

    On the break-loose twin the treads at T_l = 150 g are 0.13-0.36 deg, and every target
    0.3-1.2 deg above a stuck joint is hit as often by one T_s as by any detour (measured);
    at 400 g (T_s 1000 g, a target 1.2 deg up) the best path is a detour via T_l 750 g, hit
    for 0.33 of the broad prior against 0.25 for the best single T_s.
    """
    pc = ParticleChain(1, n_particles=40, seed=0)
    pc.reset(400.0)
    pc.advance(400.0, 1000.0)
    now = float(pc.theta_deg @ pc.weights)
    paths = candidate_paths(400.0, 1000.0, 1600.0)
    p = best_path(pc, paths, 0, now + 1.2, 0.1, 1.2, ts_cap_g=1600.0)
    assert p is not None
    singles = [q for q in paths if len(q) == 1]
    hit = (np.abs(pc.predict([p, *singles])[:, :, 0] - (now + 1.2)) <= 0.1) @ pc.weights
    # the prior is broad (nothing measured yet): a hit for a good part of it, more likely
    # than with any single T_s
    assert hit[0] >= 0.2 and hit[0] > hit[1:].max()
    # around a path that moves nothing, nothing releases the joint 1.2 deg
    assert best_path(pc, [((400.0, 1000.0),)], 0, now - 1.2, 0.1, -1.2) is None


def test_dip_detours_release_toward_a_low_t_l_and_return():
    paths = candidate_paths(800.0, 1400.0, 2800.0, dips=True)
    dips = [p for p in paths if len(p) == 2]
    assert dips and all(p[0][0] <= 800.0 and p[-1][0] == 800.0 for p in dips)
    assert ((0.0, 0.0), (800.0, 1400.0)) in dips  # released onto T_l' = 0, back to T_s
    assert all(tl <= ts <= 2800.0 for p in paths for tl, ts in p)
    offsets = [p for p in candidate_paths(800.0, 1400.0, 2800.0) if len(p) == 2]
    assert min(p[0][0] for p in offsets) > 200.0 > min(p[0][0] for p in dips)


def test_best_path_takes_no_path_that_may_land_farther_away():
    pc = ParticleChain(1, n_particles=40, seed=0)
    pc.reset(150.0)
    pc.advance(150.0, 600.0)
    now = float(pc.theta_deg @ pc.weights)
    # asking for certainty above 1 rules out every path
    assert best_path(pc, candidate_paths(150.0, 600.0, 900.0), 0, now + 0.8, 0.1, 0.8,
                     ts_cap_g=900.0, sure=1.01) is None


def test_with_budget_left_a_likely_correction_is_taken_near_the_end_only_a_sure_one():
    # broad prior (nothing measured yet): a 0.3 deg bend is likely, not nearly certain, to
    # land closer; the strict rule (0.8 of the weight) refuses it, the loose one (0.5) takes it.
    # At T_l = 400 g: at 150 g the break-loose twin's treads (0.13-0.36 deg) make even the
    # strict rule sure of a 0.3 deg bend (measured), at 400 g they are 0.36-0.6 deg
    s = ControlSettings(max_commands=8, sure_loose=0.5, tempered_units=1,
                        sure_loose_by_units=())
    results = {}
    for sent in (0, 7):  # 8 commands left, or the last one
        pc = ParticleChain(1, n_particles=40, seed=0)
        pc.reset(400.0)
        pc.advance(400.0, 1000.0)
        now = float(pc.theta_deg @ pc.weights)
        paths = candidate_paths(400.0, 1000.0, 1600.0, detours=False)
        results[sent] = best_path(pc, paths, 0, now + 0.3, 0.1, 0.3, ts_cap_g=1600.0,
                                  sure=s.sure_rule(sent))
        strict = best_path(pc, paths, 0, now + 0.3, 0.1, 0.3, ts_cap_g=1600.0,
                           sure=s.sure_strict)
        assert strict is None
    assert results[0] is not None and results[0][-1][0] == 400.0  # at the target's T_l
    assert results[7] is None
    # the rule itself: loose while sure_reserve commands remain after the path, else strict
    rule = s.sure_rule(4)
    assert rule(1) == rule(2) == s.sure_loose < s.sure_strict
    assert s.sure_rule(6)(1) == s.sure_rule(5)(2) == s.sure_strict
    assert ControlSettings(sure_loose=0.8, sure_loose_by_units=()).sure_rule(0)(1) == 0.8  # fixed


def test_the_loose_rule_and_the_tempering_apply_from_tempered_units_on():
    s = ControlSettings(sure_loose=0.5, ess_floor=0.25, tempered_units=3,
                        sure_loose_by_units=())
    assert s.sure_rule(0, 3)(1) == 0.5
    assert s.sure_rule(0, 2)(1) == s.sure_rule(0, 1)(1) == s.sure_strict
    assert s.sure_rule(7, 3)(1) == s.sure_strict  # the end of the budget stays strict
    assert [s.ess_floor_for(n) for n in (1, 2, 3)] == [0.0, 0.0, 0.25]
    # the defaults: every chain tempered, with the loose rule while commands remain
    d = ControlSettings()
    assert [d.ess_floor_for(n) for n in (1, 2, 3)] == [0.25] * 3
    assert [d.sure_rule(0, n)(1) for n in (1, 2, 3)] == [0.25, 0.5, 0.6]
    assert d.sure_rule(7, 1)(1) == d.sure_rule(7, 3)(1) == d.sure_strict == 0.8


def test_the_loose_threshold_is_per_chain_size():
    # one unit takes 0.25, three units 0.6 by default (docs/control.md, seeds 0-4), two
    # units sure_loose;
    # a per-size value replaces sure_loose for that size only, the end of the budget and
    # chains below tempered_units stay strict
    d = ControlSettings()
    assert d.dip_units == 3 and d.sure_loose_by_units == ((1, 0.25), (3, 0.6))
    assert [d.sure_loose_for(n) for n in (1, 2, 3)] == [0.25, 0.5, 0.6]
    s = ControlSettings(sure_loose=0.4, sure_loose_by_units=((1, 0.7), (3, 0.55)))
    assert [s.sure_rule(0, n)(1) for n in (1, 2, 3)] == [0.7, 0.4, 0.55]
    assert s.sure_rule(7, 1)(1) == 0.8
    assert ControlSettings(sure_loose_by_units=((2, 0.3),), tempered_units=3).sure_rule(
        0, 2)(1) == 0.8
    assert ControlSettings(sure_loose_by_units=()).sure_loose_for(3) == 0.5


@pytest.mark.parametrize("pairs, match", [
    (((4, 0.5),), r"sure_loose_by_units: n_units must be an integer in 1..3, got 4"),
    (((3, 0.5), (3, 0.6)), r"sure_loose_by_units: n_units 3 given twice"),
    (((2, 1.5),), r"sure_loose_by_units\[2\] must be in 0..1, got 1.5"),
    ([(3, 0.6)], r"must be a tuple of \(n_units, sure_loose\) pairs, got \[\(3, 0.6\)\]"),
])
def test_bad_per_size_thresholds_are_refused_in_one_line(pairs, match):
    with pytest.raises(DataError, match=match):
        ControlSettings(sure_loose_by_units=pairs)


def test_strict_after_worse_makes_every_threshold_strict_once_a_correction_landed_farther():
    s = ControlSettings()  # on by default (docs/control.md, seeds 0-4 and 5-9)
    assert s.strict_after_worse
    assert s.sure_rule(0, 3, worse=True)(1) == s.sure_rule(0, 1, worse=True)(2) == s.sure_strict
    assert s.sure_rule(0, 3)(1) == s.sure_loose_for(3) < s.sure_strict
    off = ControlSettings(strict_after_worse=False)
    assert off.sure_rule(0, 3, worse=True)(1) == off.sure_loose_for(3)  # off: ignored
    with pytest.raises(DataError, match=r"strict_after_worse must be true or false, got 1"):
        ControlSettings(strict_after_worse=1)  # type: ignore[arg-type]


def test_the_feed_forward_stands_unless_the_particles_find_a_likelier_path():
    # one unit at T_l = 400 g bent to T_s = 1500 g (13.3 deg); the target is where the
    # particles predict a release to 800 g lands (10.0 deg): a feed-forward that releases
    # onto T_l lands 7 deg below it and is replaced; the release to 800 g itself stands
    pc = ParticleChain(1, n_particles=40, seed=0)
    pc.reset(400.0)
    pc.advance(400.0, 1500.0)
    now = float(pc.theta_deg @ pc.weights)
    good = ((400.0, 800.0),)
    target = float(pc.predict([good])[0, :, 0] @ pc.weights)
    assert target < now - 2.0  # a release
    paths = feed_forward_candidates(((400.0, 400.0),), 400.0, 1500.0, 1600.0)
    assert all(p[-1][0] == 400.0 and 400.0 <= p[-1][1] <= 1600.0 for p in paths)
    bad = ((400.0, 400.0),)
    chosen = scored_feed_forward(pc, bad, paths, 0, target, 0.1, target - now, ts_cap_g=1600.0)
    assert tuple(chosen) != bad
    err = np.abs(pc.predict([bad, chosen])[:, :, 0] - target) @ pc.weights
    assert err[1] < err[0] - 0.1
    kept = scored_feed_forward(pc, good, feed_forward_candidates(good, 400.0, 1500.0, 1600.0),
                               0, target, 0.1, target - now, ts_cap_g=1600.0)
    assert tuple(kept) == good  # no path is likelier to hit by the margin


def test_from_above_a_cross_cost_keeps_the_release_from_landing_below_the_target():
    # one unit at T_l = 400 g bent to T_s = 1500 g (13.3 deg), 11.9 deg asked for: among
    # releases to 850-1000 g, the cross cost picks one that lands below the target for
    # less of the weight than the plain score does (a joint released low may lock there)
    below = {}
    for cost in (0.0, 1.0):
        pc = ParticleChain(1, n_particles=40, seed=0)
        pc.reset(400.0)
        pc.advance(400.0, 1500.0)
        now = float(pc.theta_deg @ pc.weights)
        paths = [((400.0, float(ts)),) for ts in range(850, 1001, 5)]
        p = best_path(pc, paths, 0, 11.9, 0.1, 11.9 - now, ts_cap_g=1600.0, sure=0.5,
                      cross_cost=cost)
        assert p is not None
        below[cost] = float((pc.predict([p])[0, :, 0] < 11.9 - 0.1) @ pc.weights)
    assert below[1.0] < below[0.0] and below[1.0] <= 0.5
    with pytest.raises(DataError, match=r"release_cross_cost must be in 0..5, got -1"):
        ControlSettings(release_cross_cost=-1.0)
