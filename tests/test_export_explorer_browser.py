"""The explorer page in headless Chromium: the angles, regimes, shape and inverse T_s it computes
from its sliders equal the Python map's (StaticsMap.theta_from_ts / ts_from_theta) to 1e-9."""

from __future__ import annotations

import re

import numpy as np
import pytest

from _browser import chromium, needs_browser, page_check
from bendmap.export.explorer import explorer_data_from_map, write_explorer
from bendmap.geometry import joint_xy_from_theta
from bendmap.naming import unit_names
from bendmap.reference import reference_map

pytestmark = needs_browser


@pytest.fixture(scope="module")
def smap():
    return reference_map()


@pytest.fixture(scope="module")
def page(smap, tmp_path_factory):
    return write_explorer(smap, tmp_path_factory.mktemp("explore") / "explore.html")


def _positions(smap, rng):
    """Slider positions on every size and branch: random ones, the ends of each range, the
    rest region, the stop; inverse targets below, inside and above the feasible angles."""
    data = explorer_data_from_map(smap)
    controls = []
    for n in data["sizes"]:
        for d in data["directions"][str(n)]:
            r = data["ranges"][str(n)][d]
            tls = [r["tl_lo_g"], r["tl_hi_g"], *rng.uniform(r["tl_lo_g"], r["tl_hi_g"], 6)]
            tss = [0.0, r["ts_hi_g"], 5.0, *rng.uniform(0.0, r["ts_hi_g"], 5)]
            for tl, ts in zip(tls, tss, strict=True):
                controls.append({"mode": "forward", "n": n, "dir": d, "tl_g": float(tl),
                                 "ts_g": float(ts)})
            for unit in unit_names(n):
                for tl, th in zip(rng.uniform(r["tl_lo_g"], r["tl_hi_g"], 4),
                                  [r["theta_lo_deg"], r["theta_hi_deg"],
                                   *rng.uniform(r["theta_lo_deg"], r["theta_hi_deg"], 2)],
                                  strict=True):
                    controls.append({"mode": "inverse", "n": n, "dir": d, "unit": unit,
                                     "tl_g": float(tl), "theta_deg": float(th)})
    return controls


def _run(page, tmp_path, query):
    return page_check(page, tmp_path, query)[0]


def test_page_matches_python_at_slider_positions(smap, page, tmp_path):
    controls = _positions(smap, np.random.default_rng(15))
    out = _run(page, tmp_path, {"controls": controls})["controls"]
    assert len(out) == len(controls) >= 90
    regimes, inverse_codes = set(), set()
    for q, got in zip(controls, out, strict=True):
        n, d = q["n"], q["dir"]
        # the sliders took the positions (a range input keeps about 15 significant digits);
        # Python is evaluated at the values the page read back from them
        assert got["mode"] == q["mode"] and got["tl_g"] == pytest.approx(q["tl_g"], rel=1e-13)
        if q["mode"] == "inverse":
            th, tl = got["theta_target_deg"], got["tl_g"]
            assert th == pytest.approx(q["theta_deg"], rel=1e-13, abs=1e-13)
            py = smap.ts_from_theta(th, tl, n_units=n, unit=q["unit"], direction=d, errors="nan")
            code = int(smap.feasibility(th, tl, n_units=n, unit=q["unit"], direction=d))
            assert got["inverse"]["code"] == code, q
            inverse_codes.add(code)
            if code:
                assert np.isnan(py) and got["inverse"]["ts_g"] is None
                continue
            assert abs(got["inverse"]["ts_g"] - py) <= 1e-9, q
            assert got["ts_g"] == got["inverse"]["ts_g"]  # the shape is drawn at that T_s
        else:
            assert got["ts_g"] == pytest.approx(q["ts_g"], rel=1e-13)
        py = smap.theta_from_ts(got["tl_g"], got["ts_g"], n_units=n, direction=d)
        theta = np.array([py[u] for u in unit_names(n)])
        np.testing.assert_allclose(got["theta_deg"], theta, rtol=0, atol=1e-9, err_msg=str(q))
        np.testing.assert_allclose(got["xy"], joint_xy_from_theta(theta), rtol=0, atol=1e-9)
        assert got["code"] == 0
        for u, reg in zip(unit_names(n), got["regime"], strict=True):
            um = smap.unit_map(n, u, d)
            lo, hi = um.theta_range_deg(got["tl_g"])
            regimes.add(reg)
            if reg == "bending":
                assert lo - 1e-9 <= py[u] <= hi + 1e-9
            elif reg == "at stop":
                assert py[u] == pytest.approx(hi, abs=1e-9)
            else:
                assert reg == "rest" and py[u] < lo
    assert regimes == {"rest", "bending", "at stop"}
    assert inverse_codes == {0, 1, 2}  # feasible, below the onset, above the largest angle


def test_page_codes_outside_the_sliders(smap, page, tmp_path):
    """The functions behind the sliders give the C export's codes for what no slider reaches."""
    raw = [{"kind": "forward", "n": 2, "dir": "bend", "tl_g": 5000.0, "ts_g": 100.0},
           {"kind": "forward", "n": 2, "dir": "bend", "tl_g": 500.0, "ts_g": -1.0},
           {"kind": "forward", "n": 4, "dir": "bend", "tl_g": 500.0, "ts_g": 100.0},
           {"kind": "inverse", "n": 1, "unit": "unit", "dir": "bend", "theta_deg": 10.0,
            "tl_g": 5000.0},
           {"kind": "inverse", "n": 1, "unit": "unit", "dir": "bend", "theta_deg": None,
            "tl_g": 500.0},
           {"kind": "inverse", "n": 1, "unit": "unit", "dir": "bend", "theta_deg": 10.0,
            "tl_g": 500.0}]
    raw[2]["n"] = 3  # a real size whose query is fine, to compare against
    out = _run(page, tmp_path, {"raw": raw})["raw"]
    assert out[0]["code"] == 3  # T_l outside the levels
    assert out[1]["code"] == 6  # negative T_s
    assert out[2]["code"] == 0 and len(out[2]["units"]) == 3
    assert out[3]["code"] == 3 and out[3]["ts_g"] is None
    assert out[4]["code"] == 4  # not finite
    py = smap.ts_from_theta(10.0, 500.0, n_units=1, unit="unit")
    assert out[5]["code"] == 0 and abs(out[5]["ts_g"] - py) <= 1e-9


def test_page_renders_a_shape(page, tmp_path):
    dom = chromium(tmp_path, "--dump-dom", page.resolve().as_uri()).stdout
    body = re.search(r"<body[^>]*>", dom).group(0)
    assert 'data-errors="0"' in body and 'data-ready="1"' in body
    svg = re.search(r'<svg id="shape".*?</svg>', dom, re.S).group(0)
    assert svg.count("<line") == 3 + 1 and svg.count("<circle") == 3 + 1  # 3 units, a tip
    assert re.search(r"<td>distal</td><td>[0-9.]+</td><td>bending</td>", dom)
