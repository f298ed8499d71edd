"""The multi-section twin: single-section physics per joint, pass-through loads, capstan."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.robot import default_robot
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.propagation import (
    PropagationParams,
    haul_from_motion,
    layout_from_description,
    loads_from_tensions,
    tendon_tensions_g,
)
from bendmap.twin.robot import TwinRobot
from bendmap.twin.section_robot import MultiSectionTwin

NO_FRICTION = PropagationParams(mu=0.0, mu_sd=0.0)


def test_one_section_without_tendon_friction_is_the_single_section_twin():
    ms = MultiSectionTwin(default_robot(1), propagation=NO_FRICTION, step_g=1.0)
    single = TwinRobot(3)
    for tl, ts in ((400, 400), (400, 1500), (400, 900)):
        ms.apply([tl], [ts])
        single.apply(tl, ts)
        got = list(ms.true_theta_deg().values())
        np.testing.assert_allclose(got, list(single.true_theta_deg().values()), atol=1e-9)
    assert ms.unit_names == ("s1.distal", "s1.middle", "s1.proximal")


def test_distal_tendons_load_the_proximal_section_not_the_reverse():
    r = MultiSectionTwin(default_robot(2), propagation=NO_FRICTION)
    r.apply([300, 300], [300, 300])
    r.apply([300, 300], [300, 1200])  # pull the proximal section only
    s1, s2 = r.section_bend_deg()
    assert s1 == 0.0 and s2 > 20
    r.relax()
    r.apply([300, 300], [1200, 300])  # pull the distal section only: both bend
    s1, s2 = r.section_bend_deg()
    assert s1 > 20 and s2 > 5


def test_capstan_friction_lowers_the_distal_bend_while_bending():
    bends = []
    for mu in (0.0, 0.3):
        r = MultiSectionTwin(default_robot(3), propagation=PropagationParams(mu=mu, mu_sd=0.0))
        r.apply(300, 300)
        r.apply(300, [1000, 900, 800])
        bends.append(r.section_bend_deg()[0])
    assert bends[1] < bends[0] - 1.0


def test_the_larger_tension_decides_the_side():
    r = MultiSectionTwin(default_robot(2), propagation=PropagationParams(mu_sd=0.0))
    r.apply([300, 300], [300, 300])
    r.apply([300, 300], [900, 700])
    pos = np.array(r.section_bend_deg())
    r.relax()
    r.apply([300, 300], [300, 300])
    r.apply([900, 700], [300, 300])
    np.testing.assert_allclose(r.section_bend_deg(), -pos, atol=1e-9)


def test_history_matters():
    r = MultiSectionTwin(default_robot(2))
    r.apply(300, 300)
    r.apply(300, [900, 800])
    up = r.section_bend_deg()
    r.apply(300, [1400, 1200])
    r.apply(300, [900, 800])
    assert r.section_bend_deg()[0] > up[0] + 0.5  # the releasing branch lies above


def test_tensions_for_the_wrong_number_of_sections():
    r = MultiSectionTwin(default_robot(2))
    with pytest.raises(DataError, match="ts_g: 3 tensions given for a robot of 2 sections"):
        r.apply(300, [400, 400, 400])
    with pytest.raises(DataError, match=r"tl_g=-5\.0 is outside 0\.\.20000 g"):
        r.apply([-5, 300], 300)


def test_noise_makes_trials_differ_and_the_seed_repeats_them():
    def run(seed):
        r = MultiSectionTwin(default_robot(2), noise=DEFAULT_NOISE, seed=seed)
        r.apply(300, 300)
        r.apply(300, [900, 800])
        return r.section_bend_deg()

    assert run(1) == run(1)
    assert run(1) != run(2)


def test_capstan_band_and_motion():
    lay = layout_from_description(default_robot(2))
    act = np.array([[300.0, 900.0], [300.0, 300.0]])
    theta = np.array([0, 0, 0, 10.0, 10.0, 10.0])
    t = tendon_tensions_g(lay, act, theta, np.array([[-1, 1], [0, 0]]), 0.2)
    wrap = np.deg2rad(10.0) * 0.2
    assert t[0, 1, 0] == pytest.approx(900 * np.exp(-3 * wrap))  # hauled: decays distally
    assert t[0, 0, 0] == pytest.approx(300 * np.exp(3 * wrap))  # paid out: grows
    assert t[0, 1, 4] == pytest.approx(900 * np.exp(-wrap))
    assert (t[1, :, :3] == 0).all() and t[1, 0, 5] == 300.0  # s2 tendons end at s2
    m, n = loads_from_tensions(lay, t)
    assert m[0] == pytest.approx(8.5 * (t[0, 1, 0] - t[0, 0, 0]) * 9.80665e-3)
    assert n[5] == pytest.approx((900 + 300 + 600) * 9.80665e-3)
    h = haul_from_motion(lay, np.array([0, 0, 0, 1.0, 0, 0]))
    assert h.tolist() == [[-1, 1], [-1, 1]]


def test_propagation_params_are_validated():
    with pytest.raises(DataError, match=r"propagation parameter mu=1\.5 is outside 0\.\.1"):
        PropagationParams(mu=1.5)


def test_the_multi_section_twin_refuses_an_assembly_scatter_it_does_not_model():
    from bendmap.twin.noise import REASSEMBLED_NOISE
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    with pytest.raises(DataError, match=r"no assembly scatter: noise "
                                        r"assembly_clearance_sd_deg=1.2 must be 0"):
        MultiSectionTwin(default_robot(2), noise=REASSEMBLED_NOISE, seed=1)
    with pytest.raises(DataError, match="no assembly scatter"):
        section_sweeps_from_twin(default_robot(2), noise=REASSEMBLED_NOISE)
    MultiSectionTwin(default_robot(2), noise=DEFAULT_NOISE, seed=1)  # the default noise runs


def _ramp_end_deg(**stepping):
    """s1 and s2 of the noise-free two-section twin from rest at 400 g to T_s 850 / 500 g
    (the path of docs/multisection.md, "The twin's increments"), one move."""
    from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state

    joints = joints_from_description(default_robot(2), propagation=PropagationParams(mu_sd=0.0),
                                     rng=np.random.default_rng(0))
    state = relaxed_state(joints, np.full((1, 2, 2), 400.0))
    target = np.array([[[400.0, 850.0], [400.0, 500.0]]])
    return move_sections(joints, state, target, **stepping).theta_deg[0]


def _twin_ramp_deg(**stepping):
    """:func:`_ramp_end_deg`'s path on a :class:`MultiSectionTwin` of 10 g increments and the
    given ``refine_g`` / ``locate_g``: every unit's true angle [deg]."""
    r = MultiSectionTwin(default_robot(2), propagation=PropagationParams(mu_sd=0.0),
                         step_g=10.0, **stepping)
    r.apply(400, 400)  # straight from rest: nothing moves
    r.apply(400, [850, 500])
    return np.array(list(r.true_theta_deg().values()))


def test_the_end_state_converges_as_the_increments_shrink():
    ref = _ramp_end_deg(step_g=0.125)
    errors = [np.max(np.abs(_ramp_end_deg(step_g=h) - ref)) for h in (10.0, 2.0, 0.5)]
    assert errors[0] > 0.2  # a coarse increment lands the slips elsewhere
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 0.1


def _assert_lands_on_fine(run, fine_g, option, value, gap_deg, atol_deg):
    """``run`` in 10 g increments with ``option=value`` lands within ``atol_deg`` of uniform
    ``fine_g`` increments, where plain 10 g is more than ``gap_deg`` off; ``option=None`` is
    the plain stepping, bit for bit."""
    fine = run(step_g=fine_g)
    coarse = run(step_g=10.0)
    assert np.max(np.abs(coarse - fine)) > gap_deg
    np.testing.assert_allclose(run(step_g=10.0, **{option: value}), fine, atol=atol_deg)
    np.testing.assert_array_equal(run(step_g=10.0, **{option: None}), coarse)


def test_refined_slips_land_where_fine_increments_do():
    _assert_lands_on_fine(_ramp_end_deg, 0.25, "refine_g", 0.25, gap_deg=0.2, atol_deg=0.01)


def test_refine_is_opt_in_on_the_twin_and_checked():
    th = {refine: _twin_ramp_deg(refine_g=refine) for refine in (None, 0.25)}
    np.testing.assert_array_equal(th[None], _ramp_end_deg(step_g=10.0))
    np.testing.assert_allclose(th[0.25], _ramp_end_deg(step_g=0.25), atol=0.01)
    with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 2\] g \(or None\), "
                                        r"got 0"):
        MultiSectionTwin(default_robot(2), refine_g=0)
    with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 2\] g .*got 5"):
        MultiSectionTwin(default_robot(2), refine_g=5.0)  # was accepted, and never refined
    from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state

    joints = joints_from_description(default_robot(2))
    state = relaxed_state(joints, np.full((1, 2, 2), 400.0))
    with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 1\] g \(or None\), "
                                        r"got -1"):
        move_sections(joints, state, state.act_g, refine_g=-1.0)
    with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 10\] g .*got 20"):
        move_sections(joints, state, state.act_g, step_g=10.0, refine_g=20.0)  # was ignored


def test_located_slips_land_where_fine_increments_do():
    """Each slip of the 10 g increments located to 0.25 g lands where uniform 0.25 g
    increments put it, to 0.02 deg (both are 0.02 deg from 1/32 g; plain 10 g: 0.5 deg);
    None is the plain stepping, bit for bit."""
    _assert_lands_on_fine(_ramp_end_deg, 0.25, "locate_g", 0.25, gap_deg=0.2, atol_deg=0.02)
    # a bisection bracket of 1/32 g from 2 g increments probes the uniform 1/32 g grid
    np.testing.assert_allclose(_ramp_end_deg(step_g=2.0, locate_g=1 / 32),
                               _ramp_end_deg(step_g=1 / 32), atol=1e-9)


#: A short schedule of four sections (rest, bend, bend further, part release), distal first.
_LEGS = np.array([[[300, 300]] * 4, [[300, 900], [300, 700], [300, 500], [300, 400]],
                  [[300, 1300], [300, 1100], [400, 800], [300, 700]],
                  [[300, 600], [300, 800], [400, 400], [300, 900]]], float)


def _schedule_deg(rows=(False,), **stepping):
    """The angles (legs, B, J) after every leg of ``_LEGS`` on the noise-free four-section
    twin, one robot per entry of ``rows`` (True: the sections' tensions in reverse order, the
    same largest change per leg)."""
    from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state

    legs = np.stack([_LEGS[:, ::-1] if r else _LEGS for r in rows], axis=1)
    joints = joints_from_description(default_robot(4), propagation=PropagationParams(mu_sd=0.0),
                                     rng=np.random.default_rng(0), batch=len(rows))
    state = relaxed_state(joints, legs[0])
    out = []
    for leg in legs[1:]:
        state = move_sections(joints, state, leg, **stepping)
        out.append(state.theta_deg)
    return np.array(out)


def test_located_slips_follow_fine_increments_over_a_short_schedule():
    """Over four sections' bend, further bend and part release, 10 g increments with located
    slips stay within 0.05 deg of uniform 1/8 g increments after every leg (plain 10 g: more
    than 0.5 deg off); None is the plain stepping, bit for bit."""
    _assert_lands_on_fine(_schedule_deg, 0.125, "locate_g", 0.125, gap_deg=0.5, atol_deg=0.05)


def test_slips_are_located_row_by_row_in_a_batch():
    """Robots whose slips fall at other tensions, in one batch (the increments are the
    batch's), reach the states each reaches alone."""
    rows = (False, True, False)
    batch = _schedule_deg(rows, step_g=10.0, locate_g=0.25)
    for b, r in enumerate(rows):
        alone = _schedule_deg((r,), step_g=10.0, locate_g=0.25)[:, 0]
        np.testing.assert_allclose(batch[:, b], alone, atol=1e-6)
    assert np.max(np.abs(batch[:, 1] - batch[:, 0])) > 1.0  # the rows do differ


def test_locate_is_opt_in_on_the_twin_and_checked():
    th = {locate: _twin_ramp_deg(locate_g=locate) for locate in (None, 0.25)}
    np.testing.assert_array_equal(th[None], _ramp_end_deg(step_g=10.0))
    np.testing.assert_array_equal(th[0.25], _ramp_end_deg(step_g=10.0, locate_g=0.25))
    with pytest.raises(DataError, match=r"locate_g must be in \(0, step_g = 2\] g \(or None\), "
                                        r"got 0"):
        MultiSectionTwin(default_robot(2), locate_g=0)
    with pytest.raises(DataError, match=r"locate_g=0.5 and refine_g=0.25 were both given"):
        MultiSectionTwin(default_robot(2), locate_g=0.5, refine_g=0.25)
    from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state

    joints = joints_from_description(default_robot(2))
    state = relaxed_state(joints, np.full((1, 2, 2), 400.0))
    with pytest.raises(DataError, match=r"locate_g must be in \(0, step_g = 10\] g .*got 20"):
        move_sections(joints, state, state.act_g, step_g=10.0, locate_g=20.0)


def test_a_straight_sections_joints_share_their_loads_and_the_weakest_slips_first():
    """The S-bend's inflection section (target 4's s3, docs/multisection.md, issue 12's
    fourteenth pass): while its joints are straight they carry the same tendon tensions (so the
    same moment and normal force) whatever the command, and its first slip is at its joint of
    the lowest friction arm, whichever of them that is."""
    from dataclasses import replace

    from bendmap.twin.multisection import joints_from_description, relaxed_state, step_sections

    desc, b = default_robot(4), 12
    joints = joints_from_description(desc, noise=DEFAULT_NOISE, rng=np.random.default_rng(3),
                                     batch=b)
    arm = np.full((b, 3), 1.10)  # s3's friction arms [mm]; row r weakest at joint r % 3
    arm[np.arange(b), np.arange(b) % 3] = 1.00 - 0.01 * np.arange(b)
    jsets = list(joints.jsets)
    jsets[2] = replace(jsets[2], fric_mm=arm.reshape(-1))
    joints = replace(joints, jsets=tuple(jsets))
    tl = np.array([1000.0, 500.0, 1000.0, 1000.0])
    ts = np.array([670.0, 540.0, 2970.0, 1200.0])  # the S-bend, s3 against s1 and s2
    s3 = joints.layout.section_slice(2)
    state = relaxed_state(joints, np.stack([tl, tl], 1)[None])
    start, end = state.act_g, np.stack([tl, ts], 1)[None]
    first = np.full((b, 3), False)
    checked = 0
    for f in np.arange(1, 496) / 495:  # 4 g increments
        new = step_sections(joints, state, start + f * (end - start))
        straight = ~(state.theta_deg[:, s3] != 0).any(1)  # before this increment
        tension = new.tension_g[..., s3]  # (B, S, 2, 3)
        before = straight & ~(new.theta_deg[:, s3] != 0).any(1)
        np.testing.assert_allclose(tension[before], np.broadcast_to(
            tension[before][..., :1], tension[before].shape), rtol=1e-12)
        checked += int(before.sum())
        moved = straight[:, None] & (new.theta_deg[:, s3] != 0)
        first |= moved
        state = new
    assert first.any(1).all() and checked > b
    np.testing.assert_array_equal(first, np.eye(3, dtype=bool)[np.arange(b) % 3])
