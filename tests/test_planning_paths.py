import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.planning.paths import (
    ArcsPath,
    ReferencePath,
    arc_path,
    polyline_path,
    read_path_csv,
    s_curve_path,
    spline_path,
)


def test_arc_closed_form():
    arc = arc_path(40, 82.3)
    assert isinstance(arc, ReferencePath)
    assert arc.length_mm == pytest.approx(40 * math.radians(82.3))
    s = np.array([0.0, 10.0, 40.0])
    expect = np.stack([40 * np.sin(s / 40), 40 * (1 - np.cos(s / 40))], -1)
    np.testing.assert_allclose(arc.xy_from_s(s), expect, atol=1e-12)
    assert arc.xy_from_s(np.zeros((2, 3))).shape == (2, 3, 2)
    down = arc_path(40, -30)
    np.testing.assert_allclose(down.xy_from_s(10.0), expect[1] * [1, -1], atol=1e-12)


def test_s_curve_is_tangent_continuous_and_returns_parallel():
    s = s_curve_path(30, 40)
    end = s.xy_from_s(s.length_mm)
    # symmetric S: end heading is +x again and the endpoint is twice the first arc's end
    first = arc_path(30, 40).xy_from_s(30 * math.radians(40))
    np.testing.assert_allclose(end, 2 * first, atol=1e-9)
    eps = 1e-6
    a, b = s.xy_from_s([s.length_mm - eps, s.length_mm])
    assert abs(math.atan2(b[1] - a[1], b[0] - a[0])) < 1e-5


def test_straight_piece_has_zero_curvature():
    line = ArcsPath([10.0], [0.0])
    np.testing.assert_allclose(line.xy_from_s([0, 2.5, 10]), [[0, 0], [2.5, 0], [10, 0]], atol=1e-12)


def test_polyline_arc_length():
    p = polyline_path([[0, 0], [3, 0], [3, 4]])
    assert p.length_mm == pytest.approx(7.0)
    np.testing.assert_allclose(p.xy_from_s([1.5, 3.0, 5.0]), [[1.5, 0], [3, 0], [3, 2]])
    with pytest.raises(DataError, match=r"the path is 7 mm long; s_mm must be in \[0, 7\], got"):
        p.xy_from_s(8.0)


def test_self_intersection_allowed():
    p = polyline_path([[0, 0], [4, 0], [4, 4], [2, 4], [2, -2]])
    assert p.length_mm == pytest.approx(16.0)


def test_spline_matches_sampled_arc():
    arc = arc_path(40, 82.3)
    pts = arc.xy_from_s(np.linspace(0, arc.length_mm, 25))
    sp = spline_path(pts)
    assert sp.length_mm == pytest.approx(arc.length_mm, abs=1e-3)
    s = np.linspace(0, 55, 12)
    np.testing.assert_allclose(sp.xy_from_s(s), arc.xy_from_s(s), atol=5e-4)


@pytest.mark.parametrize("make, pts, match", [
    (polyline_path, [[0, 0]], "a polyline needs at least 2 points, got 1"),
    (spline_path, [[0, 0], [1, 0]], "a smooth curve needs at least 3 points, got 2"),
    (polyline_path, [[0, 0], [1, 0], [1, 0], [2, 0]], r"point 2: duplicated consecutive point"),
    (polyline_path, [[0, 0], [0, 0]], r"point 1: duplicated consecutive point"),
    (polyline_path, [[1, 0], [2, 0]], r"must start at the insertion point \(0, 0\)"),
    (polyline_path, [[0, 0], [0, 1]], r"must leave the origin along \+x; the first segment heads 90"),
    (polyline_path, [[0, 0], [np.nan, 1]], "points must be finite"),
])
def test_degenerate_points(make, pts, match):
    with pytest.raises(DataError, match=match):
        make(np.asarray(pts, dtype=float))


@pytest.mark.parametrize("args, match", [
    ((0, 30), r"arc radius must be a finite number > 0 mm, got 0"),
    ((40, 0), r"arc angle must be in \(0, 360\] deg .*zero-length path"),
])
def test_degenerate_arcs(args, match):
    with pytest.raises(DataError, match=match):
        arc_path(*args)


def test_zero_length_piece():
    with pytest.raises(DataError, match="length > 0 mm"):
        ArcsPath([0.0], [0.1])


def test_read_path_csv(tmp_path):
    f = tmp_path / "p.csv"
    f.write_text("# a comment\nx_mm,y_mm\n0,0\n3,0\n3,4\n")
    p = read_path_csv(f)
    assert p.length_mm == pytest.approx(7.0)
    sp = read_path_csv(f, kind="spline")
    np.testing.assert_allclose(sp.xy_from_s(sp.length_mm), [3, 4], atol=1e-9)


@pytest.mark.parametrize("text, match", [
    ("x,y\n0,0\n1,0\n", r"p.csv: line 1: columns must be x_mm, y_mm, got x, y"),
    ("x_mm,y_mm\n0,0\n1,zz\n", r"p.csv: line 3: column y_mm: not a number: 'zz'"),
    ("x_mm,y_mm\n0,0\n1,inf\n", r"p.csv: line 3: column y_mm: must be finite"),
    ("x_mm,y_mm\n0,0\n# c\n1,0\n1,0\n", r"p.csv: line 5: duplicated consecutive point"),
    ("x_mm,y_mm\n0,0\n", r"p.csv: a polyline needs at least 2 points, got 1"),
    ("x_mm,y_mm\n0,0\n1\n", r"p.csv: line 3: expected 2 fields"),
    ("", r"p.csv: empty path file"),
])
def test_read_path_csv_errors(tmp_path, text, match):
    f = tmp_path / "p.csv"
    f.write_text(text)
    with pytest.raises(DataError, match=match):
        read_path_csv(f)


def test_read_path_csv_missing_file_and_kind(tmp_path):
    with pytest.raises(DataError, match="cannot read path file"):
        read_path_csv(tmp_path / "nope.csv")
    with pytest.raises(DataError, match="unknown path kind 'bezier'; valid: polyline, spline"):
        read_path_csv(tmp_path / "nope.csv", kind="bezier")
