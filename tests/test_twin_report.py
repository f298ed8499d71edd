"""The calibration report writer: the shipped report and parameter file are what it writes."""

import json
import re
from dataclasses import replace
from importlib import resources

from bendmap.twin.calibrate import IC_TOLERANCE, VARIANTS, FitResult, error_table, select_model
from bendmap.twin.params import load_twin_params, shipped_twin_params
from bendmap.twin.report import params_equal, report_markdown, write_calibration

P = shipped_twin_params()


def _shipped(name):
    return resources.files("bendmap").joinpath("data", name).read_text("utf-8")


def _shipped_results():
    """The FitResults of the shipped run, rebuilt from the selection stored beside the params
    (only the selected variant's parameters enter the report)."""
    doc = json.loads(_shipped("twin_params.json"))
    md = _shipped("twin_calibration.md")
    n_starts = int(re.search(r"least squares from (\d+) Halton starts", md).group(1))
    by_name = {v.name: v for v in VARIANTS}
    results = [FitResult(by_name[s["variant"]], P, s["rss"], 0, s["aicc"], s["bic"],
                         s["adequate"], n_starts) for s in doc["selection"]]
    chosen = next(r for r in results if r.variant.name == P.variant)
    return results, chosen


def test_shipped_report_is_what_the_writer_writes(tmp_path):
    results, chosen = _shipped_results()
    assert [tuple(r.variant.free) for r in results] == \
        [tuple(s["free"]) for s in json.loads(_shipped("twin_params.json"))["selection"]]
    refit = tuple(json.loads(_shipped("twin_params.json")).get("refit", ()))
    pj, md = write_calibration(results, chosen, tmp_path, refit)
    assert (pj.name, md.name) == ("twin_params.json", "twin_calibration.md")
    assert md.read_text("utf-8") == _shipped("twin_calibration.md")
    assert report_markdown(results, chosen, refit) == _shipped("twin_calibration.md")
    doc = json.loads(pj.read_text("utf-8"))
    assert doc == json.loads(_shipped("twin_params.json"))
    assert load_twin_params(pj) == P
    assert doc["error_table"] == error_table(P)


def test_selection_rule_on_the_shipped_criteria_keeps_the_shipped_variant():
    results, chosen = _shipped_results()
    assert select_model(results) is chosen
    # the rule: the simplest adequate variant within IC_TOLERANCE of the lowest adequate AICc
    adequate = [r for r in results if r.adequate]
    best = min(r.aicc for r in adequate)
    assert chosen.adequate and chosen.aicc <= best + IC_TOLERANCE
    assert all(len(r.variant.free) >= len(chosen.variant.free) for r in adequate
               if r.aicc <= best + IC_TOLERANCE)


def test_report_marks_exactly_the_chosen_variant():
    results, _ = _shipped_results()
    other = next(r for r in results if r.variant.name != P.variant)
    md = report_markdown(results, other)
    assert md.count("**(selected)**") == 1
    assert f"| {other.variant.name} **(selected)** |" in md
    assert f"## Errors of the selected variant ({other.variant.name})" in md


def test_params_equal_uses_a_relative_tolerance():
    assert params_equal(P, P)
    x = P.friction_radius_mm
    assert params_equal(P, replace(P, friction_radius_mm=x * (1 + 1e-8)))
    assert not params_equal(P, replace(P, friction_radius_mm=x * (1 + 1e-3)))
    assert params_equal(P, replace(P, friction_radius_mm=x * (1 + 1e-3)), rel=1e-2)
    # per-joint tuples are compared element by element
    fs = list(P.friction_scale)
    fs[-1] += 0.01 * max(1.0, abs(fs[-1]))
    assert not params_equal(P, replace(P, friction_scale=tuple(fs)))
    assert not params_equal(P, replace(P, variant="coulomb"))

