"""Tests of bendmap.statics.fitting: exact recovery, order selection, the two-piece test, monotonicity."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.statics.curve import dts_dtheta_from_curve, ts_from_curve
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.fitting import fit_curve
from bendmap.sweeps.onset import branch_from_sweep

TH = np.linspace(3.0, 19.0, 160)


@pytest.mark.parametrize("coef", [
    [300.0, 40.0, 2.0, 0.1],
    [250.0, 60.0, -1.5, 0.3, -0.01],
    [400.0, 35.0, 1.0, 0.2, -0.02, 0.001],
])
def test_exact_recovery_of_polynomial_data(coef):
    p = np.polynomial.Polynomial(coef)
    fit = fit_curve(TH, p(TH), FitSettings(orders=(len(coef) - 1,), piecewise=False))
    probe = np.linspace(3.0, 19.0, 33)
    np.testing.assert_allclose(ts_from_curve(fit, probe), p(probe), rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(dts_dtheta_from_curve(fit, probe), p.deriv()(probe), rtol=1e-8,
                               atol=1e-8)
    assert fit.r2 == pytest.approx(1.0, abs=1e-12)
    assert fit.orders == (len(coef) - 1,) and fit.breakpoint_deg is None
    assert (fit.theta_min_deg, fit.theta_max_deg) == (3.0, 19.0)


@pytest.mark.parametrize("criterion", ["aicc", "bic", "cv"])
def test_criterion_picks_the_true_order_from_noisy_data(criterion):
    rng = np.random.default_rng(13)
    st = FitSettings(criterion=criterion, piecewise=False)
    cubic = np.polynomial.Polynomial([300.0, 40.0, 2.0, 0.1])
    fit3 = fit_curve(TH, cubic(TH) + rng.normal(0, 3.0, TH.size), st)
    assert fit3.orders == (3,)
    quintic = np.polynomial.Polynomial.fromroots([2.0, 6.0, 10.0, 14.0, 18.0])
    y5 = 1000.0 + 40.0 * TH + 0.02 * quintic(TH)
    fit5 = fit_curve(TH, y5 + rng.normal(0, 3.0, TH.size), st)
    assert fit5.orders == (5,)
    assert fit5.criterion == criterion


def bilinear(th, knee=12.0):
    return 500.0 + 60.0 * (th - 3.0) + 300.0 * np.maximum(th - knee, 0.0)


def test_two_pieces_when_one_polynomial_is_not_adequate():
    rng = np.random.default_rng(2)
    y = bilinear(TH) + rng.normal(0, 4.0, TH.size)
    fit = fit_curve(TH, y)
    assert len(fit.pieces) == 2
    assert fit.breakpoint_deg == pytest.approx(12.0, abs=0.3)
    assert fit.f_test_p < 1e-3
    b = fit.breakpoint_deg
    left, right = ts_from_curve(fit, [b - 1e-9, b + 1e-9])
    assert right == pytest.approx(left, abs=1e-4)  # continuous at the breakpoint
    one = fit_curve(TH, y, FitSettings(piecewise=False))
    assert fit.rmse_g < 0.9 * one.rmse_g
    assert fit.r2 > one.r2


def test_one_piece_when_a_polynomial_is_adequate():
    rng = np.random.default_rng(4)
    y = np.polynomial.Polynomial([300.0, 40.0, 2.0, 0.1])(TH) + rng.normal(0, 4.0, TH.size)
    fit = fit_curve(TH, y)
    assert len(fit.pieces) == 1 and fit.breakpoint_deg is None
    assert fit.f_test_p is not None and fit.f_test_p > 1e-3


def _isotonic(y):
    """Pool-adjacent-violators: the least-squares non-decreasing sequence."""
    blocks = []  # [mean, count]
    for v in y:
        blocks.append([float(v), 1])
        while len(blocks) > 1 and blocks[-2][0] > blocks[-1][0]:
            m2, c2 = blocks.pop()
            m1, c1 = blocks.pop()
            blocks.append([(m1 * c1 + m2 * c2) / (c1 + c2), c1 + c2])
    return np.concatenate([np.full(c, m) for m, c in blocks])


def test_non_monotone_data_get_a_slope_constrained_fit():
    y = 800.0 + 30.0 * (TH - 11.0) ** 2  # falls, then rises: no monotone unconstrained candidate
    fit = fit_curve(TH, y, FitSettings(piecewise=False))
    assert fit.monotone and fit.min_slope_g_per_deg > 0
    # the falling part is flattened, so the fit is worse than the free parabola (R^2 = 1), but
    # close to the best any non-decreasing function can do (isotonic regression, a lower bound)
    rss = float(np.sum((ts_from_curve(fit, TH) - y) ** 2))
    iso = _isotonic(y)
    rss_iso = float(np.sum((iso - y) ** 2))
    assert fit.r2 < 0.99
    assert rss_iso <= rss < 1.5 * rss_iso
    ts = ts_from_curve(fit, TH)
    assert np.all(np.diff(ts) > 0)


def test_non_monotone_fit_is_flagged_when_the_constrained_fit_fails(monkeypatch):
    from bendmap.statics import lsq

    monkeypatch.setattr(lsq, "monotone_lstsq", lambda *a, **k: None)
    y = 800.0 + 30.0 * (TH - 11.0) ** 2
    fit = fit_curve(TH, y, FitSettings(piecewise=False))
    assert not fit.monotone
    assert fit.min_slope_g_per_deg < 0


def test_monotone_candidate_preferred(monkeypatch):
    from bendmap.statics import lsq

    rng = np.random.default_rng(9)
    y = 500.0 + 80.0 * (TH - 3.0) + rng.normal(0, 2.0, TH.size)
    fit = fit_curve(TH, y)
    assert fit.monotone and fit.min_slope_g_per_deg == pytest.approx(80.0, rel=0.1)
    # a quintic wiggle: the free quintic fits to the noise but falls somewhere; a free cubic
    # does not fall, so it is chosen (no slope-constrained fit needed) despite its larger error
    wiggle = 0.02 * np.polynomial.Polynomial.fromroots([4.0, 7.0, 11.0, 15.0, 18.0])(TH)
    y = 500.0 + 20.0 * (TH - 3.0) + wiggle + rng.normal(0, 2.0, TH.size)

    def no_constrained_fit(*a, **k):
        raise AssertionError("the slope-constrained fit is not needed here")

    monkeypatch.setattr(lsq, "monotone_lstsq", lambda *a, **k: None)
    free5 = fit_curve(TH, y, FitSettings(orders=(5,), piecewise=False))
    monkeypatch.setattr(lsq, "monotone_lstsq", no_constrained_fit)
    fit = fit_curve(TH, y, FitSettings(piecewise=False))
    assert not free5.monotone and free5.rmse_g < 3.0  # the best-scoring fit, but it falls
    assert fit.monotone and fit.orders != (5,) and fit.rmse_g > 3 * free5.rmse_g


def test_branch_stops_at_the_stop():
    th = np.r_[np.zeros(5), np.linspace(3, 19, 30), np.full(10, 19.0)]
    sl, top = branch_from_sweep(th, 5, 0.25)
    assert top == 19.0
    assert sl.start == 5 and th[sl.stop - 1] == 19.0 and sl.stop <= 36


def test_bad_fit_input():
    with pytest.raises(DataError, match=r"theta_deg has 3 samples, ts_g 2"):
        fit_curve([1, 2, 3], [1, 2])
    with pytest.raises(DataError, match=r"6 samples; at least 7 are needed for a polynomial "
                                        r"of order 5"):
        fit_curve(np.arange(6.0), np.arange(6.0))
    with pytest.raises(DataError, match="must be finite"):
        fit_curve(np.r_[TH[:-1], np.inf], TH)
    with pytest.raises(DataError, match="spans no range"):
        fit_curve(np.full(20, 5.0), np.arange(20.0))
    with pytest.raises(DataError, match=r"theta range \[5, 4\] deg is empty"):
        fit_curve(TH, TH, theta_range_deg=(5.0, 4.0))


def test_two_piece_search_with_repeated_end_angles_stays_inside_the_range():
    # a noise-free stuck start: many samples at exactly the lower end of the range
    th = np.concatenate([np.full(60, 3.0), np.linspace(3.0, 19.0, 100)])
    ts = 400.0 + 50.0 * (th - 3.0) + 40.0 * np.maximum(th - 11.0, 0.0)
    ts[:60] += np.linspace(0.0, 30.0, 60)  # T_s rising while stuck
    with np.errstate(all="raise"):  # no division by a zero-width piece
        fit = fit_curve(th, ts, FitSettings(piecewise=True), theta_range_deg=(3.0, 19.0))
    assert fit.breakpoint_deg is None or 3.0 < fit.breakpoint_deg < 19.0
    assert np.isfinite(ts_from_curve(fit, np.linspace(3.0, 19.0, 50))).all()


@pytest.mark.parametrize("two_pieces", [False, True])
def test_min_slope_is_the_curve_slope_minimum_to_the_bit(two_pieces):
    """The candidates' slopes are checked in batches (one Horner pass per group): the fitted
    curve's ``min_slope_g_per_deg`` is still exactly the minimum of
    ``dts_dtheta_from_curve`` on the 513-point grid plus the breakpoint."""
    rng = np.random.default_rng(4)
    y = (bilinear(TH) if two_pieces else 400.0 + 30.0 * TH + 0.4 * TH**2) + rng.normal(0, 0.5, TH.size)
    fit = fit_curve(TH, y)
    assert (fit.breakpoint_deg is not None) == two_pieces
    grid = np.linspace(fit.theta_min_deg, fit.theta_max_deg, 513)
    if two_pieces:
        grid = np.union1d(grid, [fit.breakpoint_deg])
    assert fit.min_slope_g_per_deg == float(dts_dtheta_from_curve(fit, grid).min())
    assert fit.monotone == (fit.min_slope_g_per_deg > 0)
