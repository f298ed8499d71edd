"""The multi-section explorer's inverse mode: in headless Chromium, the page's T_s of every
section equal SectionsMap.ts_from_section_bend's to 1e-6 g (feasible and infeasible, each of
Python's solve paths), and the inverse mode drives the drawn robot."""

from __future__ import annotations

import numpy as np
import pytest

import bendmap.statics.section_newton as section_newton
import bendmap.statics.sections as sections_module
from _browser import needs_browser, needs_node, node_model, page_check
from bendmap.errors import InfeasibleError
from bendmap.export.explorer_sections import explorer_data_from_sections_map
from bendmap.export.explorer_sections_inverse import SECTIONS_INVERSE
from bendmap.export.explorer_sections_script import SECTIONS_MODEL

#: The documented agreement of the page's T_s with Python's [g] (observed: about 1e-10).
TS_TOL_G = 1e-6

#: (target bends [deg], T_l [g]) of the 2-section test map, covering Python's paths: Newton
#: converges; Newton stalls and the search from its start finds it; only the search from the
#: isolated starts finds it; no T_s reaches the bends (infeasible); the straight robot. On the
#: re-calibrated twin's map no earlier query takes the second path (Newton stalls, the search
#: from its start finds it), and several are now infeasible; the last query takes it.
QUERIES = [
    ([29.7, 17.6], [617.0, 892.0]), ([-17.1, -20.4], [609.0, 183.0]),
    ([22.4, 9.7], [249.0, 784.0]),
    ([25.8, 7.2], [414.0, 825.0]), ([-3.7, 13.2], [734.0, 163.0]),
    ([-29.3, -18.5], [669.0, 300.0]), ([-29.1, 7.7], [745.0, 535.0]),
    ([-17.1, -15.2], [397.0, 493.0]),
    ([7.5, 23.8], [732.0, 319.0]), ([-12.0, 22.4], [154.0, 766.0]), ([80.0, 80.0], [400.0, 400.0]),
    ([0.0, 0.0], [300.0, 300.0]), ([10.6, 13.0], [622.0, 879.0]),
    ([18.3, -14.0], [362.0, 768.0]),
]


@pytest.fixture(scope="module")
def smap(sections2):
    return sections2[1]


@pytest.fixture(scope="module")
def page(sections2_page):
    return sections2_page


def _python(smap, target, tl, monkeypatch):
    """``(status, ts or closest ts, searches tried and whether each found it)``."""
    tried = []
    search = sections_module.search_ts

    def spy(self, *args, **kw):
        found = search(self, *args, **kw)
        tried.append(found is not None)
        return found

    monkeypatch.setattr(sections_module, "search_ts", spy)
    try:
        return "ok", smap.ts_from_section_bend(target, tl).tolist(), tuple(tried)
    except InfeasibleError as exc:
        return "infeasible", list(exc.closest["ts_g"]), tuple(tried)


def _run(page, tmp_path, query):
    return page_check(page, tmp_path, query)[0]


def test_the_script_ports_every_step_of_the_python_inverse():
    for name in ("startTs", "newton", "forwardJacobian", "search", "isolatedStarts", "brentq",
                 "cond2", "solveLinear"):
        assert f"function {name}(" in SECTIONS_INVERSE
    # the constants of bendmap.statics.section_newton, as the page declares them
    assert (f"INV_ITER = {section_newton.MAX_ITER}, MAX_STEP_G = {section_newton.MAX_STEP_G!r}, "
            f"MIN_SLOPE = {section_newton.MIN_SLOPE!r}, BEND_TOL_DEG = 1e-5") in SECTIONS_INVERSE


def _check_inverse(smap, got_all, monkeypatch):
    """The page's answers to :data:`QUERIES` against Python's, each of its solve paths."""
    paths = set()
    for (target, tl), got in zip(QUERIES, got_all, strict=True):
        status, ts, tried = _python(smap, target, tl, monkeypatch)
        paths.add((status, tried))
        assert got["status"] == status, (target, tl)
        js = got["ts_g"] if status == "ok" else got["closest_ts_g"]
        np.testing.assert_allclose(js, ts, rtol=0, atol=TS_TOL_G, err_msg=str((target, tl)))
        if status == "ok":
            bends = smap.forward(tl, js).section_bend_deg
            np.testing.assert_allclose(bends, target, rtol=0, atol=1e-5 + 1e-9)
    assert paths == {("ok", ()), ("ok", (True,)), ("ok", (False, True)),
                     ("infeasible", (False, False))}


@needs_browser
def test_page_inverse_equals_python(smap, page, tmp_path, monkeypatch):
    query = {"inverse": [{"target_deg": t, "tl_g": tl} for t, tl in QUERIES]}
    _check_inverse(smap, _run(page, tmp_path, query)["inverse"], monkeypatch)


@needs_node
def test_script_inverse_equals_python(smap, monkeypatch):
    """The same check with the page's model run by node (no page, no browser)."""
    got = node_model(SECTIONS_MODEL, explorer_data_from_sections_map(smap),
                     "Q.map((x) => sectionsInverse(x[0], x[1]))", {"Q": QUERIES})
    _check_inverse(smap, got, monkeypatch)


@needs_browser
def test_inverse_mode_drives_the_robot(smap, page, tmp_path):
    controls = [{"target_deg": [29.7, 17.6], "tl_g": [617.0, 892.0]},
                {"target_deg": [80.0, 80.0], "tl_g": [400.0, 400.0]},
                {"tl_g": [400.0, 400.0], "ts_g": [900.0, 700.0]}]
    ok, bad, fwd = _run(page, tmp_path, {"controls": controls})["controls"]
    assert ok["mode"] == "inverse" and ok["inverse"]["status"] == "ok"
    np.testing.assert_allclose(ok["ts_g"], smap.ts_from_section_bend([29.7, 17.6],
                                                                     [617.0, 892.0]),
                               rtol=0, atol=TS_TOL_G)
    np.testing.assert_allclose(ok["section_bend_deg"], [29.7, 17.6], rtol=0, atol=2e-5)
    assert ok["result_text"].startswith("T") and "(feasible)" in ok["result_text"]
    assert bad["inverse"]["status"] == "infeasible" and bad["result_text"].startswith(
        "infeasible: no T")
    np.testing.assert_array_equal(bad["ts_g"], bad["inverse"]["closest_ts_g"])
    assert fwd["mode"] == "forward" and fwd["inverse"] is None and fwd["ts_g"] == [900.0, 700.0]
