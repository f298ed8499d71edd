"""The validation protocol and its files (its settings: test_validation_settings.py; rows and
summaries: test_validation_result.py)."""

import json
import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.methods import BendmapMethod, PaperMethod, check_method
from bendmap.validation.io import (
    paper_comparison,
    read_result_csv,
    read_result_json,
    render_markdown,
    result_to_dict,
    write_result,
)
from bendmap.validation.protocol import run_validation
from bendmap.validation.settings import ValidationSettings, check_approach
from robot_doubles import ExactBendStatics, FrictionRobot, double_sweeps

FAST = dict(settle_samples=1, window_samples=4)


@pytest.fixture(scope="module")
def coarse_map():
    """A map from coarse, noisy sweeps: its own interpolation error is not negligible."""
    return hysteresis_map_from_sweeps(double_sweeps(2, step_g=40.0, noise_deg=0.08, seed=3))


def test_noise_free_errors_are_the_maps_own_prediction_error(coarse_map):
    robot = FrictionRobot(2)
    res = run_validation(robot, BendmapMethod(coarse_map),
                         ValidationSettings(approach="mixed", **FAST))
    assert len(res.rows) == 2 * 9 * 2 and all(r.status == "ok" for r in res.rows)
    assert repr(res) == (f"ValidationResult(n_units=2, method='bendmap', robot={res.robot!r}, "
                         "approach='mixed', rows=36)")
    assert len(repr(BendmapMethod(coarse_map))) < 400  # the maps inside are summarised
    truth = FrictionRobot(2)
    for r in res.rows:
        i = truth.unit_names.index(r.unit)
        exact = truth._inv(truth.ts_bend if r.approach == "bend" else truth.ts_release,
                           r.ts_g, r.tl_g, truth.k[i])
        # the protocol adds nothing: measured error == the map's interpolation error
        assert r.abs_error_deg == pytest.approx(abs(exact - r.theta_target_deg), abs=1e-6)
    floor = res.summary()["mean_abs_error_deg"]
    assert 1e-4 < floor < 0.1
    noisy = run_validation(FrictionRobot(2, noise_deg=0.3, seed=5), BendmapMethod(coarse_map),
                           ValidationSettings(approach="mixed", settle_samples=0,
                                              window_samples=1))
    assert noisy.summary()["mean_abs_error_deg"] > 2 * floor


def test_paper_method_sticks_when_approaching_from_above():
    robot = FrictionRobot(1)
    hmap = hysteresis_map_from_sweeps(double_sweeps(1))
    s = ValidationSettings(approach="release", **FAST)
    paper = run_validation(robot, PaperMethod(ExactBendStatics(robot)), s)
    ours = run_validation(FrictionRobot(1), BendmapMethod(hmap), s)
    assert paper.summary()["mean_abs_error_deg"] > 1.0
    assert ours.summary()["mean_abs_error_deg"] < 1e-3
    assert {r.branch for r in paper.rows} == {"bend"}
    assert {r.branch for r in ours.rows} == {"release"}
    # the release trials started above the target
    assert all(r.theta_start_deg > r.theta_target_deg + 2.0 for r in ours.rows)
    bend = run_validation(FrictionRobot(1), PaperMethod(ExactBendStatics(robot)),
                          ValidationSettings(**FAST))
    assert bend.summary()["mean_abs_error_deg"] < 1e-6


def test_protocol_sequence_settle_and_window():
    robot = FrictionRobot(1)
    slept = []
    hmap = hysteresis_map_from_sweeps(double_sweeps(1))
    run_validation(robot, BendmapMethod(hmap),
                   ValidationSettings(theta_deg=(10,), tl_g=(400,), settle_s=1.5,
                                      settle_samples=3, window_samples=7),
                   sleep=slept.append)
    calls = robot.calls[1:]  # the constructor relaxes once
    assert calls[0] == ("relax",)
    assert calls[1][:3] == ("apply", 400.0, 400.0)
    assert calls[2][0] == "apply" and calls[2][2] > 400.0
    assert calls[3:] == [("measure", 3), ("measure", 7)]
    assert slept == [1.5]


def test_points_not_commanded_are_recorded_not_dropped():
    robot = FrictionRobot(1)
    res = run_validation(robot, PaperMethod(ExactBendStatics(robot)),
                         ValidationSettings(theta_deg=(10.0, 19.0), tl_g=(400.0,), **FAST))
    assert [r.status for r in res.rows] == ["ok", "above_max"]
    assert math.isnan(res.rows[1].theta_measured_deg)
    summ = res.summary()
    assert summ["n_points"] == 1 and summ["n_not_commanded"] == 1


def test_unknown_unit_method_and_approach_names():
    robot = FrictionRobot(2)
    hmap = hysteresis_map_from_sweeps(double_sweeps(2, step_g=40.0))
    with pytest.raises(DataError, match="unknown unit 'middle' for n_units=2"):
        run_validation(robot, BendmapMethod(hmap), ValidationSettings(units=("middle",)))
    with pytest.raises(DataError, match="unknown method 'magic'; valid: paper, bendmap"):
        check_method("magic")
    with pytest.raises(DataError, match="unknown approach 'up'"):
        check_approach("up")


def test_outputs_round_trip_and_tables(coarse_map, tmp_path):
    robot = FrictionRobot(2, noise_deg=0.05, seed=2)
    res = run_validation(robot, BendmapMethod(coarse_map),
                         ValidationSettings(theta_deg=(8.0, 19.0), tl_g=(150.0, 800.0),
                                            approach="mixed", **FAST),
                         robot_name="double", meta={"seed": 2})
    assert any(r.status != "ok" for r in res.rows)  # a NaN row goes through the files too
    paths = write_result(res, tmp_path / "out")
    assert sorted(p.suffix for p in paths.values()) == [".csv", ".json", ".md"]
    for back in (read_result_csv(paths["csv"]), read_result_json(paths["json"])):
        assert back.settings == res.settings and back.meta == {"seed": 2}
        assert result_to_dict(back) == result_to_dict(res)
    doc = json.loads(paths["json"].read_text())
    assert doc["summary"]["mean_abs_error_deg"] == pytest.approx(
        np.mean([r.abs_error_deg for r in res.rows if r.status == "ok"]))
    md = paths["md"].read_text()
    d = res.unit_summaries()["distal"]
    assert f"| **distal** | average |  |  |  |  |  | **{d['mean_abs_error_deg']:.2f}** |" in md
    assert "| **all units** | std |" in md
    assert md == render_markdown(res)
    table = paper_comparison([res])
    assert "| 2 | bendmap | mixed |" in table and "| 6.6 |" not in table and "| - |" in table


def test_readers_reject_malformed_files(coarse_map, tmp_path):
    res = run_validation(FrictionRobot(2), BendmapMethod(coarse_map),
                         ValidationSettings(theta_deg=(10.0,), tl_g=(400.0,), **FAST))
    paths = write_result(res, tmp_path)
    lines = paths["csv"].read_text().splitlines()
    bad = lines[2].split(",")
    bad[5] = "heavy"
    paths["csv"].write_text("\n".join(lines[:2] + [",".join(bad)] + lines[3:]) + "\n")
    with pytest.raises(DataError, match=r"line 3, field 'tl_g': bad value 'heavy'"):
        read_result_csv(paths["csv"])
    paths["csv"].write_text("\n".join(lines[1:]) + "\n")
    with pytest.raises(DataError, match="line 1: expected the '# {...}' header comment"):
        read_result_csv(paths["csv"])
    doc = json.loads(paths["json"].read_text())
    doc["schema"] = "bendmap.validation/7"
    paths["json"].write_text(json.dumps(doc))
    with pytest.raises(DataError, match="field 'schema' is 'bendmap.validation/7'"):
        read_result_json(paths["json"])
    doc["schema"] = "bendmap.validation/1"
    doc["rows"][0]["repetition"] = 1.9
    paths["json"].write_text(json.dumps(doc))
    with pytest.raises(DataError, match=r"field 'repetition': bad value 1\.9 \(int expected\)"):
        read_result_json(paths["json"])
    del doc["schema"], doc["rows"]
    paths["json"].write_text(json.dumps(doc))
    with pytest.raises(DataError, match="missing field 'rows'"):
        read_result_json(paths["json"])


def test_noise_free_twin_errors_are_the_maps_prediction_error():
    """On the noise-free twin, the protocol adds nothing to the map's own prediction error."""
    from bendmap.twin.noise import NOISE_FREE
    from bendmap.twin.robot import TwinRobot
    from bendmap.validation.runs import methods_for_sweeps

    paper, _ = methods_for_sweeps()
    s = ValidationSettings(theta_deg=(8.0, 14.0), tl_g=(400.0,), **FAST)
    res = run_validation(TwinRobot(2, noise=NOISE_FREE), paper, s)
    for r in res.rows:
        twin = TwinRobot(2, noise=NOISE_FREE)
        twin.apply(r.tl_g, r.tl_g)
        twin.apply(r.tl_g, r.ts_g)
        true = twin.true_theta_deg()[r.unit]
        # what the map predicts at the commanded T_s is the target itself
        pred = paper.statics.theta_from_ts(r.tl_g, r.ts_g, n_units=2)[r.unit]
        assert pred == pytest.approx(r.theta_target_deg, abs=1e-6)
        assert r.theta_measured_deg == pytest.approx(true, abs=1e-9)
        assert r.abs_error_deg == pytest.approx(abs(true - pred), abs=1e-6)
    assert 0.0 < res.summary()["mean_abs_error_deg"] < 1.0


def test_sequence_visits_up_and_back_down_without_relaxing():
    hmap = hysteresis_map_from_sweeps(double_sweeps(1))
    s = ValidationSettings(approach="sequence", tl_g=(400.0,), **FAST)
    ours = run_validation(FrictionRobot(1), BendmapMethod(hmap), s)
    assert [r.theta_target_deg for r in ours.rows] == [8.0, 12.0, 16.0, 12.0, 8.0]
    assert [r.branch for r in ours.rows] == ["bend", "bend", "bend", "release", "release"]
    # each step starts where the previous one ended
    assert [r.theta_start_deg for r in ours.rows[1:]] == [
        r.theta_measured_deg for r in ours.rows[:-1]]
    assert ours.summary()["mean_abs_error_deg"] < 1e-3
    robot = FrictionRobot(1)
    paper = run_validation(robot, PaperMethod(ExactBendStatics(robot)), s)
    assert [r.abs_error_deg < 1e-6 for r in paper.rows] == [True, True, True, False, False]
    assert robot.calls.count(("relax",)) == 2  # the constructor's and the sequence's
    assert set(paper.approach_summaries()) == {"sequence"}
