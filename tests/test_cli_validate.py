"""``bendmap validate``: options, errors, output formats."""

import argparse
from pathlib import Path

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
    # same twin trial, same overshoot; only the re-centring of the release command differs
    assert plain["rows"][0]["theta_start_deg"] == a["rows"][0]["theta_start_deg"]
    assert plain["rows"][0]["ts_g"] != a["rows"][0]["ts_g"]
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


ROBOT_5X2 = str(Path(__file__).resolve().parents[1] / "examples" / "robot_5x2.toml")


@pytest.mark.parametrize("argv, given", [
    (["map.json", "--sections", "2"], "MAP.json"),
    (["--robot-file", ROBOT_5X2, "--grid", "8,12x200", "--approach", "mixed"],
     "--grid, --approach"),
    (["--sections", "2", "--units", "3", "--sweeps", "sweeps.csv"], "--units, --sweeps"),
])
def test_validate_sections_refuses_the_options_it_does_not_use(capsys, argv, given):
    """They were ignored: a MAP.json, a grid or sweeps of one's own gave the numbers of the
    twin-calibrated map on the section grid, without a word."""
    assert main(["validate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"bendmap validate: error: {given}: not used by the multi-section "
                          "validation (the composed map is calibrated from simulated sweeps")
    assert err.count("\n") == 1


def test_validate_sections_unused_options_are_the_parsers_own():
    """The refused options' spellings and defaults are read from the parser (they were a copy
    by hand): every one is the parser's default, and a changed default follows."""
    from bendmap._cli._validate_sections import UNUSED_DESTS, unused_options
    from bendmap.cli import build_parser
    from bendmap.errors import DataError

    parser = build_parser()
    args = parser.parse_args(["validate", "--sections", "2"])
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    validate = sub.choices["validate"]
    spellings = {s for a in validate._actions for s in a.option_strings}
    assert [u[0] for u in args.unused_options] == list(UNUSED_DESTS)
    for attr, spelling, default in args.unused_options:
        assert default == validate.get_default(attr) == getattr(args, attr), attr
        assert spelling == "MAP.json" or spelling in spellings
    assert dict((a, d) for a, _, d in args.unused_options)["repetitions"] == 1
    validate.set_defaults(repetitions=3)  # a changed default is the one refused against
    assert dict((a, d) for a, _, d in unused_options(validate))["repetitions"] == 3
    bare = argparse.ArgumentParser()
    bare.add_argument("--units")
    with pytest.raises(DataError, match="validate parser: no option for map, unit, grid"):
        unused_options(bare)


def test_validate_help_says_where_the_bendmap_method_reads_its_releasing_branches(capsys):
    """With a statics MAP.json of one's own, the bendmap method's releasing branches come from
    --sweeps (the embedded reference sweeps without it): the help says so."""
    with pytest.raises(SystemExit):
        main(["validate", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "builds its releasing branches from --sweeps: give the sweeps the map was fitted " \
           "from, or the embedded reference sweeps are used" in text
    assert "with a statics MAP.json the bendmap method's releasing branches" in text
    assert "takes --method composed|isolated, --seed, --noise-free, --window-samples" in text


def _section_result(statuses):
    from bendmap.validation.sections import SectionValidationResult, SectionValidationRow

    rows = [SectionValidationRow(target=t, section=j, tl_g=200.0, ts_g=500.0,
                                 bend_target_deg=20.0, bend_measured_deg=19.5,
                                 abs_error_deg=0.5, pct_error=2.5, status=st)
            for t, st in enumerate(statuses) for j in (1, 2)]
    return SectionValidationResult(n_sections=2, method="composed", robot="twin", rows=rows)


def test_validate_sections_warns_when_targets_were_not_commanded(caplog):
    """A robot of one's own may reach few targets of the section grid (5 x 2 paper-like
    units: 4 of 5 refused; 2,2,2,2,4 units: all 5): the averages then hide it."""
    import logging

    from bendmap._cli._validate_sections import _warn_not_commanded

    with caplog.at_level(logging.WARNING, logger="bendmap.cli"):
        _warn_not_commanded(_section_result(["ok", "closest", "ok"]))
        assert caplog.records == []
        _warn_not_commanded(_section_result(["ok", "infeasible", "closest", "infeasible"]))
    (record,) = caplog.records
    assert record.getMessage().startswith(
        "warning: 2 of 4 targets of the section grid were not commanded (targets 1, 3: the "
        "method found no T_s that reaches them); the averages are over the others only.")


def test_validate_sections_runs_the_grid_of_a_section_grid_file(tmp_path, capsys):
    """--section-grid GRID.csv: the validation commands that file's targets (the bend and T_l
    of every row), not the documented grid."""
    import json

    grid = tmp_path / "grid.csv"
    grid.write_text("target,section,section_bend_deg,tl_g\n0,1,18.5,300\n1,1,-16,400\n")
    assert main(["validate", "--sections", "1", "--section-grid", str(grid), "--noise-free",
                 "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)["rows"]
    assert [(r["target"], r["bend_target_deg"], r["tl_g"]) for r in rows] == \
        [(0, 18.5, 300.0), (1, -16.0, 400.0)]
    assert all(r["status"] == "ok" and r["abs_error_deg"] < 2.0 for r in rows)


def test_validate_section_grid_names_the_file_and_line_of_a_bad_row(tmp_path, capsys):
    grid = tmp_path / "grid.csv"
    grid.write_text("target,section,section_bend_deg,tl_g\n0,2,18.5,300\n")
    assert main(["validate", "--sections", "1", "--section-grid", str(grid)]) == 2
    err = capsys.readouterr().err
    assert f"{grid}: line 2: column section: '2' must be an integer in 1..1" in err


def test_validate_section_grid_needs_a_multi_section_robot(capsys):
    assert main(["validate", "--units", "1", "--section-grid", "grid.csv"]) == 2
    assert "--section-grid: section-bend targets need --sections S or --robot-file" in \
        capsys.readouterr().err
