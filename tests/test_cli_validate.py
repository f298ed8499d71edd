"""``bendmap validate``: options, errors, output formats."""

import pytest

from bendmap._cli.validate import grid_from_text
from bendmap.cli import main
from bendmap.errors import DataError


def test_grid_parses_and_rejects():
    assert grid_from_text("8,12x150,400") == ((8.0, 12.0), (150.0, 400.0))
    with pytest.raises(DataError, match="--grid must look like THETAS x T_LS"):
        grid_from_text("8,12,16")
    with pytest.raises(DataError, match="--grid: theta list '8,a' is not a comma-separated"):
        grid_from_text("8,ax150")


@pytest.mark.parametrize("argv, message", [
    (["--units", "1", "--grid", "8;12"], "--grid must look like THETAS x T_LS"),
    (["--units", "1", "--grid", "30x400"], "theta_deg: value 30 out of range 1e-09..19.1 deg"),
    # unknown --approach, --method, --robot: argparse choices (tests/test_cli_rules.py)
    (["--units", "2", "--unit", "middle"], "unknown unit 'middle' for n_units=2; valid: "
                                           "distal, proximal"),
    (["--units", "0"], "n_units must be an integer in 1..12, got 0"),
    (["--units", "1", "--repetitions", "0"], "repetitions must be an integer in 1..100"),
    (["--units", "1", "--window-samples", "0"], "window_samples must be an integer in 1..10000"),
    (["--units", "1", "--seed", "-1"], "seed must be an integer in 0..4294967295"),
    (["--units", "1", "--overshoot-deg", "0"], "overshoot_deg must be in 0..10, got 0.0"),
    (["--units", "1", "--settle-s", "-1"], "settle_s must be in 0..60, got -1.0"),
    (["--units", "1", "--settle-samples", "-2"], "settle_samples must be an integer in 0..1000"),
    (["--units", "1", "--noise-scale", "20"], "noise scale 20.0 is outside 0..10"),
])
def test_bad_options_exit_2_with_one_line(capsys, argv, message):
    assert main(["validate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bendmap validate: error: ") and message in err
    assert err.count("\n") == 1


def _json_run(capsys, *argv):
    import json

    assert main(["validate", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def test_json_output_and_files_round_trip(capsys, tmp_path):
    from bendmap.validation.io import read_result_csv, read_result_json

    doc = _json_run(capsys, "--robot", "twin", "--units", "2", "--unit", "proximal",
                    "--grid", "10x400", "--approach", "mixed", "--seed", "4",
                    "--window-samples", "3", "--settle-samples", "1", "-o", str(tmp_path))
    assert set(doc["summary"]) >= {"mean_abs_error_deg", "mean_pct_error", "std_pct_error"}
    assert [(r["unit"], r["approach"], r["branch"]) for r in doc["rows"]] == [
        ("proximal", "bend", "bend"), ("proximal", "release", "release")]
    assert doc["method"] == "bendmap" and doc["approach"] == "mixed"
    mean = sum(r["abs_error_deg"] for r in doc["rows"]) / 2
    assert doc["summary"]["mean_abs_error_deg"] == pytest.approx(mean)
    stem = tmp_path / "validation_n2_bendmap_mixed"
    for back in (read_result_csv(f"{stem}.csv"), read_result_json(f"{stem}.json")):
        assert back.meta["seed"] == 4
        assert [r.theta_measured_deg for r in back.rows] == [
            r["theta_measured_deg"] for r in doc["rows"]]
    assert "| **proximal** | average |" in (tmp_path / "validation_n2_bendmap_mixed.md"
                                           ).read_text()


def test_same_seed_same_result_and_paper_method_from_above(capsys):
    args = ("--units", "1", "--grid", "12x400", "--approach", "release", "--seed", "7",
            "--window-samples", "2", "--settle-samples", "0")
    a = _json_run(capsys, *args)
    b = _json_run(capsys, *args)
    assert a == b and a["meta"]["recentre"] is True
    plain = _json_run(capsys, *args, "--no-recentre")
    assert plain["meta"]["recentre"] is False
    # same twin trial, same overshoot; only the re-centring of the release command can
    # differ, by the bend-to-release gain estimated from the reference sweeps (0 for one unit
    # since the rod-seating recalibration: no carry-over found)
    from bendmap.reference import reference_bendmap

    assert plain["rows"][0]["theta_start_deg"] == a["rows"][0]["theta_start_deg"]
    gain = reference_bendmap()[1].bend_to_release
    assert (plain["rows"][0]["ts_g"] != a["rows"][0]["ts_g"]) == (gain != 0.0)
    paper = _json_run(capsys, *args, "--method", "paper")
    # the paper's bending-branch T_s, applied from above, leaves the joint far above target
    assert paper["rows"][0]["theta_measured_deg"] > 12.0 + 1.0
    assert paper["summary"]["mean_abs_error_deg"] > 3 * a["summary"]["mean_abs_error_deg"]


def test_markdown_output_beside_published(capsys):
    assert main(["validate", "--units", "1", "--grid", "8x150", "--noise-free",
                 "--window-samples", "1", "--settle-samples", "0"]) == 0
    out = capsys.readouterr().out
    assert "### n = 1: method `bendmap`, approach `bend`, robot `twin`" in out
    assert "| 1 | bendmap | bend |" in out and "| 0.3 |" in out and "| 2.7 |" in out


def test_statics_map_file_feeds_both_methods(capsys, tmp_path):
    from bendmap.reference import reference_map
    from bendmap.statics.io import save_map

    path = tmp_path / "map.json"
    save_map(reference_map(), path)
    base = ("--units", "1", "--grid", "12x400", "--noise-free", "--window-samples", "1",
            "--settle-samples", "0", "--approach", "mixed")
    paper = _json_run(capsys, str(path), *base, "--method", "paper")
    ours = _json_run(capsys, str(path), *base)
    assert paper["meta"]["map"] == str(path)
    assert [r["branch"] for r in paper["rows"]] == ["bend", "bend"]
    assert [r["branch"] for r in ours["rows"]] == ["bend", "release"]
    # same map, same bending command for the approach from below
    assert paper["rows"][0]["ts_g"] == pytest.approx(ours["rows"][0]["ts_g"], rel=0.05)
    assert main(["validate", str(tmp_path / "missing.json"), "--units", "1"]) == 2
    assert "missing.json: cannot read map" in capsys.readouterr().err


def test_validate_sections_json(capsys):
    import json

    assert main(["validate", "--robot", "twin", "--sections", "1", "--method", "isolated",
                 "--seed", "2", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert set(doc["summary"]) >= {"mean_abs_error_deg", "mean_pct_error"}
    assert doc["n_sections"] == 1 and doc["method"] == "isolated"
    assert len(doc["rows"]) == 5 and {r["section"] for r in doc["rows"]} == {1}
    assert doc["summary"]["mean_abs_error_deg"] < 3.0


@pytest.mark.parametrize("argv, message", [
    (["--sections", "2", "--method", "paper"], "unknown method 'paper' for a multi-section robot"),
    (["--sections", "0"], "n_sections must be an integer in 1..8, got 0"),
    (["--sections", "2", "--robot", "bench"], "--robot bench: multi-section validation runs on the twin only"),
    ([], "validate: give --units N (one section) or --sections S"),
])
def test_validate_sections_bad_input(capsys, argv, message):
    assert main(["validate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bendmap validate: error: ") and message in err
