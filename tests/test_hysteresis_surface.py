"""Tests of the pooled surfaces T_s(theta, T_l) (``bendmap.hysteresis.surface``)."""


import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.hysteresis.surface import SurfaceFit, check_orders, surface_from_points, theta_by_bisection


def _truth(theta, tl):
    """Affine in T_l at a fixed angle, as Eq. 2 with friction ~ normal force makes it."""
    return 100.0 + 20.0 * theta + 0.5 * tl + 0.01 * theta * tl


@pytest.fixture(scope="module")
def exact():
    th, tl = np.meshgrid(np.linspace(2.0, 18.0, 17), np.arange(100.0, 1001.0, 150.0))
    return surface_from_points(th.ravel(), tl.ravel(), _truth(th, tl).ravel())


def test_noise_free_affine_data_give_the_affine_surface(exact):
    assert (exact.theta_order, exact.tl_order) == (1, 1)  # ties go to fewer coefficients
    assert exact.rms_g < 1e-9 and exact.cv_rms_g < 1e-9 and exact.n_samples == 17 * 7
    # off the samples, by hand: 100 + 140 + 166.5 + 23.31
    assert float(exact.ts_g(7.0, 333.0)) == pytest.approx(429.81, abs=1e-8)


def test_theta_from_ts_inverts_and_saturates(exact):
    th = np.linspace(3.0, 17.0, 15)
    tl = np.full(th.shape, 420.0)
    np.testing.assert_allclose(exact.theta_from_ts(tl, exact.ts_g(th, tl), 2.0, 18.0), th,
                               atol=1e-9)
    ends = exact.theta_from_ts([420.0, 420.0], [0.0, 1e6], 2.0, 18.0)
    np.testing.assert_allclose(ends, [2.0, 18.0], atol=1e-9)
    assert float(theta_by_bisection(lambda t, _: t ** 3, 0.0, 8.0, 0.0, 5.0)) == \
        pytest.approx(2.0, abs=1e-12)


def test_noisy_curved_data_pick_a_higher_order_and_beat_the_noise():
    rng = np.random.default_rng(7)
    th, tl = np.meshgrid(np.linspace(2.0, 18.0, 33), np.arange(100.0, 1001.0, 150.0))
    truth = _truth(th, tl) + 0.8 * th ** 3
    noisy = truth + rng.normal(0.0, 2.0, th.shape)
    fit = surface_from_points(th.ravel(), tl.ravel(), noisy.ravel())
    assert fit.theta_order >= 3
    assert 1.5 < fit.rms_g < 2.5  # about the noise (sd 2 g), no more
    assert np.max(np.abs(fit.ts_g(th, tl) - truth)) < 3.0


def test_round_trip_and_read_only(exact):
    back = SurfaceFit.from_dict(exact.to_dict())
    np.testing.assert_array_equal(back.coef, exact.coef)
    assert (back.theta_order, back.tl_order, back.n_samples) == (1, 1, exact.n_samples)
    with pytest.raises(ValueError, match="read-only"):
        exact.coef[0] = 0.0


@pytest.mark.parametrize("call, match", [
    (lambda: check_orders([(0, 1)]), r"surface order \(0, 1\) out of range: theta order 1..7, "
                                     "T_l order 0..3"),
    (lambda: check_orders([]), "at least one \\(theta_order, tl_order\\) pair is needed"),
    (lambda: check_orders(5), "surface orders must be \\(theta_order, tl_order\\) pairs, got 5"),
    (lambda: surface_from_points([1.0, 2.0], [100.0], [1.0, 2.0]),
     r"surface: theta_deg, tl_g and ts_g differ in length \(2, 1, 2\)"),
    (lambda: surface_from_points([1.0, np.nan], [100.0, 200.0], [1.0, 2.0]),
     "surface: samples must be finite"),
    (lambda: SurfaceFit(coef=np.ones(2), theta_order=1, tl_order=1, rms_g=0.0, cv_rms_g=0.0,
                        n_samples=4), r"surface: 2 coefficients do not match orders \(1, 1\)"),
    (lambda: SurfaceFit.from_dict({"coef": [1.0]}), "surface: malformed fit record"),
])
def test_errors(call, match):
    with pytest.raises(DataError, match=match):
        call()


def test_surface_prefers_affine_tl_and_rejects_bad_input():
    th = np.tile(np.linspace(3, 18, 30), 5)
    tl = np.repeat([100.0, 300.0, 500.0, 700.0, 1000.0], 30)
    ts = 5 * th ** 2 + 1.3 * tl + 0.01 * th * tl
    fit = surface_from_points(th, tl, ts)
    assert (fit.theta_order, fit.tl_order) == (2, 1)
    assert fit.cv_rms_g < 1e-6
    with pytest.raises(DataError, match="differ in length"):
        surface_from_points(th, tl[:-1], ts)
    with pytest.raises(DataError, match="NaN or inf"):
        surface_from_points(np.r_[th[:-1], np.nan], tl, ts)
    with pytest.raises(DataError, match=r"surface order \(9, 1\) out of range"):
        surface_from_points(th, tl, ts, orders=((9, 1),))


@pytest.mark.parametrize("p, q", [(5, 1), (3, 2), (1, 0)])
def test_theta_from_ts_on_arrays_has_the_bits_of_the_generic_bisection(p, q, kernel):
    """The prepared bisection (T_l powers once, one design buffer) against
    ``theta_by_bisection`` over ``ts_g``: the same float64 operations, so the same bits
    (each kernel, the conftest fixture)."""
    rng = np.random.default_rng(p * 10 + q)
    coef = np.zeros((p + 1) * (q + 1))
    coef[0], coef[1] = 600.0, 250.0  # increasing in theta on the range
    coef[2:] = rng.normal(0.0, 2.0, coef.size - 2)
    surf = SurfaceFit(coef=coef, theta_order=p, tl_order=q, rms_g=0.0, cv_rms_g=0.0,
                      n_samples=10)
    tl = rng.choice([100.0, 400.0, 1000.0], 257)
    ts = rng.uniform(300.0, 900.0, 257)
    lo, hi = rng.uniform(0.0, 3.0, 257), rng.uniform(15.0, 20.0, 257)
    got = surf.theta_from_ts(tl, ts, lo, hi)
    want = theta_by_bisection(surf.ts_g, tl, ts, lo, hi)
    assert got.shape == (257,) and got.tobytes() == want.tobytes()
    np.testing.assert_allclose(surf.ts_g(got, tl), np.clip(ts, surf.ts_g(lo, tl),
                                                           surf.ts_g(hi, tl)), atol=1e-6)


def test_array_bisection_near_ties_take_the_exact_design(kernel):
    """Targets placed exactly on the surface at a halving's midpoint (Horner cannot tell the
    side there) and the fitted surfaces of the reference map: the bits of the generic
    bisection (each kernel, the conftest fixture)."""
    from bendmap.reference import reference_bendmap

    surf = SurfaceFit(coef=np.array([0.0, 1.0]), theta_order=1, tl_order=0, rms_g=0.0,
                      cv_rms_g=0.0, n_samples=3)
    lo, hi = np.array([0.0, 0.0, 5.0]), np.array([20.0, 20.0, 7.5])
    ts = surf.ts_g(np.array([10.0, 15.0, 6.25]), 400.0)  # each a midpoint of its bisection
    tl = np.full(3, 400.0)
    got = surf.theta_from_ts(tl, ts, lo, hi)
    assert got.tobytes() == theta_by_bisection(surf.ts_g, tl, ts, lo, hi).tobytes()
    for i in range(3):
        one = surf.theta_from_ts(400.0, float(ts[i]), float(lo[i]), float(hi[i]))
        assert one == got[i]
    rng = np.random.default_rng(8)
    hmap, _ = reference_bendmap()
    checked = 0
    for br in hmap.units.values():
        for model in (br.bend, br.release):
            if not isinstance(model, SurfaceFit):
                continue
            tl = rng.uniform(100.0, 1000.0, 300)
            ts = rng.uniform(200.0, 3000.0, 300)
            got = model.theta_from_ts(tl, ts, 0.5, 19.0)
            want = theta_by_bisection(model.ts_g, tl, ts, 0.5, 19.0)
            assert got.tobytes() == want.tobytes()
            for t, f in zip(tl[:40], ts[:40], strict=True):  # one query at a time
                one = model.theta_from_ts(float(t), np.float64(f), np.float64(0.5), 19.0)
                assert np.ndim(one) == 0
                assert one == theta_by_bisection(model.ts_g, float(t), float(f), 0.5, 19.0)
            checked += 1
    assert checked > 0


def test_fewer_halvings_have_the_bits_of_the_generic_bisection_on_every_path(kernel):
    """``halvings=36`` (the studies' fast fit's re-centring residuals): arrays and one query,
    each kernel, the bits of the 36-halving generic bisection, within 20 deg / 2**36 of the
    default 48."""
    rng = np.random.default_rng(36)
    coef = np.array([600.0, 250.0, 3.0, -1.5, 0.8, 0.2])
    surf = SurfaceFit(coef=coef, theta_order=2, tl_order=1, rms_g=0.0, cv_rms_g=0.0,
                      n_samples=10)
    tl = rng.choice([100.0, 400.0, 1000.0], 65)
    ts = rng.uniform(300.0, 900.0, 65)
    lo, hi = rng.uniform(0.0, 3.0, 65), rng.uniform(15.0, 20.0, 65)
    got = surf.theta_from_ts(tl, ts, lo, hi, halvings=36)
    want = theta_by_bisection(surf.ts_g, tl, ts, lo, hi, halvings=36)
    assert got.tobytes() == want.tobytes()
    full = surf.theta_from_ts(tl, ts, lo, hi)
    assert np.max(np.abs(got - full)) <= 20.0 / 2**36 and not np.array_equal(got, full)
    for i in range(0, 65, 8):
        one = surf.theta_from_ts(float(tl[i]), float(ts[i]), float(lo[i]), float(hi[i]),
                                 halvings=36)
        assert one == got[i]
