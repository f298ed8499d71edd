"""Composed multi-section statics: per-section maps + a fitted tension propagation."""

import json

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.sections import SectionsMap
from bendmap.twin.propagation import PropagationParams
from bendmap.twin.section_robot import MultiSectionTwin

PROP = PropagationParams(mu=0.15, mu_sd=0.0)


@pytest.fixture(scope="module")
def robot(sections2):
    return sections2[0]


@pytest.fixture(scope="module")
def smap(sections2):
    return sections2[1]


def test_mu_is_recovered_from_the_coupling_sweeps(smap):
    assert smap.mu == pytest.approx(0.15, abs=0.05)
    assert smap.fit_rms_deg < 1.5
    assert smap.unit_names[0] == "s1.distal" and smap.units_per_section == (3, 3)


def test_forward_predicts_the_twin(smap, robot):
    twin = MultiSectionTwin(robot, propagation=PROP)
    twin.apply(400, 400)
    twin.apply(400, [1100, 900])
    pred = smap.forward([400, 400], [1100, 900]).section_bend_deg
    np.testing.assert_allclose(pred, twin.section_bend_deg(), atol=2.0)
    no_coupling = SectionsMap(smap.section_maps, smap.arm_mm, 0.0)
    assert abs(no_coupling.forward(400, [1100, 900]).section_bend_deg[0] - pred[0]) > 0.5


def test_inverse_solves_the_sections_together_and_beats_isolated(smap, robot):
    target = np.array([30.0, 25.0])
    ts = smap.ts_from_section_bend(target, 400)
    np.testing.assert_allclose(smap.forward(400, ts).section_bend_deg, target, atol=1e-4)
    # the proximal section carries the distal tendons' moment: it needs far less T_s alone
    twin = MultiSectionTwin(robot, propagation=PROP)
    twin.apply(400, 400)
    twin.apply(400, ts)
    assert np.max(np.abs(np.array(twin.section_bend_deg()) - target)) < 2.5


def test_infeasible_and_bad_input(smap):
    with pytest.raises(InfeasibleError, match="no T_s of the sections reaches them"):
        smap.ts_from_section_bend([80.0, 10.0], 400)
    with pytest.raises(DataError, match="tl_g: 3 values given for a map of 2 sections"):
        smap.forward([400, 400, 400], [900, 900])
    with pytest.raises(InfeasibleError, match="outside its section's calibrated T_l levels"):
        smap.forward(50, [900, 900])


def test_ts_calibrated_max_is_each_sections_own(smap):
    """Each section's largest calibrated T_s at its T_l (its own map's); NaN outside its
    levels. Above it the forward still answers (the command line warns)."""
    top = smap.ts_calibrated_max_g([300.0, 500.0])
    for j, t in enumerate((300.0, 500.0)):
        m = smap.section_maps[j]
        assert top[j] == m.ts_calibrated_max_g(t, n_units=m.sizes()[0])
    np.testing.assert_array_equal(smap.ts_calibrated_max_g(300.0),
                                  smap.ts_calibrated_max_g([300.0, 300.0]))
    assert np.isnan(smap.ts_calibrated_max_g([50.0, 300.0])).tolist() == [True, False]
    assert np.isfinite(smap.forward(300.0, [2.0 * top[0], 800.0]).theta_deg).all()
    with pytest.raises(DataError, match=r"tl_g: 3 values given for a map of 2 sections"):
        smap.ts_calibrated_max_g([300.0] * 3)


def _sq_residual(smap, tl, ts, target):
    """Newton's objective at ``ts``: the sum of squared section-bend residuals [deg^2]."""
    b = smap.forward(tl, ts, errors="nan").section_bend_deg
    return float(np.sum((b - np.asarray(target)) ** 2))


@pytest.mark.parametrize("target, tl", [([-29.3, -18.5], [669.0, 300.0]),
                                        ([10.6, 13.0], [622.0, 879.0])])
def test_closest_is_the_best_point_newton_or_the_searches_stood_at(smap, monkeypatch, target,
                                                                   tl):
    """A refused query's ``closest`` is the best point by Newton's objective among Newton's
    last iterate and every iterate of the searches, not Newton's last iterate (on this map
    that one lies outside the calibrated levels for the first query, NaN bends, and is 0.6
    deg^2 worse for the second)."""
    import bendmap.statics.sections as sections_module
    from bendmap.statics.section_chain_scalar import start_ts_scalar
    from bendmap.statics.section_newton import newton_scalar

    seen: list[np.ndarray] = []
    search = sections_module.search_ts

    def spy(self, target, tl, ts, tol_deg, into=None):
        mine: list[np.ndarray] = []
        found = search(self, target, tl, ts, tol_deg, mine)
        seen.extend(mine)
        if into is not None:
            into.extend(mine)
        return found

    monkeypatch.setattr(sections_module, "search_ts", spy)
    with pytest.raises(InfeasibleError) as info:
        smap.ts_from_section_bend(target, tl)
    closest = info.value.closest["ts_g"]
    ts0 = [start_ts_scalar(smap.chain, j, target[j], tl[j]) for j in range(2)]
    last, bends = newton_scalar(smap.chain, target, tl, ts0, 1e-5)
    assert bends is None and seen
    old = _sq_residual(smap, tl, last, target)
    new = _sq_residual(smap, tl, closest, target)
    assert np.isfinite(new) and not new >= old  # NaN (outside the levels) counts as worst
    assert new == np.nanmin([_sq_residual(smap, tl, p, target) for p in seen])
    assert any(np.array_equal(p, closest) for p in seen)


def _round_trip(smap, tl, f, *, batched=False):
    """Bends of random tensions (every unit bent, inside its range), solved back: forward of
    the solution within 0.01 deg; infeasible draws are discarded (hypothesis ``assume``)."""
    tl_a, ts_a = np.array(tl), np.array(tl) * np.array(f)
    fw = smap.forward(tl_a, ts_a, errors="nan")
    assume(np.isfinite(fw.theta_deg).all())
    assume((np.abs(fw.theta_deg) > 0.5).all() and (np.abs(fw.theta_deg) < 18.5).all())
    try:
        ts = smap.ts_from_section_bend(fw.section_bend_deg, tl_a)
    except InfeasibleError:
        assume(False)
    np.testing.assert_allclose(smap.forward(tl_a, ts).section_bend_deg, fw.section_bend_deg,
                               atol=0.01)
    if batched:
        ts_b = smap.ts_from_section_bends(fw.section_bend_deg[None], tl_a)[0]
        np.testing.assert_allclose(smap.forward(tl_a, ts_b).section_bend_deg,
                                   fw.section_bend_deg, atol=0.01)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(tl=st.lists(st.floats(150, 450), min_size=2, max_size=2),
       f=st.lists(st.floats(1.9, 3.2), min_size=2, max_size=2))
def test_round_trip_inverse_then_forward(smap, tl, f):
    _round_trip(smap, tl, f)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(tl=st.lists(st.floats(150, 450), min_size=3, max_size=3),
       f=st.lists(st.floats(1.9, 3.2), min_size=3, max_size=3))
def test_round_trip_inverse_then_forward_three_sections(sections3, tl, f):
    """S = 3: the sections solved together return every bend within 0.01 deg (feasible)."""
    _round_trip(sections3[1], tl, f)


def test_json_round_trip_bit_for_bit(smap, tmp_path):
    from bendmap.statics.io_sections import load_any_map, load_sections_map, save_sections_map

    p = tmp_path / "sections.json"
    save_sections_map(smap, p)
    back = load_sections_map(p)
    assert isinstance(load_any_map(p), SectionsMap)
    assert (back.mu, back.arm_mm, back.fit_rms_deg) == (smap.mu, smap.arm_mm, smap.fit_rms_deg)
    tl, ts = np.full((50, 2), 400.0), np.linspace(500, 1500, 100).reshape(50, 2)
    assert np.array_equal(back.forward(tl, ts).theta_deg, smap.forward(tl, ts).theta_deg)
    doc = json.loads(p.read_text())
    for change, message in ((("mu", "x"), "field 'mu': expected a finite number"),
                            (("n_sections", 3), "field 'arm_mm': 2 entries for n_sections = 3"),
                            (("schema_version", 9), "unsupported version 9"),
                            (("extra", 1), "field 'extra': unknown field")):
        bad = dict(doc)
        bad[change[0]] = change[1]
        q = tmp_path / "bad.json"
        q.write_text(json.dumps(bad))
        with pytest.raises(DataError, match=f"bad.json: .*{message}"):
            load_sections_map(q)
    bad = json.loads(p.read_text())
    del bad["section_maps"][1]["unit_maps"][0]["levels"][0]["curve"]
    q.write_text(json.dumps(bad))
    with pytest.raises(DataError, match=r"section_maps\[1\]: field 'unit_maps\[0\]"):
        load_sections_map(q)


def test_forward_is_one_pass_at_the_ramp_directions(smap):
    """The batched forward (numpy ramp directions, one vectorised pass) equals the one-query
    plain-Python path (its own directions and pass) query by query."""
    from bendmap.statics.section_chain import ramp_directions
    from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

    rng = np.random.default_rng(0)
    tl = rng.uniform(150, 450, (400, 2))
    ts = tl * rng.uniform(0.5, 3.0, (400, 2))
    h = ramp_directions(smap.chain, tl, ts)
    got = smap.forward(tl, ts, errors="nan").theta_deg
    one = np.array([forward_jacobian_scalar(smap.chain, a.tolist(), b.tolist())[0]
                    for a, b in zip(tl, ts, strict=True)])
    np.testing.assert_allclose(got, one, atol=1e-8)
    assert (np.sign(ts - tl) != h).any()  # not simply the larger tendon hauled in


@pytest.mark.parametrize(("tl", "ts"), [
    ((1000, 200, 500, 1500), (590, 480, 2120, 2000)),  # S-bend: s1, s2 negative, s3, s4 positive
    ((200, 200, 200, 200), (900, 700, 600, 500)),
    ((500, 200, 200, 200), (150, 100, 100, 120)),
    ((200, 500, 200, 200), (700, 100, 200, 900)),
])
def test_ramp_directions_are_the_twins_tendon_motion(smap, tl, ts):
    """On the ramp from T_s = T_l the twin's tendons last move as the rule says (T_s tendon
    h, T_l tendon -h), S-bends included."""
    from bendmap.robot import default_robot
    from bendmap.statics.section_chain import SectionChain, ramp_directions
    from bendmap.twin.multisection import joints_from_description, relaxed_state, step_sections
    from bendmap.twin.propagation import PropagationParams

    desc = default_robot(4)
    joints = joints_from_description(desc, propagation=PropagationParams(mu_sd=0.0))
    a0 = np.stack([np.array(tl, float)] * 2, -1)[None]
    a1 = np.stack([np.array(tl, float), np.array(ts, float)], -1)[None]
    state, last = relaxed_state(joints, a0), np.zeros((4, 2))
    for f in np.linspace(0, 1, 401)[1:]:
        state = step_sections(joints, state, a0 + f * (a1 - a0))
        last = np.where(state.haul[0] != 0, state.haul[0], last)
    chain = SectionChain((smap.chain.units[0],) * 4, desc.hole_radius_mm, 0.15)
    h = ramp_directions(chain, np.array([tl], float), np.array([ts], float))[0]
    np.testing.assert_array_equal(last[:, 1], h)
    np.testing.assert_array_equal(last[:, 0], -h)


def test_scalar_path_matches_forward_and_its_jacobian_finite_differences(smap):
    from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

    tl, ts = [400.0, 400.0], [1100.0, 900.0]
    theta, bends, jac = forward_jacobian_scalar(smap.chain, tl, ts)
    np.testing.assert_allclose(theta, smap.forward(tl, ts).theta_deg, atol=1e-8)
    for k in range(2):
        e = np.array(ts)
        e[k] += 0.01
        fd = (smap.forward(tl, e).section_bend_deg - np.array(bends)) / 0.01
        np.testing.assert_allclose(np.array(jac)[:, k], fd, rtol=1e-3, atol=1e-6)


def test_repr_is_short(smap):
    text = repr(smap)
    assert len(text) < 200 and text.startswith(f"SectionsMap(sections={len(smap.section_maps)}, ")


def test_batched_jacobian_equals_the_scalar_path(smap):
    from bendmap.statics.section_chain import theta_jacobian_from_chain
    from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

    rng = np.random.default_rng(1)
    tl = rng.uniform(150, 450, (60, 2))
    ts = tl * rng.uniform(0.5, 3.0, (60, 2))
    theta, bends, jac = theta_jacobian_from_chain(smap.chain, tl, ts)
    np.testing.assert_array_equal(theta, smap.forward(tl, ts, errors="nan").theta_deg)
    checked = 0
    for q in range(60):
        t1, b1, j1 = forward_jacobian_scalar(smap.chain, tl[q].tolist(), ts[q].tolist())
        if np.isfinite(b1).all():
            np.testing.assert_allclose(bends[q], b1, atol=1e-9)
            np.testing.assert_allclose(jac[q], j1, atol=1e-9)
            checked += 1
    assert checked > 40 and np.abs(jac[:, 1, 0]).max() > 1e-3  # coupled: off-diagonal terms


def test_batched_inverse_equals_the_one_query_inverse(smap):
    tl = np.array([[400.0, 400.0], [300.0, 300.0], [500.0, 200.0], [400.0, 400.0]])
    ts = np.array([[1100.0, 900.0], [800.0, 1000.0], [200.0, 900.0], [400.0, 400.0]])
    targets = smap.forward(tl, ts).section_bend_deg
    targets[3] = [80.0, 10.0]
    got = smap.ts_from_section_bends(targets, tl, errors="nan")
    for q in range(3):
        np.testing.assert_allclose(got[q], smap.ts_from_section_bend(targets[q], tl[q]),
                                   atol=1e-3)
        np.testing.assert_allclose(smap.forward(tl[q], got[q]).section_bend_deg, targets[q],
                                   atol=1e-4)
    assert np.isnan(got[3]).all()  # 80 deg is beyond the distal section's stops
    with pytest.raises(InfeasibleError, match="no T_s of the sections reaches them"):
        smap.ts_from_section_bends(targets, tl)
    one_tl = smap.ts_from_section_bends(targets[:2], 400.0)
    np.testing.assert_allclose(one_tl[0], got[0], atol=1e-3)
    with pytest.raises(DataError, match="section_bend_deg: 3 values given for a map of 2"):
        smap.ts_from_section_bends([[10.0, 10.0, 10.0]], 400.0)
    with pytest.raises(DataError, match="errors must be 'raise' or 'nan', got 'skip'"):
        smap.ts_from_section_bends(targets[:1], 400.0, errors="skip")


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.filter_too_much])
@given(tl=st.lists(st.floats(150, 450), min_size=4, max_size=4),
       f=st.lists(st.floats(1.9, 3.2), min_size=4, max_size=4))
def test_round_trip_inverse_then_forward_four_sections(sections4, tl, f):
    """S = 4 (the 12-unit robot): inverse then forward within 0.01 deg where feasible, by the
    one-query and the batched inverse alike."""
    _round_trip(sections4[1], tl, f, batched=True)


def _written_out(smap, tl, ts):
    """The composed forward joint by joint, without the prefix sums: every pair at its
    section's entry, then inside the section scaled from the calibration's pattern (side
    ``c`` of the section's pair) to its own direction ``h``: ``T_s exp(-mu (h - c) w)``."""
    from bendmap.statics.section_chain import ramp_directions

    ch, arm, mu = smap.chain, np.asarray(smap.arm_mm), smap.mu
    h = ramp_directions(ch, tl[None], ts[None])[0]
    theta, wrap, entry, sides = np.zeros(ch.n_joints), 0.0, 0.0, []
    for m in range(ch.n_joints - 1, -1, -1):
        j = ch.section_of_joint[m]
        if m == ch.n_joints - 1 or ch.section_of_joint[m + 1] != j:
            entry = wrap
            f = np.exp(-mu * h[:j + 1] * entry)
            side = np.sign((arm[:j + 1] * (ts[:j + 1] * f - tl[:j + 1] / f)).sum())
            sides.append(side)
        f = np.exp(-mu * h[:j + 1] * entry - mu * (h[:j + 1] - side) * (wrap - entry))
        s, lt = ts[:j + 1] * f, tl[:j + 1] / f
        mom, nor = (arm[:j + 1] * (s - lt)).sum(), (s + lt).sum()
        ts_eq, tl_eq = (nor + mom / arm[j]) / 2, (nor - mom / arm[j]) / 2
        um = ch.joint_maps()[m]
        theta[m] = np.sign(ts_eq - tl_eq) * float(um.theta_from_ts(min(tl_eq, ts_eq),
                                                                   max(tl_eq, ts_eq)))
        wrap += np.deg2rad(abs(theta[m]))
    return theta, h, np.array(sides[::-1])


def test_every_pair_crossing_a_section_is_taken_at_the_section_entry(smap):
    """The in-section capstan losses are in each section's map (calibrated with its own pair
    at the entry), so a joint of section 2 takes the distal pair at s2's entry too, where its
    direction is the calibration's (written out joint by joint, without the prefix sums)."""
    tl, ts = np.array([400.0, 300.0]), np.array([1100.0, 700.0])
    theta, h, side = _written_out(smap, tl, ts)
    assert (h == side).all() and smap.mu > 0.05
    np.testing.assert_allclose(smap.forward(tl, ts).theta_deg, theta, atol=1e-9)


def test_a_pair_moving_against_its_sections_side_is_scaled_inside_the_section(smap):
    """S-bend: s1 bent negative (T_l > T_s) while s2's larger moment hauls s1's T_s tendon in
    (h = +1 against s1's side -1): inside s1 its pair is scaled by ``exp(-mu (h - c) w)``,
    so s1's distal joints carry more negative moment than the entry rule says; the scalar
    path, its Jacobian and the batched Jacobian agree with it."""
    from bendmap.statics.section_chain import theta_jacobian_from_chain
    from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

    tl, ts = np.array([700.0, 200.0]), np.array([450.0, 1300.0])
    theta, h, side = _written_out(smap, tl, ts)
    assert h.tolist() == [1.0, 1.0] and side.tolist() == [-1.0, 1.0]
    got = smap.forward(tl, ts).theta_deg
    np.testing.assert_allclose(got, theta, atol=1e-9)
    assert got[0] < got[2] < 0
    one, bends, jac = forward_jacobian_scalar(smap.chain, tl.tolist(), ts.tolist())
    np.testing.assert_allclose(one, got, atol=1e-9)
    _, b_b, j_b = theta_jacobian_from_chain(smap.chain, tl[None], ts[None])
    np.testing.assert_allclose(j_b[0], jac, atol=1e-9)
    for k in range(2):
        e = ts.copy()
        e[k] += 0.01
        fd = (smap.forward(tl, e).section_bend_deg - np.array(bends)) / 0.01
        np.testing.assert_allclose(np.array(jac)[:, k], fd, rtol=1e-3, atol=1e-5)


def test_a_unit_past_its_observed_onset_is_on_its_first_stair(smap):
    """Between the observed onset T_s and the fitted curve's start, the composed map's unit
    angle is the curve continued below its start (the unit map alone says rest, 0 deg)."""
    from bendmap.statics.section_pass import first_stair

    um = smap.section_maps[1].unit_map(3, "distal", "bend")
    k, j = um.kernel, 3
    tl = float(um.levels_g[j])
    start = float(k.blend_ts(np.array([j]), np.array([0.0]), um.theta_onset_deg[j:j + 1])[0])
    ts_on = float(um.ts_onset_g[j])
    assert ts_on < start  # the stair the curve misses
    ts = np.array([ts_on - 1.0, 0.5 * (ts_on + start), start - 1e-6])
    stair, theta, d_lo, d_hi = first_stair(um, np.full(3, tl), ts)
    assert stair.tolist() == [False, True, True]
    assert 0 < theta[1] < um.theta_onset_deg[j] and theta[2] == pytest.approx(
        um.theta_onset_deg[j], abs=1e-6)
    assert d_hi[1] > 0 and d_hi[0] == 0
    np.testing.assert_array_equal(um.theta_from_ts(np.full(3, tl), ts), 0.0)
    # the composed forward: the proximal section's distal unit (joint 3), the distal pair slack
    got = smap.forward([1e-9, tl], [0.0, float(ts[1])], errors="nan").theta_deg
    assert got[3] == pytest.approx(theta[1], abs=1e-6)
