"""The multi-section explorer page: its data, and in headless Chromium its unit angles, section
bends and shape equal SectionsMap.forward's to 1e-9 at slider positions of a 2-section map."""

from __future__ import annotations

import re

import numpy as np
import pytest

from _browser import chromium, needs_browser, needs_node, node_model, page_check
from bendmap.errors import DataError
from bendmap.export.explorer import explorer_data_from_map, explorer_html_from_map
from bendmap.export.explorer_sections import (
    SECTIONS_EXPLORER_FORMAT,
    explorer_data_from_sections_map,
)
from bendmap.export.explorer_sections_script import SECTIONS_MODEL
from bendmap.export.tables import c_tables_from_map
from bendmap.geometry import joint_xy_from_theta
from bendmap.viz.palette import SECTION_COLOURS


@pytest.fixture(scope="module")
def smap(sections2):
    return sections2[1]


@pytest.fixture(scope="module")
def page(sections2_page):
    return sections2_page


def test_data_holds_every_section(smap):
    data = explorer_data_from_map(smap)
    assert data["format"] == SECTIONS_EXPLORER_FORMAT
    assert data["unit_names"][:4] == ["s1.distal", "s1.middle", "s1.proximal", "s2.distal"]
    assert data["arm_mm"] == list(smap.arm_mm) and data["mu"] == smap.mu > 0
    for j, (sec, m) in enumerate(zip(data["sections"], smap.section_maps, strict=True)):
        assert sec["name"] == f"s{j + 1}" and sec["colour"] == SECTION_COLOURS[j]
        t = c_tables_from_map(m)
        np.testing.assert_array_equal(np.asarray(sec["tables"]["coef"]), t.coef)
        assert sec["ranges"]["tl_lo_g"] == m.unit_map(3, "distal").levels_g[0]
    # the proximal section's levels reach the distal tendons' loads
    assert data["sections"][1]["ranges"]["tl_hi_g"] > data["sections"][0]["ranges"]["tl_hi_g"]


def test_page_is_self_contained_and_explains_its_inverse_mode(smap):
    page = explorer_html_from_map(smap)
    assert not re.search(r"https?://|//cdn|<link|\bsrc=|@import|url\(", page, re.I)
    assert page.count("<script") == 2 and not re.search(r"__[A-Z]+__", page)
    assert "Inverse mode: a target bend (the sum of its units' angles) and T<sub>l</sub>\nper section" in page
    assert "gf" not in page.split("<script")[0]  # gram-force is written g


def test_a_map_with_the_calibration_wrap_is_refused(smap):
    import dataclasses

    with pytest.raises(DataError, match="without the calibration-wrap correction"):
        explorer_data_from_sections_map(dataclasses.replace(smap, calibration_wrap=True))


def test_wrong_type_refused():
    with pytest.raises(DataError, match="explorer_data_from_sections_map takes a SectionsMap; "
                       "got dict"):
        explorer_data_from_sections_map({})
    with pytest.raises(DataError, match="explorer takes a statics map or a multi-section map; "
                       "got object"):
        explorer_data_from_map(object())


def _positions(smap, rng):
    """Slider positions: random ones on every section's ranges, the ends, both bend signs."""
    r = [s["ranges"] for s in explorer_data_from_map(smap)["sections"]]
    pos = [([x["tl_lo_g"] for x in r], [0.0, 0.0]),
           ([x["tl_lo_g"] for x in r], [x["ts_hi_g"] for x in r]),
           ([300.0, 600.0], [900.0, 200.0]), ([700.0, 400.0], [100.0, 1500.0])]
    for _ in range(16):
        pos.append(([float(rng.uniform(x["tl_lo_g"], 0.5 * (x["tl_lo_g"] + x["tl_hi_g"])))
                     for x in r], [float(rng.uniform(0.0, 0.6 * x["ts_hi_g"])) for x in r]))
    return [{"tl_g": tl, "ts_g": ts} for tl, ts in pos]


@needs_browser
def test_page_matches_sections_forward(smap, page, tmp_path):
    controls = _positions(smap, np.random.default_rng(15))
    out, _ = page_check(page, tmp_path, {"controls": controls})
    got_all = out["controls"]
    assert len(got_all) == len(controls)
    finite = signs = outside = 0
    regimes = set()
    for q, got in zip(controls, got_all, strict=True):
        np.testing.assert_allclose(got["tl_g"], q["tl_g"], rtol=1e-13)
        np.testing.assert_allclose(got["ts_g"], q["ts_g"], rtol=1e-13)
        py = smap.forward(got["tl_g"], got["ts_g"], errors="nan")
        theta = np.array([np.nan if v is None else v for v in got["theta_deg"]])
        np.testing.assert_array_equal(np.isnan(theta), np.isnan(py.theta_deg), err_msg=str(q))
        np.testing.assert_allclose(theta, py.theta_deg, rtol=0, atol=1e-9, err_msg=str(q))
        bends = np.array([np.nan if v is None else v for v in got["section_bend_deg"]])
        np.testing.assert_allclose(bends, py.section_bend_deg, rtol=0, atol=1e-9)
        if np.isfinite(py.theta_deg).all():
            finite += 1
            assert got["code"] == 0
            np.testing.assert_allclose(got["xy"], joint_xy_from_theta(py.theta_deg), rtol=0,
                                       atol=1e-9)
            signs |= 1 if py.section_bend_deg.min() < -1.0 else 0
            signs |= 2 if py.section_bend_deg.max() > 1.0 else 0
            regimes.update(got["regime"])
        else:
            # a joint outside its section's levels (3), and the NaN directions after it (4)
            assert got["code"] in (3, 4) and got["xy"] is None
            outside += 1
    assert finite >= len(controls) - 6 and signs == 3  # bends both ways
    assert outside >= 1  # the page reports it as Python does (NaN)
    assert {"rest", "bending"} <= regimes


@needs_node
def test_script_forward_equals_python(smap):
    """The page's forward (run by node, no page) equals SectionsMap.forward to 1e-9 deg, at
    slider positions and at S-bends whose distal pair moves against its section's side (the
    in-section scaling)."""
    from bendmap.statics.section_chain import ramp_directions

    q = [(p["tl_g"], p["ts_g"]) for p in _positions(smap, np.random.default_rng(15))]
    q += [([700.0, 200.0], [450.0, 1300.0]), ([900.0, 300.0], [500.0, 1500.0])]
    got = node_model(SECTIONS_MODEL, explorer_data_from_sections_map(smap),
                     "Q.map((x) => sectionsForward(x[0], x[1]).theta_deg)", {"Q": q})
    tl, ts = (np.array([x[k] for x in q]) for k in (0, 1))
    theta = np.array([[np.nan if v is None else v for v in row] for row in got])
    py = smap.forward(tl, ts, errors="nan").theta_deg
    np.testing.assert_array_equal(np.isnan(theta), np.isnan(py))
    np.testing.assert_allclose(theta, py, rtol=0, atol=1e-9)
    h = ramp_directions(smap.chain, tl[-2:], ts[-2:])
    assert (h[:, 0] == 1).all() and (ts[-2:, 0] < tl[-2:, 0]).all()  # against s1's side


@needs_browser
def test_page_renders_the_whole_robot(smap, page, tmp_path):
    dom = chromium(tmp_path, "--dump-dom", page.resolve().as_uri()).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert 'data-errors="0"' in body and 'data-ready="1"' in body
    svg = re.search(r'<svg id="shape".*?</svg>', dom, re.S).group(0)
    assert svg.count("<line") == 6 + 1 and svg.count("<circle") == 6 + 1  # 6 units, a tip
    assert svg.count(SECTION_COLOURS[0]) == 3 and svg.count(SECTION_COLOURS[1]) == 3
    assert dom.count("type=\"range\"") == 6  # T_l, T_s and a target bend per section
    inputs = re.findall(r"<input [^>]*>", dom)
    bends = [i for i in inputs if re.search(r'id="bend-\d"', i)]
    assert len(bends) == 2 and all("disabled" in i for i in bends)  # forward mode: off
    assert not any("disabled" in i for i in inputs if re.search(r'id="ts-\d"', i))
    assert re.search(r"s2\.proximal</td><td>-?[0-9.]+</td><td>(bending|rest|at stop)</td>", dom)
    assert re.search(r">s1</td><td>[0-9.]+</td><td>[0-9.]+</td><td>-?[0-9.]+</td>", dom)
