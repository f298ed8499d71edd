"""The report only renders: it is handed one ReportInputs of computed results, and runs
nothing (no twin, no validation, no planner, no map fit)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from _viz_synth import synthetic_sweeps
from bendmap.errors import DataError
from bendmap.report.build import build_sections
from bendmap.report.inputs import RESULT_FIELDS, ReportInputs

ROOT = Path(__file__).resolve().parents[1]

_NOT_COMPUTED = {k: f"{k} left out in this test" for k in RESULT_FIELDS}


def test_a_missing_result_needs_its_reason():
    with pytest.raises(DataError, match=r"plans was not computed; say why in reasons\['plans'\]"):
        ReportInputs(reasons={k: v for k, v in _NOT_COMPUTED.items() if k != "plans"})
    with pytest.raises(DataError, match="reasons for unknown result.s. fits; valid: sweeps"):
        ReportInputs(reasons={**_NOT_COMPUTED, "fits": "x"})
    sweeps = synthetic_sweeps(sizes=(1,), n_samples=10)
    with pytest.raises(DataError, match=r"sweeps was computed, but reasons\['sweeps'\] says"):
        ReportInputs(sweeps=sweeps, reasons=_NOT_COMPUTED)


def test_every_section_says_why_it_was_not_computed():
    inputs = ReportInputs(reasons=_NOT_COMPUTED)
    with pytest.raises(TypeError):
        inputs.reasons["plans"] = "changed"  # type: ignore[index]
    sections = build_sections(inputs)
    assert [s.status for s in sections] == ["not computed"] * 7
    assert sections[-1].reason == "plans left out in this test"
    assert sections[0].reason == sections[4].reason == "sweeps left out in this test"


_RENDER = r"""
import json, sys
from _planning_fakes import FakeStatics
from _viz_synth import synthetic_sweeps
from bendmap.planning import arc_path
from bendmap.planning.algorithm1 import algorithm1
from bendmap.planning.standard import PlannedPath
from bendmap.report.build import build_sections
from bendmap.report.document import write_report
from bendmap.report.inputs import ReportInputs
from bendmap.validation.result import ValidationResult, ValidationRow
from bendmap.validation.settings import ValidationSettings

rows = tuple(ValidationRow(n_units=1, unit="unit", approach="bend", repetition=0,
                           theta_target_deg=th, tl_g=400.0, ts_g=900.0, branch="bend",
                           theta_start_deg=0.0, theta_measured_deg=th + err,
                           abs_error_deg=abs(err), pct_error=100 * abs(err) / th)
             for th, err in ((8.0, 0.5), (12.0, -1.5)))
result = ValidationResult(n_units=1, method="paper", robot="bench", rows=rows,
                          settings=ValidationSettings(theta_deg=(8.0, 12.0), tl_g=(400.0,)),
                          meta={"seed": 7})
path = arc_path(40.0, 82.3)
inputs = ReportInputs(
    sweeps=synthetic_sweeps(sizes=(1,), n_samples=20), validation=(result,),
    validation_source="a hand-built table",
    plans=(PlannedPath("algorithm1", algorithm1(path, FakeStatics()), path, "test arc"),),
    reasons={"onset_tables": "not in this test", "fit_rows": "not in this test",
             "inverse_ts_g": "not in this test"})
sections = build_sections(inputs)
paths = write_report(sys.argv[1], sections)
loaded = sorted(m for m in sys.modules if m.startswith("bendmap."))
print(json.dumps({"loaded": loaded, "status": [s.status for s in sections],
                  "validation": [list(map(str, r)) for r in sections[5].tables[0].rows],
                  "paragraphs": list(sections[5].paragraphs) + list(sections[6].paragraphs),
                  "captions": [f.caption for s in sections for f in s.figures],
                  "figures": len(paths.figures)}))
"""


def test_rendering_a_hand_built_results_object_runs_nothing(tmp_path):
    """In a fresh interpreter: render every kind of section from hand-built results; neither
    the twin nor the code that computes results (pipeline, validation runs, map fitting,
    plan verification) is imported."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), str(ROOT / "tests")]),
           "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, "-c", _RENDER, str(tmp_path / "out")], env=env,
                          capture_output=True, text=True, check=False, timeout=300)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.splitlines()[-1])
    loaded = set(out["loaded"])
    for module in ("bendmap.twin", "bendmap.twin.robot", "bendmap.pipeline",
                   "bendmap.validation.runs", "bendmap.statics.map", "bendmap.reference"):
        assert module not in loaded, module
    assert "bendmap.report.build" in loaded and "bendmap.viz.results" in loaded
    assert out["status"] == ["ok", "not computed", "not computed", "not computed", "ok", "ok",
                             "ok"]
    (row,) = out["validation"]  # the hand-built errors, summarised, not recomputed
    assert row[:5] == ["1", "bend", "paper", "2", "0"] and float(row[5]) == pytest.approx(1.0)
    assert "bench (seed 7)" in out["paragraphs"][0] and "a hand-built table" in out["paragraphs"][0]
    assert out["paragraphs"][1].startswith("Not verified on a robot")
    assert any("on the test arc (Figure 11 analogue)" in c for c in out["captions"])
    assert out["figures"] == 4  # sweeps, loops, validation and plan figures of n = 1
