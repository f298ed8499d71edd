"""Joint physics of the twin: Eq. 1 regimes, Eq. 2 equilibrium, clearance, stop, slips."""

import numpy as np
import pytest

from bendmap.twin.chain import step_joints, step_load_theta_deg, theta_from_history
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.model import (
    breakaway_limit_nmm,
    friction_limits_nmm,
    joint_loads,
    regimes_from_state,
    rod_energy_nmm,
    rod_moment_nmm,
    seat_factor,
    settle,
    static_limit_nmm,
    theta_from_rod_moment,
    wedge_moment_nmm,
)
from bendmap.twin.noise import DEFAULT_NOISE, scatter_from_noise
from bendmap.twin.params import TwinParams, shipped_twin_params

P = shipped_twin_params()
#: The shipped parameters with break-loose off (``b = 1``, as shipped before the twin breaks
#: loose): the tests of plain Coulomb friction take it explicitly.
PLAIN = P.with_values(breakaway_ratio=1.0)


def _onset_ts_g(js, tl):
    """T_s [gf] at which a straight joint's out-of-balance moment ``a (T_s - T_l)`` reaches
    its first-slip limit ``b M_f,max`` (``b`` the break-loose ratio, 1 when off)."""
    b, f = js.breakaway, js.fric_mm
    return (tl * (js.arm_mm + b * f) + b * js.preload_nmm / 9.80665e-3) / (js.arm_mm - b * f)


def _equilibrium_ok(js, theta, m_t, normal, tol=1e-6):
    """Eq. 2 holds with the friction moment inside its static limit, or the stop holds."""
    f = seat_factor(js, m_t, normal)  # rod seating (None: seated)
    m_f = m_t - rod_moment_nmm(js, theta, f)  # Eq. 2: M_t = M_d + M_f
    mfs, _ = friction_limits_nmm(js, normal)
    limit = static_limit_nmm(js, theta, mfs, np.sign(m_f), f)  # + rod wedging against bending
    inside = np.abs(m_f) <= limit * (1 + tol) + tol
    at_stop = (np.abs(theta) >= js.max_deg - 1e-9) & (m_f * theta > 0)
    return inside | at_stop


def test_rod_moment_zero_in_clearance_and_inverse_roundtrip():
    js = joint_set_from_params(P, [1] * 5)
    th = np.array([0.0, 0.5 * P.clearance_deg, P.clearance_deg, -3.0, 12.0])
    m = rod_moment_nmm(js, th)
    assert np.all(m[:3] == 0.0)
    assert m[3] < 0 < m[4]
    back = theta_from_rod_moment(js, m, np.full(5, 0.3))
    np.testing.assert_allclose(back[3:], th[3:], atol=1e-9)
    assert back[0] == 0.3  # balanced anywhere inside the clearance: stays put


def test_rod_energy_is_the_integral_of_the_moment():
    js = joint_set_from_params(P, [1])
    th = np.linspace(-18, 18, 721)
    e = np.array([rod_energy_nmm(js, np.array([t]))[0] for t in th])
    m = np.array([rod_moment_nmm(js, np.array([t]))[0] for t in th])
    np.testing.assert_allclose(np.gradient(e, th), m, atol=0.05 * np.abs(m).max() / 10)


def test_rod_engages_gradually():
    p = P.with_values(engage_deg=4.0)
    js = joint_set_from_params(p, [1])
    th = np.linspace(p.clearance_deg, p.clearance_deg + 8, 81)
    k = np.gradient(np.array([rod_moment_nmm(js, np.array([t]))[0] for t in th]), th)
    assert k[1] < 0.2 * p.rod_k_nmm_per_deg  # soft right after the clearance
    assert np.all(np.diff(k[:35]) > 0)  # stiffening while engaging
    assert k[-1] == pytest.approx(p.rod_k_nmm_per_deg, rel=1e-3)


@pytest.mark.parametrize("p", [P, PLAIN], ids=["shipped", "break-loose-off"])
def test_below_breakaway_a_joint_does_not_move(p):
    """The onset is ``b M_f,max`` for the shipped twin (``b`` 1.3) and ``M_f,max`` without
    break-loose: the straight joint holds just below either, whichever the parameters say."""
    js = joint_set_from_params(p, [3])
    tl = 400.0
    # the T_s at which a (T_s - T_l) equals each joint's static limit (straight joint)
    ts_break = _onset_ts_g(js, tl)
    res = theta_from_history(js, np.array([[tl, tl], [tl, ts_break.min() * 0.995]]))
    assert np.all(res.theta_deg == 0.0)
    res = theta_from_history(js, np.array([[tl, tl], [tl, ts_break.max() * 0.995]]))
    moved = res.theta_deg > 0
    np.testing.assert_array_equal(moved, ts_break < ts_break.max() * 0.995)
    reg = regimes_from_state(js, res.theta_deg, res.m_t, res.normal_n, res.slipped)
    assert reg[int(np.argmax(ts_break))] == "quasi-static"  # at its limit band, not moving
    res = theta_from_history(js, np.array([[tl, tl], [tl, ts_break.max() * 1.01]]))
    assert np.all(res.theta_deg > p.clearance_deg)


def test_static_regime_well_below_the_limit():
    js = joint_set_from_params(P, [1])
    res = theta_from_history(js, np.array([[300.0, 300.0], [300.0, 320.0]]))
    assert np.all(res.theta_deg == 0.0) and not res.slipped.any()  # 20 g above T_l: stuck
    assert regimes_from_state(js, res.theta_deg, res.m_t, res.normal_n, res.slipped) == ["static"]


SEATED = P.with_values(seat_ratio=0.8, seat_g=150.0, seat_scale=(1.0, 0.5, -0.9, -0.5, 1.5, 2.0))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("p", [P, SEATED], ids=["shipped", "seating"])
def test_equilibrium_holds_at_every_state_of_random_histories(seed, p):
    rng = np.random.default_rng(seed)
    sc = scatter_from_noise(DEFAULT_NOISE, rng, 3)
    js = joint_set_from_params(p, [3], friction_mult=sc.friction, rod_mult=sc.rod,
                               clearance_mult=sc.clearance)
    theta = np.zeros(3)
    tl = 300.0
    for _ in range(150):
        tl = float(np.clip(tl + rng.normal(0, 40), 50, 1200))
        ts = float(rng.uniform(0, 3500))
        res = step_joints(js, theta, np.full(3, tl), np.full(3, ts), bool(rng.integers(2)))
        theta = res.theta_deg
        assert _equilibrium_ok(js, theta, res.m_t, res.normal_n).all()
        assert np.all(np.abs(theta) <= P.max_bend_deg + 1e-12)


def test_stop_holds_under_any_load():
    js = joint_set_from_params(P, [2])
    res = theta_from_history(js, np.array([[100.0, 100.0], [100.0, 9000.0]]), step_g=20.0)
    assert np.all(res.theta_deg == P.max_bend_deg)
    assert regimes_from_state(js, res.theta_deg, res.m_t, res.normal_n, res.slipped) == ["stop"] * 2


def test_settle_is_idempotent():
    js = joint_set_from_params(P, [1] * 4)
    m_t, n = joint_loads(js, np.full(4, 500.0), np.array([600.0, 900.0, 1500.0, 2500.0]))
    th, slipped = settle(js, np.zeros(4), m_t, n)
    assert slipped[1:].all()
    th2, slipped2 = settle(js, th, m_t, n)
    np.testing.assert_array_equal(th, th2)
    assert not slipped2.any()


@pytest.mark.parametrize("p", [P, PLAIN], ids=["shipped", "break-loose-off"])
def test_step_load_overshoots_the_slow_ramp(p):
    """Just past the onset (``b M_f,max`` for the shipped twin: the plain-friction onset the
    test used before lies below it, where neither load moves the joint)."""
    js = joint_set_from_params(p, [1])
    tl = 200.0
    ts = 1.03 * _onset_ts_g(js, tl)[0]  # just past onset
    slow = theta_from_history(js, np.array([[tl, tl], [tl, ts]])).theta_deg[0]
    step = step_load_theta_deg(js, tl, ts).theta_deg[0]
    damped = step_load_theta_deg(js, tl, ts, overshoot=0.0).theta_deg[0]
    assert step > slow + 1.0
    assert damped == pytest.approx(slow, abs=0.3)


def test_params_reject_friction_arm_beyond_tendon_arm():
    with pytest.raises(ValueError, match="must be below the tendon arm"):
        TwinParams(friction_radius_mm=19.0, mu_static=0.5, arm_mm=8.5)


def test_seating_scales_the_rod_moment_by_the_antagonist_tension():
    js = joint_set_from_params(SEATED, [1, 3])  # unit; distal, middle, proximal of 3
    s = SEATED.seat_ratio * np.array([1.0, -0.5, 1.5, 2.0])
    np.testing.assert_array_equal(js.seat_ratio, s)
    th = np.full(4, 14.0)
    for tl, ts in ((100.0, 900.0), (900.0, 100.0), (400.0, 400.0)):
        m_t, n = joint_loads(js, np.full(4, tl), np.full(4, ts))
        f = seat_factor(js, m_t, n)
        want = 1.0 + s * np.exp(-min(tl, ts) / SEATED.seat_g)  # the lower tension seats
        np.testing.assert_allclose(f, want, rtol=1e-12)
        np.testing.assert_allclose(rod_moment_nmm(js, th, f), want * rod_moment_nmm(js, th))
        np.testing.assert_allclose(wedge_moment_nmm(js, th, f), want * wedge_moment_nmm(js, th))
        back = theta_from_rod_moment(js, rod_moment_nmm(js, th, f), th, False, f)
        np.testing.assert_allclose(back, th, atol=1e-9)
    # seated (high antagonist tension): the factor tends to 1; no seating: no factor at all
    m_t, n = joint_loads(js, np.full(4, 5000.0), np.full(4, 5200.0))
    np.testing.assert_allclose(seat_factor(js, m_t, n), 1.0, atol=1e-12)
    assert seat_factor(joint_set_from_params(P.with_values(seat_ratio=0.0), [1]), m_t[:1],
                       n[:1]) is None


def test_seating_makes_low_tension_bending_stiffer():
    # the same angle needs more T_s above T_l at low T_l than without seating
    base = P.with_values(seat_ratio=0.0)
    one = P.with_values(seat_ratio=1.0, seat_g=100.0, seat_scale=(1.0,) * 6)
    for tl, more in ((100.0, True), (2000.0, False)):
        hist = np.array([[tl, tl], [tl, tl * 1.6 + 700.0]])
        a = theta_from_history(joint_set_from_params(base, [1]), hist).theta_deg[0]
        b = theta_from_history(joint_set_from_params(one, [1]), hist).theta_deg[0]
        assert (a - b > 1.0) if more else abs(a - b) < 0.5


def test_params_reject_a_seating_that_removes_the_rod_stiffness():
    with pytest.raises(ValueError, match="seat_ratio\\*seat_scale = -1.2 must be above -1"):
        P.with_values(seat_ratio=1.2, seat_scale=(1.0, -1.0, 1.0, 1.0, 1.0, 1.0))
    with pytest.raises(ValueError, match="seat_scale=.* must be 6 factors in -10..10"):
        P.with_values(seat_scale=(1.0, -11.0, 1.0, 1.0, 1.0, 1.0))


#: Break-loose friction on: a joint at rest sticks up to 1.6 M_f,max before its first slip
#: (the shipped twin's 1.3 raised, so the first slip stands out from the later ones).
LOOSE = P.with_values(breakaway_ratio=1.6, kinetic_ratio=0.85)


def test_a_joint_at_rest_holds_up_to_the_break_loose_limit_then_slides_kinetically():
    js = joint_set_from_params(LOOSE, [1] * 3)
    plain = joint_set_from_params(LOOSE.with_values(breakaway_ratio=1.0), [1] * 3)
    normal = np.full(3, 1200.0 * 9.80665e-3)
    mfs, mfk = friction_limits_nmm(js, normal)
    m_t = mfs * np.array([1.2, 1.55, 1.65])  # out of balance at theta = 0 (no rod moment)
    th, slipped = settle(js, np.zeros(3), m_t, normal)
    np.testing.assert_array_equal(slipped, [False, False, True])  # b M_f,max = 1.6 M_f,max
    assert th[0] == th[1] == 0.0
    # it lands on the kinetic balance M_d(theta) = M_t - k M_f,max, as any slip does (the rod
    # moment scaled by the shipped rod seating's factor at these tensions)
    seat = seat_factor(js, m_t, normal)
    assert seat is not None and np.all(seat > 1.0)
    np.testing.assert_allclose(rod_moment_nmm(js, th, seat)[2], m_t[2] - mfk[2], rtol=1e-12)
    # without break-loose (b = 1) the first two slip as well
    assert settle(plain, np.zeros(3), m_t, normal)[1].all()


def test_after_its_first_slip_a_joint_sticks_only_up_to_the_plain_limit():
    js = joint_set_from_params(LOOSE, [1])
    normal = np.array([1200.0 * 9.80665e-3])
    mfs, _ = friction_limits_nmm(js, normal)
    th0 = np.array([js.clear_deg[0] + 0.5])  # a joint that has slipped: |theta| > theta_c
    m_t = rod_moment_nmm(js, th0) + 1.2 * mfs
    assert settle(js, th0, m_t, normal)[1][0]
    assert static_limit_nmm(js, th0, mfs, np.ones(1))[0] == mfs[0]
    assert static_limit_nmm(js, np.zeros(1), mfs, np.ones(1))[0] == 1.6 * mfs[0]


def test_first_breakaway_is_larger_than_the_later_slips_on_a_slow_ramp():
    # on a 1 g ramp: the out-of-balance moment at each slip, before it, is b M_f,max for the
    # first slip and M_f,max (plus the wedging) for every later one; the first jump is larger.
    # The rod and wedging moments carry the seating factor of the shipped parameters; the
    # shipped b = 1.3 is checked as well.
    tl = 400.0
    for p, first_ratio in ((LOOSE, 1.6), (LOOSE.with_values(breakaway_ratio=1.0), 1.0),
                           (P, 1.3)):
        js = joint_set_from_params(p, [1])
        theta, ratios, jumps = np.zeros(1), [], []
        for ts in np.arange(tl, tl + 1400.0, 1.0):
            m_t, normal = joint_loads(js, np.full(1, tl), np.full(1, ts))
            new, slipped = settle(js, theta, m_t, normal)
            if slipped[0]:
                mfs, _ = friction_limits_nmm(js, normal)
                seat = seat_factor(js, m_t, normal)
                d = m_t - rod_moment_nmm(js, theta, seat) - wedge_moment_nmm(js, theta, seat)
                ratios.append(float(d[0] / mfs[0]))
                jumps.append(float(new[0] - theta[0]))
            theta = new
        assert len(ratios) > 5
        assert ratios[0] == pytest.approx(first_ratio, abs=0.01)
        np.testing.assert_allclose(ratios[1:], 1.0, atol=0.01)
        if first_ratio > 1:
            assert jumps[0] > 1.5 * max(jumps[1:])


def test_params_refuse_a_break_loose_ratio_out_of_range_in_one_line():
    for kw, msg in (({"breakaway_ratio": 0.9}, r"breakaway_ratio=0.9 is outside 1..4"),
                    ({"breakaway_ratio": 3.9, "friction_radius_mm": 8.0},
                     r"break-loose friction arm .* = 8.74 mm must be below the tendon arm 8.5")):
        with pytest.raises(ValueError, match=msg) as err:
            TwinParams(**kw)
        assert "\n" not in str(err.value)


def test_break_loose_off_is_no_operation_at_all():
    # b = 1 (off; shipped until the twin was re-calibrated): the limit is the very array passed
    # in, for straight joints too, so every path computes what it computed before the rule
    # existed
    js = joint_set_from_params(PLAIN, [1, 2])
    assert PLAIN.breakaway_ratio == 1.0 and not js.breaks_loose
    mfs = np.array([1.0, 2.0, 3.0])
    assert breakaway_limit_nmm(js, np.zeros(3), mfs) is mfs
    # the shipped twin breaks loose at b = 1.3, straight joints only
    shipped = joint_set_from_params(P, [1, 2])
    assert P.breakaway_ratio == 1.3 and shipped.breaks_loose
    np.testing.assert_array_equal(breakaway_limit_nmm(shipped, np.array([0.0, 2.0, 0.0]), mfs),
                                  [1.3 * 1.0, 2.0, 1.3 * 3.0])
    on = joint_set_from_params(LOOSE, [1, 2])
    np.testing.assert_array_equal(breakaway_limit_nmm(on, np.array([0.0, 2.0, -0.0]), mfs),
                                  [1.6 * 1.0, 2.0, 1.6 * 3.0])
