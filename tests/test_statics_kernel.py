"""Tests of the level kernel (``bendmap.statics.kernel.LevelKernel``) on hand-made curves."""

import numpy as np
import pytest

from _hand_curves import line, square
from bendmap.statics.kernel import LevelKernel
from bendmap.statics.levels import blend_levels


@pytest.fixture(scope="module")
def lines():
    """Level 100 g: T_s = 100 + 10 theta; level 200 g: T_s = 300 + 20 theta; both on [2, 10]."""
    return LevelKernel([100.0, 200.0], [line(100.0, 10.0, 2.0, 10.0),
                                        line(300.0, 20.0, 2.0, 10.0)])


def test_level_values_and_blend_by_hand(lines):
    th = np.array([2.0, 5.0, 10.0])
    j0, j1 = np.zeros(3, dtype=np.intp), np.ones(3, dtype=np.intp)
    np.testing.assert_allclose(lines.level_ts(j0, th), [120.0, 150.0, 200.0])
    np.testing.assert_allclose(lines.level_ts(j1, th), [340.0, 400.0, 500.0])
    j, w = lines.interval(np.array([150.0, 175.0]))
    assert j.tolist() == [0, 0] and w.tolist() == [0.5, 0.75]
    # halfway: (100 + 10 th + 300 + 20 th) / 2 = 200 + 15 th
    np.testing.assert_allclose(lines.blend_ts(j0, np.full(3, 0.5), th), 200.0 + 15.0 * th)
    ts, dts = lines.blend_ts_dts(j0, np.full(3, 0.75), th)
    np.testing.assert_allclose(dts, 17.5)  # 10 + 0.75 * (20 - 10)
    assert lines.blend_ts_scalar(0, 0.5, 5.0) == pytest.approx(275.0, abs=1e-12)


def test_interval_outside_the_levels_extrapolates_the_end_interval(lines):
    j, w = lines.interval(np.array([50.0, 250.0]))
    assert j.tolist() == [0, 0] and w.tolist() == [-0.5, 1.5]
    assert lines.interval_scalar(50.0) == (0, -0.5)
    np.testing.assert_allclose(blend_levels(j, w, np.array([1.0, 3.0])), [0.0, 4.0])


def test_extension_beyond_the_range_is_the_tangent_line():
    k = LevelKernel([100.0, 200.0], [square(1.0, 3.0), square(1.0, 3.0)])
    j = np.zeros(4, dtype=np.intp)
    th = np.array([0.0, 2.0, 3.0, 4.0])
    # inside: theta^2; beyond 3: 9 + 6 (theta - 3); below 1: 1 + 2 (theta - 1)
    np.testing.assert_allclose(k.level_ts(j, th), [-1.0, 4.0, 9.0, 15.0], atol=1e-12)
    ts, dts = k.level_ts_dts(j, th)
    np.testing.assert_allclose(dts, [2.0, 4.0, 6.0, 6.0], atol=1e-12)
    assert k.level_ts_scalar(0, 4.0) == pytest.approx(15.0, abs=1e-12)
    assert k.level_ts_dts_scalar(0, 0.0) == pytest.approx((-1.0, 2.0), abs=1e-12)


def test_solve_is_the_inverse_of_the_blend(lines):
    rng = np.random.default_rng(3)
    th = rng.uniform(2.0, 10.0, 200)
    w = rng.uniform(0.0, 1.0, 200)
    j = np.zeros(200, dtype=np.intp)
    ts = lines.blend_ts(j, w, th)
    lo, hi = np.full(200, 2.0), np.full(200, 10.0)
    np.testing.assert_allclose(lines.solve_theta(j, w, ts, lo, hi), th, atol=1e-9)
    np.testing.assert_allclose(lines.solve_theta_safe(j, w, ts, lo, hi), th, atol=1e-9)
    scalar = [lines.solve_theta_scalar(0, float(a), float(b), 2.0, 10.0)
              for a, b in zip(w, ts, strict=True)]
    np.testing.assert_allclose(scalar, th, atol=1e-9)


def test_solve_stays_in_its_bracket_and_uses_the_curved_levels():
    k = LevelKernel([100.0, 300.0], [square(1.0, 3.0), line(0.0, 3.0, 1.0, 3.0)])
    # w = 0.5: T_s = (theta^2 + 3 theta) / 2 = 5 at theta = 2 (by hand)
    j, w = np.zeros(1, dtype=np.intp), np.full(1, 0.5)
    assert k.solve_theta(j, w, np.array([5.0]), np.array([1.0]), np.array([3.0]))[0] \
        == pytest.approx(2.0, abs=1e-10)
    # a T_s above the bracket's top gives its upper end, never a point outside it
    x = k.solve_theta_safe(j, w, np.array([50.0]), np.array([1.0]), np.array([3.0]))[0]
    assert 1.0 <= x <= 3.0


def test_arrays_are_read_only(lines):
    for a in (lines.levels_g, lines.cen, lines.scl, lines.brk, lines.coef, lines.dcoef):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 0.0


def _written_out_level(k, jj, th):
    p = 4 * jj + (th > k.brk[jj, 0]) + (th > k.brk[jj, 1]) + (th > k.brk[jj, 2])
    u = (th - k.cen[p]) * k.scl[p]
    r = k.coef[-1][p]
    for i in range(k.coef.shape[0] - 2, -1, -1):
        r = r * u + k.coef[i][p]
    return r


def test_blend_has_the_bits_of_the_written_out_rule_on_the_reference_map():
    """The batched blend (shifted tables, int8 piece counts) equals the rule written out with
    plain indexing: level index by searchsorted, piece by three comparisons, Horner from the
    highest coefficient, a + w (b - a); bit for bit, inside and outside the ranges."""
    from bendmap.reference import reference_map

    rng = np.random.default_rng(4)
    for um in reference_map().unit_maps[::3]:
        k = um.kernel
        n = 5_000
        tl = rng.uniform(k.levels_g[0] - 50.0, k.levels_g[-1] + 50.0, n)
        tl[::9] = k.levels_g[rng.integers(0, k.n_levels, tl[::9].size)]
        th = rng.uniform(-5.0, 70.0, n)
        th[::7] = k.brk[rng.integers(0, k.n_levels, th[::7].size), rng.integers(0, 3)]
        j, w = k.interval(tl)
        want_j = np.clip(np.searchsorted(k.levels_g, tl, side="right") - 1, 0, k.n_levels - 2)
        np.testing.assert_array_equal(j, want_j)


        a, b = _written_out_level(k, j, th), _written_out_level(k, j + 1, th)
        np.testing.assert_array_equal(k.blend_ts(j, w, th), a + w * (b - a))
        np.testing.assert_array_equal(k.level_ts(j + 1, th), b)
