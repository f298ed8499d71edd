"""The C export against the Python map: 10^5 random queries, feasible and not, compiled with
the system compiler (skipped with the reason when there is none)."""

from __future__ import annotations

import re
import shutil

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.export.build import CExport, compile_shared
from bendmap.export.tables import c_tables_from_map, level_grid, write_c
from bendmap.naming import DIRECTIONS, unit_names
from bendmap.reference import reference_map

HAVE_CC = any(shutil.which(c) for c in ("cc", "gcc"))
needs_cc = pytest.mark.skipif(not HAVE_CC, reason="no C compiler (cc/gcc) on this machine")
N_QUERIES = 100_000


@pytest.fixture(scope="module")
def smap():
    return reference_map()


@pytest.fixture(scope="module")
def exported(smap, tmp_path_factory):
    out = tmp_path_factory.mktemp("cexport")
    paths = write_c(smap, out, table=True, table_points=512)
    if not HAVE_CC:
        pytest.skip("no C compiler (cc/gcc) on this machine")
    lib = compile_shared([paths.source, paths.table], out / "libbendmap.so")
    return paths, CExport(lib)


def _keys(smap):
    return [(i, um) for i, um in enumerate(smap.unit_maps)]


@needs_cc
def test_inverse_matches_python_on_random_queries(smap, exported):
    _, c = exported
    rng = np.random.default_rng(7)
    per = N_QUERIES // len(smap.unit_maps) + 1
    n_feasible = n_infeasible = 0
    for i, um in _keys(smap):
        theta = rng.uniform(-1.0, 21.0, per)
        tl = rng.uniform(50.0, 1050.0, per)
        tl[:5] = [np.nan, 100.0, 1000.0, um.levels_g[3], np.inf]
        theta[:5] = [5.0, 10.0, 10.0, np.nan, 10.0]
        py = um.ts_from_theta(theta, tl, errors="nan")
        codes = um.feasibility(theta, tl)
        ts, status = c.ts_from_theta(i, theta, tl)
        np.testing.assert_array_equal(status, codes)  # same verdict, same reason
        np.testing.assert_array_equal(np.isnan(ts), np.isnan(py))
        ok = ~np.isnan(py)
        assert np.max(np.abs(ts[ok] - py[ok])) <= 0.01
        assert np.max(np.abs(ts[ok] - py[ok])) <= 1e-9 * np.max(np.abs(py[ok]))
        n_feasible += int(ok.sum())
        n_infeasible += int((~ok).sum())
        assert {1, 2, 3} <= set(np.unique(codes).tolist())
    assert n_feasible + n_infeasible >= N_QUERIES and n_infeasible > 0.2 * N_QUERIES


@needs_cc
def test_forward_matches_python_on_random_queries(smap, exported):
    _, c = exported
    rng = np.random.default_rng(8)
    per = N_QUERIES // len(smap.unit_maps) + 1
    for i, um in _keys(smap):
        tl = rng.uniform(50.0, 1050.0, per)
        ts = rng.uniform(0.0, 3500.0, per)
        py = um.theta_from_ts(tl, ts, errors="nan")
        th, status = c.theta_from_ts(i, tl, ts)
        out_of_range = (tl < um.levels_g[0]) | (tl > um.levels_g[-1])
        np.testing.assert_array_equal(status != 0, out_of_range)
        np.testing.assert_array_equal(np.isnan(th), np.isnan(py))
        ok = ~np.isnan(py)
        assert np.max(np.abs(th[ok] - py[ok])) <= 1e-4
        # the random tensions cover the rest region, the branch and saturation
        assert np.any(py[ok] == um.theta_rest_deg[0]) or np.any(py[ok] < um.theta_onset_deg.min())
        assert np.any(np.isclose(py[ok], um.theta_max_deg.max(), atol=1.0))


@needs_cc
def test_chain_forward_and_map_index(smap, exported):
    _, c = exported
    for n in smap.sizes():
        for u, name in enumerate(unit_names(n)):
            m = c.map_index(n, u, 0)
            assert smap.unit_maps[m].unit == name and smap.unit_maps[m].n_units == n
        code, th = c.chain_theta_from_ts(n, 0, 400.0, 900.0)
        py = smap.theta_from_ts(400.0, 900.0, n_units=n)
        assert code == 0
        np.testing.assert_allclose(th, [py[u] for u in unit_names(n)], atol=1e-4)
    assert c.map_index(4, 0, 0) == -1
    assert c.feasibility(99, 10.0, 500.0) == 5  # no such map
    assert c.chain_theta_from_ts(3, 0, 400.0, -1.0)[0] == 6  # negative T_s


@needs_cc
def test_table_stays_within_its_stated_bound(smap, exported):
    paths, c = exported
    rng = np.random.default_rng(9)
    worst_ratio = 0.0
    for i, um in _keys(smap):
        bound = c.table_bound_g(i)
        assert bound == pytest.approx(paths.table_bound_g[i])
        theta = rng.uniform(0.0, 20.0, 3000)
        tl = rng.uniform(um.levels_g[0], um.levels_g[-1], 3000)
        py = um.ts_from_theta(theta, tl, errors="nan")
        for th, t, p in zip(theta, tl, py, strict=True):
            code, v = c.ts_from_theta_table(i, th, t)
            assert (code == 0) == bool(np.isfinite(p))
            if code == 0:
                err = abs(v - p)
                assert err <= bound
                worst_ratio = max(worst_ratio, err / bound)
    assert worst_ratio > 0.01  # the bound is not vacuous
    assert "Interpolation error bound" in paths.table.read_text()


def test_tables_and_grid(smap):
    t = c_tables_from_map(smap)
    assert len(t.map_n) == len(smap.unit_maps) and len(t.tl) == 4 * 0 + sum(
        len(um.levels_g) for um in smap.unit_maps)
    assert t.coef.shape == (len(t.cen), t.nc) and not t.coef.flags.writeable
    for g in range(len(t.tl)):
        th0, h = level_grid(t, g, 1.0, 20.0, 100)
        assert th0 <= 1.0 + 1e-12 and th0 + 99 * h >= 20.0 - 1e-9
        b = t.brk[g, 1]
        if 1.0 < b < 20.0:
            assert abs((b - th0) / h - round((b - th0) / h)) < 1e-9


def test_written_source_is_static_c99(smap, tmp_path):
    paths = write_c(smap, tmp_path, prefix="tdcr")
    src = paths.source.read_text()
    assert "malloc" not in src and "free(" not in src
    assert re.findall(r"#include <(\w+)\.h>", src) == ["math"]
    assert set(re.findall(r"\b(sqrt|pow|exp|log|sin|cos|fabs)\(", src)) == {"fabs"}
    assert "int tdcr_ts_from_theta(" in paths.header.read_text()
    assert f"#define TDCR_N_MAPS {len(smap.unit_maps)}" in paths.header.read_text()
    assert paths.table is None


def test_bad_export_options(smap, tmp_path):
    with pytest.raises(DataError, match="prefix 'Bad-Name' must be a C identifier"):
        write_c(smap, tmp_path, prefix="Bad-Name")
    with pytest.raises(DataError, match="table_points must be in 2..65536, got 1"):
        write_c(smap, tmp_path, table=True, table_points=1)


def test_directions_exported(smap):
    t = c_tables_from_map(smap)
    got = {(int(n), int(u), DIRECTIONS[int(d)]) for n, u, d in zip(t.map_n, t.map_unit, t.map_dir,
                                                                    strict=True)}
    want = {(um.n_units, unit_names(um.n_units).index(um.unit), um.direction)
            for um in smap.unit_maps}
    assert got == want


@needs_cc
@pytest.mark.parametrize("points", [3, 33])
def test_forward_is_right_from_a_coarse_start_grid(smap, tmp_path, points):
    # a coarse start grid leaves more queries to the safeguarded iteration: same answers
    paths = write_c(smap, tmp_path, start_points=points)
    c = CExport(compile_shared([paths.source], tmp_path / "libcoarse.so"))
    rng = np.random.default_rng(3)
    for i, um in _keys(smap):
        tl = rng.uniform(um.levels_g[0], um.levels_g[-1], 2000)
        ts = rng.uniform(0.0, 3500.0, 2000)
        th, status = c.theta_from_ts(i, tl, ts)
        assert not status.any()
        assert np.max(np.abs(th - um.theta_from_ts(tl, ts))) <= 1e-4


@pytest.mark.parametrize("points", [2, 4, 100, 8193])
def test_start_points_must_be_a_power_of_two_plus_one(smap, tmp_path, points):
    with pytest.raises(DataError, match=f"start_points must be 2\\*\\*k \\+ 1 in 3..4097, "
                                        f"got {points}"):
        write_c(smap, tmp_path, start_points=points)


@needs_cc
def test_batched_forward_has_the_one_query_functions_bits(smap, exported):
    """The batch forward runs 8 queries in lockstep; it must return what the one-query C
    function returns, bit for bit and code for code, on every map, for feasible and infeasible
    queries (negative, NaN, outside the levels, saturated) and a batch that is not a multiple
    of 8."""
    _, c = exported
    rng = np.random.default_rng(12)
    n = 2_003
    codes_seen: set[int] = set()
    for i in range(len(smap.unit_maps)):
        tl = rng.uniform(50.0, 1050.0, n)
        ts = rng.uniform(-100.0, 3500.0, n)
        tl[::97], ts[::89], ts[::7] = np.nan, np.inf, 0.0
        th, status = c.theta_from_ts(i, tl, ts)
        one = [c.theta_from_ts_one(i, a, b) for a, b in zip(tl.tolist(), ts.tolist(), strict=True)]
        np.testing.assert_array_equal(status, [s for s, _ in one])
        np.testing.assert_array_equal(th, [t for _, t in one])  # equal, NaN where NaN
        codes_seen |= set(np.unique(status).tolist())
    assert codes_seen == {0, 3, 4, 6}
    th, status = c.theta_from_ts(len(smap.unit_maps), tl, ts)
    assert set(status.tolist()) == {5} and np.isnan(th).all()
