"""``bendmap plot sections``: a multi-section robot's shape and the composed-vs-isolated
section-bend error (bendmap._cli._plot_sections)."""

from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.image import imread

from bendmap._cli._plot_sections import plot_sections, section_errors_from_files
from bendmap.cli import main
from bendmap.errors import DataError
from bendmap.statics.io_sections import save_sections_map
from bendmap.viz.palette import SECTION_COLOURS
from bendmap.viz.sections import section_xy_from_theta


@pytest.fixture(scope="module")
def map_json(sections2, tmp_path_factory):
    path = tmp_path_factory.mktemp("plot_sections") / "map.json"
    save_sections_map(sections2[1], path)
    return path


def _result(tmp_path, method, n, err):
    """A validate --sections --json document (the fields the figure reads, and others)."""
    path = tmp_path / f"{method}{n}.json"
    path.write_text(json.dumps({"summary": {"mean_abs_error_deg": err, "n_points": 10},
                                "section_summaries": [], "n_sections": n, "method": method,
                                "meta": {}, "rows": []}))
    return str(path)


def _args(**kw):
    base = dict(map=None, map_option=None, sections=None, robot_file=None, tl=None, ts=None,
                validation=None)
    return argparse.Namespace(**{**base, **kw})


def test_the_shape_is_the_maps_forward_each_section_coloured(sections2, map_json):
    desc, smap = sections2
    ax = plot_sections(_args(map=map_json, tl="400", ts="1500,900"))
    theta = smap.forward([400.0, 400.0], [1500.0, 900.0]).theta_deg
    lines = [ln for ln in ax.get_lines() if not ln.get_label().startswith("_")]
    assert [ln.get_label() for ln in lines] == ["s1", "s2"]
    for j, (ln, pts) in enumerate(zip(lines, section_xy_from_theta(desc, theta), strict=True)):
        np.testing.assert_allclose(ln.get_xydata(), pts, atol=1e-12)
        assert ln.get_color() == SECTION_COLOURS[j]
    assert "400/1500, 400/900 g" in ax.get_title()
    plt.close(ax.figure)


def test_errors_per_method_and_size(tmp_path):
    files = [_result(tmp_path, "composed", 2, 1.0), _result(tmp_path, "isolated", 2, 6.5),
             _result(tmp_path, "composed", 3, 1.25)]
    assert section_errors_from_files(files) == {"composed": {2: 1.0, 3: 1.25},
                                                "isolated": {2: 6.5}}
    ax = plot_sections(_args(validation=files))
    heights = sorted(round(p.get_height(), 9) for p in ax.patches if np.isfinite(p.get_height()))
    assert heights == [1.0, 1.25, 6.5]
    plt.close(ax.figure)


def test_both_panels_to_png_and_pdf(map_json, tmp_path, capsys):
    files = [_result(tmp_path, "composed", 2, 1.0), _result(tmp_path, "isolated", 2, 6.5)]
    png, pdf = tmp_path / "f.png", tmp_path / "f.pdf"
    argv = ["plot", "sections", str(map_json), "--tl", "400,500", "--ts", "1500,900",
            "--validation", files[0], "--validation", files[1]]
    assert main([*argv, "-o", str(png)]) == 0
    assert imread(png).shape[1] > 2 * imread(png).shape[0]  # two panels side by side
    assert main([*argv, "-o", str(pdf)]) == 0
    assert pdf.read_bytes().startswith(b"%PDF-")
    assert f"wrote {pdf}" in capsys.readouterr().out


@pytest.mark.parametrize("extra, match", [
    ([], r"give --ts G,G,\.\. \(the shape\) and/or --validation RESULT\.json"),
    (["--tl", "400,400,400", "--ts", "1500,900"],
     r"give --tl G \(one for all\) or 2 values and --ts with 2 values, one per section distal "
     r"first; got 3 and 2"),
    (["--tl", "400", "--ts", "1500,900", "--sections", "3"],
     r"map\.json: a map of 2 sections; --sections is 3"),
])
def test_bad_requests_are_one_line_errors(map_json, tmp_path, capsys, extra, match):
    import re

    assert main(["plot", "sections", str(map_json), *extra, "-o", str(tmp_path / "f.png")]) == 2
    err = capsys.readouterr().err
    assert re.search(match, err) and err.count("\n") == 1
    assert not (tmp_path / "f.png").exists()


def test_bad_validation_files(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"method": "composed", "n_sections": 2, "summary": {}}))
    with pytest.raises(DataError, match=r"bad\.json, field 'summary\.mean_abs_error_deg': bad "
                       r"or missing value None"):
        section_errors_from_files([str(bad)])
    bad.write_text("[1, 2]")
    with pytest.raises(DataError, match=r"bad\.json: expected the JSON object of `bendmap "
                       r"validate --sections S --json`"):
        section_errors_from_files([str(bad)])
    one = _result(tmp_path, "composed", 2, 1.0)
    with pytest.raises(DataError, match=r"method 'composed' at S = 2 is already in"):
        section_errors_from_files([one, one])


def test_a_single_section_map_is_refused(tmp_path, capsys):
    from bendmap.reference import reference_map
    from bendmap.statics.io import save_map

    path = tmp_path / "m1.json"
    save_map(reference_map(), path)
    assert main(["plot", "sections", str(path), "--tl", "400", "--ts", "900",
                 "-o", str(tmp_path / "f.png")]) == 2
    assert "a single-section statics map; plot sections takes a multi-section map" in (
        capsys.readouterr().err)


def test_section_options_are_refused_by_other_kinds(tmp_path, capsys):
    assert main(["plot", "shape", "--sections", "2", "--tl", "400", "--ts", "900",
                 "-o", str(tmp_path / "f.png")]) == 2
    assert "plot shape: --sections only apply to plot sections" in capsys.readouterr().err


def test_without_a_map_the_twin_map_is_fitted_once_then_read_from_the_cache(
        sections2_release, tmp_path, monkeypatch):
    import bendmap.planning.sections_registry as registry

    _, rel = sections2_release
    smap = rel.smap
    fitted = []
    monkeypatch.setenv("BENDMAP_CACHE", str(tmp_path))
    monkeypatch.setattr(registry, "_fit_from_twin",  # the map and its branches, one file
                        lambda desc, smap=None: fitted.append(desc.n_sections) or rel)
    drawn = []
    for _ in range(2):
        ax = plot_sections(_args(sections=2, tl="400", ts="1500,900"))
        drawn.append([ln.get_xydata() for ln in ax.get_lines()
                      if not ln.get_label().startswith("_")])
        plt.close(ax.figure)
    assert fitted == [2]  # the second call read the cache instead of refitting
    assert len(list((tmp_path / "bendmap").glob("sections-map-*.json"))) == 1
    from bendmap.robot import default_robot

    # the map bendmap plan --sections uses: the cached fit with the planning default's wrap
    planning = registry.with_calibration_wrap(smap, registry.PLANNING_CALIBRATION_WRAP)
    theta = planning.forward([400.0, 400.0], [1500.0, 900.0]).theta_deg
    expected = section_xy_from_theta(default_robot(2), theta)
    for run in drawn:
        assert len(run) == 2
        for got, pts in zip(run, expected, strict=True):
            np.testing.assert_allclose(got, pts, atol=1e-12)
