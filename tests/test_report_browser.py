"""The report in a real headless browser (Debian's chromium): loads without errors, every
figure decodes, a screenshot is taken. Skipped, with the reason, when chromium is absent."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.image import imread

from _browser import chromium as _chromium
from _browser import needs_browser
from _viz_synth import synthetic_sweeps
from bendmap import published
from bendmap.report.document import not_computed, write_report
from bendmap.report.sections import loops_section, onset_section, sweeps_section

pytestmark = needs_browser


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    sweeps = synthetic_sweeps(sizes=(1, 2), n_samples=20)
    sections = [sweeps_section(sweeps), onset_section({1: published.onset_table(1)}),
                loops_section(sweeps), not_computed("Plans", "no planner in this test")]
    return write_report(out, sections)


def test_page_loads_without_errors_and_every_figure_renders(report, tmp_path):
    dom = _chromium(tmp_path, "--dump-dom", report.html.resolve().as_uri()).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert f'data-figures-rendered="{len(report.figures)}"' in body, body
    assert 'data-errors="0"' in body, body
    assert len(report.figures) == 4
    assert "Table 1 analogue: bending onset" in dom
    assert "Not computed: no planner in this test" in dom


def test_screenshot_is_not_blank(report, tmp_path):
    shot = tmp_path / "shot.png"
    _chromium(tmp_path, f"--screenshot={shot}", "--window-size=1280,2400",
              report.html.resolve().as_uri())
    img = imread(shot)
    assert img.shape[:2] == (2400, 1280)
    rgb = img[..., :3]
    assert rgb.std() > 0.05  # text, tables and figures, not a blank page
    # the figures draw coloured curves: both ends of the T_l colormap (viridis) are there,
    # dark violet (T_l = 100 gf) and yellow-green (1000 gf)
    violet = (rgb[..., 2] - rgb[..., 1] > 0.2) & (rgb[..., 0] - rgb[..., 1] > 0.1) & (
        rgb[..., 1] < 0.2)
    yellow = (rgb[..., 1] > 0.7) & (rgb[..., 0] > 0.45) & (rgb[..., 2] < 0.35)
    assert np.count_nonzero(violet) > 50 and np.count_nonzero(yellow) > 50


def test_the_page_markers_catch_a_broken_figure(report, tmp_path):
    page = report.html.read_text().replace(
        "</section>", '<img alt="broken" src="data:image/png;base64,AAAA"></section>', 1)
    bad = tmp_path / "bad.html"
    bad.write_text(page)
    body = re.search(r"<body[^>]*>", _chromium(tmp_path, "--dump-dom", bad.as_uri()).stdout).group(0)
    assert 'data-figures-rendered="failed"' in body and 'data-errors="1"' in body, body


def test_reference_report_renders_in_the_browser(tmp_path):
    """The report on the embedded reference data (validation skipped to keep the test fast;
    the demo runs it): every figure decodes, the published and computed tables are there."""
    from bendmap.pipeline import report_inputs
    from bendmap.report.build import build_sections

    sections = build_sections(report_inputs(skip=("validation",)))
    paths = write_report(tmp_path / "ref", sections)
    dom = _chromium(tmp_path, "--dump-dom", paths.html.resolve().as_uri()).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert f'data-figures-rendered="{len(paths.figures)}"' in body and 'data-errors="0"' in body
    assert len(paths.figures) >= 8  # sweeps and loops x 3 sizes, one plan figure per planner
    for text in ("Table 1 analogue: bending onset", "Table 6 analogue: computed T_s",
                 "Table 7 analogue, planner algorithm1", "published mean R²",
                 "Not computed: skipped on request (--skip validation)"):
        assert text in dom, text
