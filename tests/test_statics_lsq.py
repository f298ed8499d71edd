"""bendmap.statics.lsq: the batched two-piece designs and residuals keep the bits of the
one-breakpoint computation (the Monte-Carlo rows depend on it, docs/studies.md)."""

import numpy as np
import pytest

from bendmap.statics import lsq


def _design_two_by_vander(theta, lo, b, hi, pl, pr):
    """The two-piece design as first written (numpy.vander per piece, np.where)."""
    left = theta <= b
    cols = np.zeros((theta.size, pl + pr + 1))
    vl = np.vander(lsq.u_from_range(theta, lo, b), pl + 1, increasing=True)
    cols[:, :pl] = np.where(left[:, None], vl[:, 1:] - 1.0, 0.0)
    k = np.arange(pr + 1)
    vr = np.vander(lsq.u_from_range(theta, b, hi), pr + 1, increasing=True)
    cols[:, pl:] = np.where(left[:, None], (-1.0) ** k, vr)
    return cols


def _samples(seed, m=300):
    rng = np.random.default_rng(seed)
    th = np.sort(rng.uniform(0.5, 19.0, m))[rng.permutation(m)]  # unsorted, as sweeps are
    ts = 300.0 + 40.0 * th + 0.8 * th**2 + rng.normal(0.0, 3.0, m)
    return th, ts


@pytest.mark.parametrize("pl, pr", [(5, 5), (3, 4), (1, 2)])
def test_design_two_many_has_the_bits_of_the_vander_design(pl, pr):
    th, _ = _samples(1)
    lo, hi = float(th.min()), float(th.max())
    grid = np.linspace(lo + 2.0, hi - 2.0, 16)
    many = lsq.design_two_many(th, lo, grid, hi, pl, pr)
    assert many.shape == (16, th.size, pl + pr + 1)
    for i, b in enumerate(grid):
        ref = _design_two_by_vander(th, lo, b, hi, pl, pr)
        assert many[i].tobytes() == ref.tobytes()
        assert lsq.design_two(th, lo, b, hi, pl, pr).tobytes() == ref.tobytes()
        assert many[i].flags.c_contiguous


def test_rss_many_has_the_bits_of_one_lstsq_per_breakpoint():
    th, ts = _samples(2, 500)
    lo, hi = float(th.min()), float(th.max())
    grid = np.linspace(lo + 3.0, hi - 3.0, 16)
    x = lsq.design_two_many(th, lo, grid, hi, 5, 5)
    got = lsq.rss_many(x, ts)
    want = [lsq.lstsq(x[i], ts)[1] for i in range(grid.size)]
    assert got.tolist() == want  # exact, not approximate
    assert np.ptp(got) > 0  # the breakpoints do differ


def test_rss_many_falls_back_to_one_by_one_on_a_singular_design():
    th, ts = _samples(3, 40)
    x = np.stack([lsq.design_single(th, th.min(), th.max(), 3)] * 2)
    x[1, :, 2] = x[1, :, 1]  # two equal columns: a singular normal matrix
    with pytest.raises(np.linalg.LinAlgError, match="Singular"):
        np.linalg.solve(x[1].T @ x[1], x[1].T @ ts)
    got = lsq.rss_many(x, ts)
    assert got[0] == lsq.lstsq(x[0], ts)[1]
    assert got[1] == pytest.approx(lsq.lstsq(x[1], ts)[1], rel=1e-9)
    assert np.isfinite(got).all() and got[1] >= got[0] * (1 - 1e-9)


def _non_monotone_problem(p):
    theta = np.linspace(3.0, 19.0, 120)
    y = 800.0 + 30.0 * (theta - 11.0) ** 2 + np.sin(3 * theta) * 5.0  # falls, then rises
    return lsq.design_single(theta, 3.0, 19.0, p), y


@pytest.mark.parametrize("p", [3, 4, 5])
def test_monotone_lstsq_nnls_is_feasible_and_no_worse_than_slsqp(p):
    x, y = _non_monotone_problem(p)
    min_slope = 0.5
    beta, rss = lsq.monotone_lstsq(x, y, p, min_slope=min_slope, solver="nnls")
    _, rss_slsqp = lsq.monotone_lstsq(x, y, p, min_slope=min_slope)
    u = np.linspace(-1.0, 1.0, 129)
    slope = np.polynomial.polynomial.polyval(u, np.polynomial.polynomial.polyder(beta))
    assert slope.min() >= min_slope - 1e-7 * np.abs(slope).max()  # feasible, to rounding
    assert rss <= rss_slsqp * (1 + 1e-7)  # SLSQP never finds less (to its feasibility tolerance)


def test_monotone_lstsq_nnls_keeps_an_already_monotone_fit():
    theta = np.linspace(3.0, 19.0, 60)
    y = 300.0 + 40.0 * theta + 0.5 * theta**2
    x = lsq.design_single(theta, 3.0, 19.0, 3)
    beta, rss = lsq.monotone_lstsq(x, y, 3, min_slope=1.0, solver="nnls")
    free, rss_free = lsq.lstsq(x, y)
    np.testing.assert_allclose(beta, free, rtol=1e-9, atol=1e-9)
    assert rss == pytest.approx(rss_free, abs=1e-6)


def test_monotone_lstsq_nnls_failure_is_none_not_an_exception(monkeypatch):
    import scipy.optimize

    x, y = _non_monotone_problem(4)

    def out_of_iterations(*args, **kwargs):
        raise RuntimeError("Maximum number of iterations reached.")

    monkeypatch.setattr(scipy.optimize, "nnls", out_of_iterations)
    assert lsq.monotone_lstsq(x, y, 4, min_slope=0.5, solver="nnls") is None
    monkeypatch.undo()
    y_bad = y.copy()
    y_bad[3] = np.nan  # non-finite data: NNLS refuses it
    assert lsq.monotone_lstsq(x, y_bad, 4, min_slope=0.5, solver="nnls") is None
