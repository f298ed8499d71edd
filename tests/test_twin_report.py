"""The calibration report writer: the shipped report and parameter file are what it writes."""

import json
import re
from dataclasses import replace
from importlib import resources
from pathlib import Path

import pytest

from bendmap.twin.calibrate import IC_TOLERANCE, VARIANTS, FitResult, error_table, select_model
from bendmap.twin.params import load_twin_params, shipped_twin_params
from bendmap.twin.report import params_equal, report_markdown, write_calibration

P = shipped_twin_params()


def _shipped(name):
    return resources.files("bendmap").joinpath("data", name).read_text("utf-8")


#: The candidate calibrations (not shipped; docs/twin.md says why), kept beside the
#: benchmarks with their reports: rod seating, break-loose friction alone and with seating.
_CANDIDATE = Path(__file__).resolve().parents[1] / "benchmarks" / "data"
_CANDIDATES = ("seating", "breakaway", "breakaway_seating")


def _candidate(tag):
    return lambda name: (_CANDIDATE / name.replace(".", f"_{tag}.", 1)).read_text("utf-8")


def _shipped_results(read=_shipped, params=P):
    """The FitResults of the shipped run, rebuilt from the selection stored beside the params
    (only the selected variant's parameters enter the report)."""
    doc = json.loads(read("twin_params.json"))
    md = read("twin_calibration.md")
    n_starts = int(re.search(r"least squares from (\d+) Halton starts", md).group(1))
    by_name = {v.name: v for v in VARIANTS}
    results = [FitResult(by_name[s["variant"]], params, s["rss"], 0, s["aicc"], s["bic"],
                         s["adequate"], n_starts) for s in doc["selection"]]
    chosen = next(r for r in results if r.variant.name == params.variant)
    return results, chosen


@pytest.mark.parametrize("which", ["shipped", *_CANDIDATES])
def test_report_file_is_what_the_writer_writes(tmp_path, which):
    read = _shipped if which == "shipped" else _candidate(which)
    params = P if which == "shipped" else load_twin_params(
        _CANDIDATE / f"twin_params_{which}.json")
    results, chosen = _shipped_results(read, params)
    assert [tuple(r.variant.free) for r in results] == \
        [tuple(s["free"]) for s in json.loads(read("twin_params.json"))["selection"]]
    refit = tuple(json.loads(read("twin_params.json")).get("refit", ()))
    note = json.loads(read("twin_params.json")).get("refit_note")
    pj, md = write_calibration(results, chosen, tmp_path, refit, note)
    assert (pj.name, md.name) == ("twin_params.json", "twin_calibration.md")
    assert md.read_text("utf-8") == read("twin_calibration.md")
    assert report_markdown(results, chosen, refit, note) == read("twin_calibration.md")
    doc = json.loads(pj.read_text("utf-8"))
    assert doc == json.loads(read("twin_params.json"))
    assert load_twin_params(pj) == params
    assert doc["error_table"] == error_table(params)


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



def test_calibration_logs_every_fit_as_a_progress_step(monkeypatch, caplog):
    import logging

    import bendmap.twin.report as report

    calls = []

    def fake_fit(variant, n_starts, warm=None):
        calls.append(variant.name)
        return FitResult(variant, P, 1.0 + len(calls), 0, -float(len(variant.free)), 0.0,
                         True, n_starts)

    monkeypatch.setattr(report, "fit_variant", fake_fit)
    with caplog.at_level(logging.DEBUG, logger="bendmap.twin.report"):
        report.run_calibration(n_starts=1)
    steps = [r.progress for r in caplog.records if hasattr(r, "progress")]
    assert len(steps) == len(calls) > len(VARIANTS)
    assert steps == [(k + 1, len(calls)) for k in range(len(calls))]
    caplog.clear()
    with caplog.at_level(logging.DEBUG, logger="bendmap.twin.report"):
        report.refit_calibration((VARIANTS[0].name, VARIANTS[-1].name), [], P)
    assert [r.progress for r in caplog.records if hasattr(r, "progress")] == [(1, 2), (2, 2)]
