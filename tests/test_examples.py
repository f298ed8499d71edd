"""The scripts in examples/ run and do what they say (small data: seconds each)."""

from __future__ import annotations

import importlib.util
import shutil
from pathlib import Path

import numpy as np
import pytest

from bendmap.reference import reference_map

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _load(name: str):
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_sweeps_to_map(tmp_path, capsys):
    from bendmap.statics.io import load_map

    _load("sweeps_to_map").main(tmp_path / "out")
    smap = load_map(tmp_path / "out" / "map.json")
    assert smap.sizes() == (1,) and float(smap.unit_map(1, "unit").theta_max_deg.max()) <= 19.1
    text = capsys.readouterr().out
    assert "-> theta  8.00 deg" in text and "-> theta 12.00 deg" in text  # inverse, forward
    assert "25 deg: above_max" in text


def test_plan_custom_path(tmp_path, capsys):
    _load("plan_custom_path").main(tmp_path)
    assert (tmp_path / "plan.pdf").read_bytes()[:5] == b"%PDF-"
    text = capsys.readouterr().out
    assert "algorithm1" in text and "reached: rss mean" in text


@pytest.mark.skipif(not (shutil.which("cc") or shutil.which("gcc")),
                    reason="no C compiler (cc or gcc) to build the exported map")
def test_export_to_c(tmp_path):
    ts_c = _load("export_to_c").main(tmp_path)
    py = reference_map().ts_from_theta(np.array([8.0, 12.0, 16.0]), 400.0, n_units=3,
                                       unit="distal")
    np.testing.assert_allclose(ts_c, py, rtol=1e-9)
    assert (tmp_path / "main.c").exists() and (tmp_path / "bendmap_map.h").exists()


def test_commander_reaches_every_target_both_ways(capsys):
    """Up, down, up, each within 1 deg. The way down is to 9 deg: on the re-calibrated twin
    (kinetic ratio 0.81) the release to 10 deg from 14 is held at 11.4 deg (a wider
    releasing band than the reference map's branch; see examples/commander.py)."""
    reached = _load("commander").main()
    assert [t for t, _ in reached] == [8.0, 14.0, 9.0, 12.0]
    assert all(abs(m - t) < 1.0 for t, m in reached)
    text = capsys.readouterr().out
    assert "release" in text and "bend" in text  # down by releasing, up by bending
