"""Tests of the statics subcommands: fit, inverse, forward, solve."""

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from bendmap.cli import main
from bendmap.reference import reference_map, reference_sweeps
from bendmap.statics.io import load_map
from bendmap.sweeps.io import write_sweeps


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


def run_json(capsys, *argv):
    code, out, err = run(capsys, *argv, "--json")
    assert code == 0, err
    return json.loads(out)


@pytest.fixture(scope="module")
def small_csv(tmp_path_factory):
    sw = reference_sweeps()
    path = tmp_path_factory.mktemp("cli") / "one_unit.csv"
    write_sweeps(path, sw.take((sw.n_units == 1) & (sw.direction == "bend")))
    return path


def test_fit_prints_tables_and_r2_and_writes_map(capsys, small_csv, tmp_path):
    out_path = tmp_path / "map.json"
    code, out, err = run(capsys, "fit", str(small_csv), "-o", str(out_path))
    assert code == 0, err
    assert "Onset of bending, n_units=1" in out
    head = next(line for line in out.splitlines() if "paper T_s" in line)
    assert head.split()[:6] == ["T_l", "[gf]", "unit", "T_s", "[gf]", "theta"]  # as every table
    row_200 = next(line for line in out.splitlines() if line.strip().startswith("200  unit"))
    assert row_200.split()[-2:] == ["273", "2.5"]  # Table 1, T_l = 200 g
    row_100 = next(line for line in out.splitlines() if line.strip().startswith("100  unit"))
    assert row_100.split()[-2:] == ["-", "-"]  # not published
    assert out.count("\n      ") >= 7  # one row per T_l level
    assert "n_units=1 bend   : mean R^2 0." in out and "(paper: 0.9961)" in out
    assert f"wrote {out_path}" in out
    smap = load_map(out_path)
    assert smap.sizes() == (1,)


def test_fit_json(capsys, small_csv, tmp_path):
    d = run_json(capsys, "fit", str(small_csv), "-o", str(tmp_path / "m.json"), "--criterion",
                 "bic")
    assert set(d) == {"map", "source_sha256", "onset", "r2"}
    rows = d["onset"]["1"]
    assert len(rows) == 7 and set(rows[0]) == {"tl_g", "unit", "ts_onset_g", "theta_after_deg",
                                               "n_sweeps"}
    s = d["r2"]["1"]["bend"]
    assert 0.9 < s["r2_mean"] <= 1.0 and s["published_r2_mean"] == 0.9961
    assert s["n_curves"] == 7 and isinstance(s["non_monotone"], list)
    assert load_map(tmp_path / "m.json").settings.criterion == "bic"


def test_fit_detects_each_onset_once_and_reports_the_maps(capsys, small_csv, tmp_path,
                                                         monkeypatch):
    import bendmap.sweeps.onset as onset
    from bendmap.sweeps.io import read_sweeps

    sw = read_sweeps(small_csv)
    expected = onset.onset_table(sw, 1)  # before the counter: the detection run directly
    calls = []
    real = onset.onset_from_sweep

    def counting(*a, **kw):
        calls.append(kw.get("tl_g"))
        return real(*a, **kw)

    monkeypatch.setattr(onset, "onset_from_sweep", counting)
    d = run_json(capsys, "fit", str(small_csv), "-o", str(tmp_path / "m.json"))
    n_sweeps = sum(int(v) for v in expected["n_sweeps"])
    assert len(calls) == n_sweeps == 7  # one detection per sweep (the map's), not two
    rows = d["onset"]["1"]
    assert [r["tl_g"] for r in rows] == expected["tl_g"].tolist()
    assert [r["ts_onset_g"] for r in rows] == expected["ts_onset_g"].tolist()
    assert [r["theta_after_deg"] for r in rows] == expected["theta_after_deg"].tolist()
    assert [r["n_sweeps"] for r in rows] == expected["n_sweeps"].tolist()
    um = load_map(tmp_path / "m.json").unit_map(1, "unit")
    assert [r["ts_onset_g"] for r in rows] == um.ts_onset_g.tolist()


def test_inverse_json_matches_api(capsys):
    d = run_json(capsys, "inverse", "--units", "3", "--unit", "middle", "--theta", "12",
                 "--tl", "400")
    assert d["ts_g"] == reference_map().ts_from_theta(12.0, 400.0, n_units=3, unit="middle")
    assert d["theta_deg"] == 12.0 and d["tl_g"] == 400.0 and d["unit"] == "middle"


def test_inverse_with_map_file_and_default_unit(capsys, tmp_path):
    from bendmap.statics.io import save_map

    path = tmp_path / "ref.json"
    save_map(reference_map(), path)
    d = run_json(capsys, "inverse", str(path), "--units", "1", "--theta", "10", "--tl", "250")
    assert d["unit"] == "unit"
    assert d["ts_g"] == reference_map().ts_from_theta(10.0, 250.0, n_units=1, unit="unit")
    code, out, _ = run(capsys, "inverse", str(path), "--units", "1", "--theta", "10", "--tl",
                       "250")
    assert code == 0 and out.startswith("T_s = ") and " g  (n_units=1, unit=unit" in out
    assert float(out.split()[2]) == pytest.approx(d["ts_g"], abs=0.005)  # the same T_s, 2 dp


@pytest.mark.parametrize("n", [1, 2, 3])
def test_forward_json_keyed_by_unit_name(capsys, n):
    d = run_json(capsys, "forward", "--units", str(n), "--tl", "400", "--ts", "1300")
    names = {1: ["unit"], 2: ["distal", "proximal"], 3: ["distal", "middle", "proximal"]}[n]
    assert list(d["theta_deg"]) == names
    assert d["theta_deg"] == reference_map().theta_from_ts(400.0, 1300.0, n_units=n)
    assert d["tl_g"] == 400.0 and d["ts_g"] == 1300.0


def test_solve_json(capsys):
    d = run_json(capsys, "solve", "--units", "3", "--given", "theta_proximal=12", "--given",
                 "tl=400")
    assert d["theta_deg"]["proximal"] == pytest.approx(12.0, abs=1e-9)
    assert d["tl_g"] == 400.0 and d["given"] == {"theta_proximal_deg": 12.0, "tl_g": 400.0}
    code, out, _ = run(capsys, "solve", "--units", "3", "--given", "theta_proximal=12",
                       "--given", "tl=400")
    assert code == 0 and "theta_proximal = 12.000 deg" in out and "T_l = 400.00 g" in out


@pytest.mark.parametrize("argv,match", [
    (["inverse", "--units", "3", "--theta", "12", "--tl", "400"],
     "--unit is required for --units 3; valid: distal, middle, proximal"),
    (["inverse", "--units", "3", "--unit", "elbow", "--theta", "12", "--tl", "400"],
     "unknown unit 'elbow' for n_units=3"),
    (["inverse", "--units", "1", "--theta", "0.5", "--tl", "400"],
     "below the onset angle"),
    (["inverse", "--units", "1", "--theta", "10", "--tl", "2000"],
     "T_l=2000 g is outside the calibrated levels [100, 1000] g"),
    (["forward", "--units", "1", "--tl", "50", "--ts", "500"], "outside the calibrated levels"),
    (["forward", "--units", "0", "--tl", "50", "--ts", "500"], "n_units must be an integer"),
    (["solve", "--units", "3", "--given", "theta_proximal=12"],
     "--given: give exactly two values, e.g. --given theta_proximal=12 --given tl=400; got 1: "
     "theta_proximal=12 (names: tl, ts, theta_distal, theta_middle, theta_proximal)"),
    (["solve", "--units", "2", "--given", "tl=1", "--given", "tl=3"],
     "--given: tl is given twice; give two different names of tl, ts, theta_distal, "
     "theta_proximal"),
    (["solve", "--units", "3", "--given", "tl"], "expected NAME=VALUE"),
    (["inverse", "missing.json", "--units", "1", "--theta", "10", "--tl", "400"],
     "missing.json: cannot read map file"),
])
def test_errors_exit_2_with_one_line(capsys, argv, match):
    code, out, err = run(capsys, *argv)
    assert code == 2
    assert out == ""
    assert err.count("\n") == 1 and match in err
    assert err.startswith(f"bendmap {argv[0]}: error: ")


def test_malformed_map_and_sweeps(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"schema": "bendmap.statics_map", "schema_version": 7}', encoding="utf-8")
    code, _, err = run(capsys, "forward", str(bad), "--units", "1", "--tl", "400", "--ts", "900")
    assert code == 2 and "unsupported version 7" in err
    csv = tmp_path / "s.csv"
    csv.write_text("n_units,unit\n1,unit\n", encoding="utf-8")
    code, _, err = run(capsys, "fit", str(csv), "-o", str(tmp_path / "o.json"))
    assert code == 2 and "missing column(s)" in err
    assert not (tmp_path / "o.json").exists()


def test_subprocess_error_has_no_traceback():
    src = str(Path(__file__).resolve().parents[1] / "src")
    env = {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}
    r = subprocess.run([sys.executable, "-m", "bendmap", "inverse", "--units", "2", "--unit",
                        "distal", "--theta", "30", "--tl", "400"], capture_output=True,
                       text=True, env=env)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr
    assert r.stderr.strip().startswith("bendmap inverse: error: n_units=2, unit=distal")
    assert "above the largest angle" in r.stderr


@pytest.mark.parametrize("argv,match", [
    (("--tl", "-500", "--theta", "10"), r"--tl -500: a tendon tension must be a finite number "
                                        r">= 0 g"),
    (("--tl", "500", "--theta", "-5"), r"theta=-5 deg at T_l=500 g extrapolates to "
                                       r"T_s=-\d+\.?\d* g, below zero: no tension can reach it "
                                       r"\(calibrated: T_l 100\.\.1000 g, theta [\d.]+\.\.[\d.]+ "
                                       r"deg"),
])
def test_inverse_extrapolate_never_returns_a_negative_tension(capsys, argv, match):
    code, out, err = run(capsys, "inverse", "--units", "1", "--extrapolate", *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and re.search(match, err), err


def test_inverse_says_when_it_extrapolates(capsys):
    d = run_json(capsys, "inverse", "--units", "1", "--theta", "22", "--tl", "500",
                 "--extrapolate")
    assert d["status"] == "extrapolated" and d["extrapolated"] is True and d["ts_g"] > 0
    d = run_json(capsys, "inverse", "--units", "1", "--theta", "10", "--tl", "500")
    assert d["status"] == "ok" and d["extrapolated"] is False
    code, out, err = run(capsys, "inverse", "--units", "1", "--theta", "22", "--tl", "500",
                         "--extrapolate")
    assert code == 0 and "T_s = " in out
    assert re.fullmatch(r"bendmap inverse: warning: theta=22 deg at T_l=500 g is outside the "
                        r"calibrated domain; T_s is extrapolated\n", err)


def test_forward_flags_a_tension_beyond_the_calibration(capsys):
    far = run_json(capsys, "forward", "--units", "1", "--tl", "500", "--ts", "9000")
    assert far["status"] == "above_calibrated_range" and far["extrapolated"] is True
    assert 1000 < far["ts_calibrated_max_g"] < 9000
    near = run_json(capsys, "forward", "--units", "1", "--tl", "500", "--ts", "900")
    assert near["status"] == "ok" and near["extrapolated"] is False
    assert near["ts_calibrated_max_g"] == far["ts_calibrated_max_g"]
    code, out, err = run(capsys, "forward", "--units", "1", "--tl", "500", "--ts", "9000")
    assert code == 0 and "theta_unit = " in out
    assert re.fullmatch(r"bendmap forward: warning: T_s=9000 g is above the calibrated range "
                        r"at T_l=500 g \(up to \d+ g\): the angles are held at the largest "
                        r"calibrated ones, not measured\n", err)
    code, out, err = run(capsys, "forward", "--units", "1", "--tl", "500", "--ts", "900")
    assert code == 0 and err == ""
    code, _, err = run(capsys, "forward", "--units", "1", "--tl", "-1", "--ts", "900")
    assert code == 2 and "--tl -1: a tendon tension must be a finite number >= 0 g" in err


def test_a_failed_fit_leaves_no_map_file(capsys, small_csv, tmp_path, monkeypatch):
    from bendmap._cli import _fit
    from bendmap.errors import DataError

    def broken(smap):
        raise DataError("summary failed")

    monkeypatch.setattr(_fit, "_r2_summary", broken)
    out_path = tmp_path / "out.json"
    code, _, err = run(capsys, "fit", str(small_csv), "-o", str(out_path))
    assert code == 2 and "summary failed" in err
    assert not out_path.exists() and not list(tmp_path.iterdir())


def test_fit_clips_the_angle_range_at_the_stop(tmp_path):
    """The reference sweeps reach past the 19.1 deg stop through noise; the fitted map does not
    (issue 15: the map's angle range must not pass the stop), and --stop-deg sets the stop."""
    import bendmap
    from bendmap.reference import REFERENCE_SWEEPS
    from bendmap.statics.io import load_map
    from bendmap.sweeps.io import read_sweeps

    sweeps = f"{bendmap.__path__[0]}/{REFERENCE_SWEEPS}"
    assert float(read_sweeps(sweeps).theta_deg.max()) > 19.1
    for stop, argv in ((19.1, []), (18.0, ["--stop-deg", "18"])):
        out = tmp_path / f"m{stop}.json"
        assert main(["fit", sweeps, "-o", str(out), *argv]) == 0
        top = max(float(um.theta_max_deg.max()) for um in load_map(out).unit_maps)
        assert top == stop


def test_solve_refuses_a_multi_section_map(sections2, tmp_path, capsys):
    from bendmap.statics.io_sections import save_sections_map

    path = tmp_path / "sections.json"
    save_sections_map(sections2[1], path)
    assert main(["solve", str(path), "--units", "3", "--given", "tl=400",
                 "--given", "ts=900"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "sections.json: a multi-section map; solve takes a " \
        "single-section statics map (for sections use inverse --section-bend or forward)" in err


@pytest.fixture(scope="module")
def one_section_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("fit_sections") / "s1.csv"
    assert main(["simulate", "--sections", "1", "--record-every", "30", "--noise", "none",
                 "-o", str(path)]) == 0
    return path


@pytest.mark.parametrize("argv, given", [
    (["--criterion", "bic"], "--criterion"), (["--no-piecewise", "--stop-deg", "17"],
                                              "--no-piecewise, --stop-deg")])
def test_fit_refuses_the_settings_multi_section_sweeps_do_not_use(capsys, one_section_csv,
                                                                  tmp_path, argv, given):
    out = tmp_path / "m.json"
    code, _, err = run(capsys, "fit", str(one_section_csv), "-o", str(out), *argv)
    assert code == 2 and err.count("\n") == 1 and not out.exists()
    assert f"s1.csv: multi-section sweeps; {given} not used: each section's map is fitted " \
           "with the default settings" in err


def test_fit_refuses_a_robot_file_for_one_section_sweeps(capsys, small_csv, tmp_path):
    robot = Path(__file__).resolve().parents[1] / "examples" / "robot_5x2.toml"
    out = tmp_path / "m.json"
    code, _, err = run(capsys, "fit", str(small_csv), "--robot-file", str(robot), "-o", str(out))
    assert code == 2 and err.count("\n") == 1 and not out.exists()
    assert "one_unit.csv: sweeps of one section (no section column); --robot-file is for " \
           "multi-section sweeps" in err


def test_fit_help_says_which_robot_file(capsys):
    with pytest.raises(SystemExit):
        main(["fit", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "give them the --robot-file they were simulated or acquired with" in text
    assert "without it the arms of paper units, whatever robot the sweeps are of" in text
