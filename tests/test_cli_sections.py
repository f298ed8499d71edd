"""The multi-section command line (``bendmap._cli._sections``) on a newcomer's robot."""

import json
import re
from pathlib import Path

import numpy as np
import pytest

from bendmap.cli import main
from bendmap.statics.io_sections import load_sections_map, load_sections_release
from bendmap.sweeps.io import read_sweeps

ROBOT = Path(__file__).resolve().parents[1] / "examples" / "robot_5x2.toml"


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.fixture(scope="module")
def fitted(tmp_path_factory):
    d = tmp_path_factory.mktemp("sections")
    sw, mp = d / "sweeps.csv", d / "map.json"
    assert main(["simulate", "--robot-file", str(ROBOT), "-o", str(sw), "--record-every", "30",
                 "--noise", "none", "--seed", "3"]) == 0
    assert main(["fit", str(sw), "--robot-file", str(ROBOT), "-o", str(mp)]) == 0
    return sw, mp


def test_simulate_and_fit_the_5x2_robot(fitted):
    sw, mp = fitted
    sweeps = read_sweeps(sw)
    assert set(np.unique(sweeps.section)) == {1, 2, 3, 4, 5}
    assert set(np.unique(sweeps.n_units)) == {2}
    smap = load_sections_map(mp)
    assert smap.units_per_section == (2,) * 5
    assert smap.arm_mm == (7.5, 7.35, 7.35, 6.95, 6.95)
    assert 0.0 < smap.mu < 0.6
    rel = load_sections_release(mp)  # schema version 2: the releasing branches inside
    assert rel.n_joints == 10 and json.loads(mp.read_text())["schema_version"] == 2


def test_bend_only_sweeps_fit_a_map_without_releasing_branches(capsys, fitted, tmp_path):
    """Sweeps without release rows still fit (the composed map needs only the bending
    branches); the file says it holds no releasing branches, and the commander says so."""
    sw, _ = fitted
    lines = sw.read_text().splitlines()
    head = [ln for ln in lines if ln.startswith("#") or ln.startswith("n_units")]
    col = head[-1].split(",").index("direction")
    body = [ln for ln in lines[len(head):] if ln.split(",")[col] != "release"]
    assert 0 < len(body) < len(lines) - len(head)
    bend, mp = tmp_path / "bend.csv", tmp_path / "bend_map.json"
    bend.write_text("\n".join(head + body) + "\n")
    code, out, err = _run(capsys, "fit", bend, "--robot-file", ROBOT, "-o", mp, "--json")
    assert code == 0, err
    assert json.loads(out)["release_branches"] is False
    doc = json.loads(mp.read_text())
    assert doc["schema_version"] == 2 and doc["release_joints"] is None
    assert load_sections_map(mp).units_per_section == (2,) * 5
    code, _, err = _run(capsys, "inverse", mp, "--section-bend", "6,8.6,12,19,23.5", "--tl",
                        "300", "--from-rest")
    assert code == 2 and "holds no releasing branches" in err and err.count("\n") == 1


def test_forward_then_inverse_on_the_5x2_robot(capsys, fitted):
    _, mp = fitted
    code, out, _ = _run(capsys, "forward", mp, "--tl", "300", "--ts", "700,650,600,550,500",
                        "--json")
    assert code == 0
    fw = json.loads(out)
    assert list(fw["theta_deg"])[:2] == ["s1.distal", "s1.proximal"]
    assert len(fw["theta_deg"]) == 10 and len(fw["section_bend_deg"]) == 5
    bends = ",".join(repr(b) for b in fw["section_bend_deg"])
    code, out, _ = _run(capsys, "inverse", mp, "--section-bend", bends, "--tl", "300", "--json")
    assert code == 0
    inv = json.loads(out)
    assert inv["tl_g"] == [300.0] * 5 and len(inv["ts_g"]) == 5
    code, out, _ = _run(capsys, "forward", mp, "--tl", "300", "--ts",
                        ",".join(map(repr, inv["ts_g"])), "--json")
    np.testing.assert_allclose(json.loads(out)["section_bend_deg"], fw["section_bend_deg"],
                               atol=0.01)


def test_forward_warns_above_a_sections_calibrated_range(capsys, fitted):
    """As the single-section forward does: one warning line naming the section, the value and
    the range; ``--json`` says it per section. It gave the held angles without a word."""
    _, mp = fitted
    smap = load_sections_map(mp)
    top = smap.ts_calibrated_max_g(300.0)
    ts = [700.0, 650.0, 9000.0, 550.0, 500.0]
    code, out, err = _run(capsys, "forward", mp, "--tl", "300", "--ts", ",".join(map(str, ts)))
    assert code == 0 and "bend s3 = " in out
    assert re.fullmatch(rf"bendmap forward: warning: s3: T_s=9000 g is above the calibrated "
                        rf"range at T_l=300 g \(up to {top[2]:.0f} g\): the map's angles "
                        rf"there are extrapolated, not measured\n", err), err
    d = json.loads(_run(capsys, "forward", mp, "--tl", "300", "--ts",
                        ",".join(map(str, ts)), "--json")[1])
    assert d["status"] == "above_calibrated_range" and d["extrapolated"] is True
    assert d["section_status"] == ["ok", "ok", "above_calibrated_range", "ok", "ok"]
    np.testing.assert_allclose(d["ts_calibrated_max_g"], top)
    code, out, err = _run(capsys, "forward", mp, "--tl", "4000,300,300,300,300", "--ts",
                          "300,650,600,550,500")  # s1 bent the other way, T_l the larger
    assert code == 0 and re.search(r"warning: s1: T_l=4000 g is above the calibrated range "
                                   r"at T_s=300 g \(up to \d+ g; the section bends the other way\)",
                                   err), err
    code, out, err = _run(capsys, "forward", mp, "--tl", "300,300,300,300,50", "--ts",
                          "700,650,600,550,500")  # the joints' pairs inside the levels
    assert code == 0 and re.search(r"warning: s5: T_l=50 g is outside the section's calibrated "
                                   r"T_l levels \(100\.\.\d+ g\)", err), err
    code, out, err = _run(capsys, "forward", mp, "--tl", "300", "--ts", "700,650,600,550,500")
    assert code == 0 and err == ""
    d = json.loads(_run(capsys, "forward", mp, "--tl", "300", "--ts", "700,650,600,550,500",
                        "--json")[1])
    assert d["status"] == "ok" and d["extrapolated"] is False
    assert d["section_status"] == ["ok"] * 5


def test_bad_input_is_one_line(capsys, fitted, tmp_path):
    sw, mp = fitted
    cases = []
    zero = tmp_path / "zero.toml"
    zero.write_text("sections = 0\n")
    cases.append((("simulate", "--robot-file", zero, "-o", tmp_path / "x.csv"),
                  "sections = 0 must be an integer in 1..8"))
    neg = tmp_path / "neg.toml"
    neg.write_text("sections = 1\n[[section]]\nhole_radius_mm = -1.0\n")
    cases.append((("simulate", "--robot-file", neg, "-o", tmp_path / "x.csv"),
                  r"hole_radius_mm = -1.0 is outside \(0, 10\) mm"))
    cases.append((("forward", mp, "--tl", "300,300", "--ts", "700,650,600,550,500"),
                   r"--tl: 2 values for a map of 5 sections"))
    cases.append((("inverse", mp, "--section-bend", "5,5,5", "--tl", "300"),
                   r"--section-bend: 3 values for a map of 5 sections"))
    lines = sw.read_text().splitlines()
    cut = tmp_path / "cut.csv"
    head = [ln for ln in lines if ln.startswith("#") or ln.startswith("n_units")]
    cols = head[-1].split(",")
    sec = cols.index("section")
    cut.write_text("\n".join(head + [ln for ln in lines[len(head):]
                                     if ln.split(",")[sec] != "3"]) + "\n")
    cases.append((("fit", cut, "-o", tmp_path / "m.json"), "section s3 has no rows"))
    for argv, message in cases:
        code, out, err = _run(capsys, *argv)
        assert code == 2, argv
        assert err.count("\n") == 1 and "Traceback" not in err
        assert re.search(message, err), (message, err)


def test_single_section_commands_are_unchanged(capsys):
    code, out, _ = _run(capsys, "forward", "--units", "2", "--tl", "300", "--ts", "900", "--json")
    assert code == 0 and set(json.loads(out)["theta_deg"]) == {"distal", "proximal"}
    code, _, err = _run(capsys, "forward", "--tl", "300", "--ts", "900")
    assert code == 2 and "--units N is required" in err


def test_plan_sections_reads_a_fitted_map_and_checks_its_size(capsys, fitted):
    _, mp = fitted
    code, _, err = _run(capsys, "plan", "--sections", 2, mp, "--arc-radius", 80, "--arc-angle", 90,
                        "--no-twin")
    assert code == 2 and len(err.splitlines()) == 1
    assert re.search(r"map\.json: a map of 5 sections; --sections is 2", err)


@pytest.mark.parametrize("radius_mm", [60, 200])
def test_plan_sections_refuses_a_map_of_another_robot_in_one_line(capsys, fitted, radius_mm):
    """`plan --sections 5` plans the default robot (5 x 3 paper units); a map of 5 x 2 units
    was planned for it (a path too short for 15 units, or a traceback on a long one)."""
    _, mp = fitted
    code, _, err = _run(capsys, "plan", "--sections", 5, mp, "--arc-radius", radius_mm,
                        "--no-twin")
    assert code == 2 and len(err.splitlines()) == 1, err
    assert re.search(r"map\.json: a map of sections of 2,2,2,2,2 units; bendmap plan --sections 5 "
                     r"plans the default robot \(5 sections of 3 paper units\)", err)
    assert "load_robot_file(ROBOT.toml)" in err and "Traceback" not in err

def test_inverse_from_rest_then_from_state_on_the_5x2_robot(capsys, fitted, tmp_path):
    """``inverse --from-rest`` writes the predicted state; ``--from-state`` starts from it;
    both are the library's commander on the map file's releasing branches.

    The second target is lower in the three proximal sections only. On the re-calibrated
    twin (kinetic ratio 0.81) relaxing from the first state leaves s1 and s2 held at 5.8 and
    8.4 deg (from 6.0 and 8.6), so the earlier target (s1 5, s2 7 deg) is on no route: the
    commander's best lands 1.38 deg off and refuses it."""
    from bendmap.statics.io_state import load_state
    from bendmap.statics.section_commander import command_from_state

    _, mp = fitted
    s1, s2 = tmp_path / "s1.json", tmp_path / "s2.json"
    code, out, _ = _run(capsys, "inverse", mp, "--section-bend", "6,8.6,12,19,23.5", "--tl",
                        "300", "--from-rest", "--state-out", s1, "--json")
    assert code == 0
    first = json.loads(out)
    assert first["route"] in ("stay", "relax_first") and first["state"]["ts_g"] == first["ts_g"]
    np.testing.assert_allclose(first["predicted_section_bend_deg"], [6, 8.6, 12, 19, 23.5],
                               atol=0.1)
    rel = load_sections_release(mp)
    state = load_state(s1, rel.smap.unit_names, 5)
    assert list(state.ts_g) == first["ts_g"]
    target = [6.0, 8.5, 9.0, 12.0, 10.0]
    code, out, _ = _run(capsys, "inverse", mp, "--section-bend", "6,8.5,9,12,10", "--tl", "300",
                        "--from-state", s1, "--state-out", s2, "--json")
    assert code == 0
    second = json.loads(out)
    lib = command_from_state(rel, state, target, [300.0] * 5)
    assert second["ts_g"] == list(lib.ts_g) and second["route"] == lib.route
    assert np.abs(np.array(second["predicted_section_bend_deg"]) - target).max() <= 1.0
    assert load_state(s2, rel.smap.unit_names, 5) == lib.state()


def test_inverse_commander_options_are_refused_in_one_line(capsys, fitted, tmp_path):
    _, mp = fitted
    v1 = tmp_path / "v1.json"
    doc = json.loads(mp.read_text())
    del doc["release_joints"]
    v1.write_text(json.dumps(doc | {"schema_version": 1}))
    state = tmp_path / "state.json"
    state.write_text(json.dumps({"schema": "bendmap.sections_state", "schema_version": 1,
                                 "tl_g": [300.0] * 3, "ts_g": [300.0] * 3, "theta_deg": {}}))
    bend = ("--section-bend", "5,7,8,11,8.5", "--tl", "300")
    cases = [(("inverse", v1, *bend, "--from-rest"),
              "v1.json: field 'release_joints': the map holds no releasing branches"),
             (("inverse", mp, *bend, "--from-state", state),
              r"state.json: field 'tl_g': 3 values for a map of 5 sections"),
             (("inverse", mp, *bend, "--state-out", tmp_path / "x.json"),
              "--state-out: give --from-state STATE.json or --from-rest"),
             (("inverse", "--theta", "10", "--tl", "300", "--from-rest"),
              "--from-rest: only for a multi-section map")]
    for argv, message in cases:
        code, out, err = _run(capsys, *argv)
        assert code == 2, argv
        assert err.count("\n") == 1 and "Traceback" not in err
        assert re.search(message, err), (message, err)


def test_simulate_refuses_the_reassembled_noise_for_sections_in_one_line(capsys, tmp_path):
    out = tmp_path / "s.csv"
    code, _, err = _run(capsys, "simulate", "--sections", 2, "--noise", "reassembled", "-o", out)
    assert code == 2 and not out.exists()
    assert len(err.strip().splitlines()) == 1 and "no assembly scatter" in err


@pytest.mark.parametrize("argv, given", [
    (("forward", "{map}", "--units", 2, "--tl", 300, "--ts", "700,600,500,450,400"), "--units"),
    (("inverse", "{map}", "--unit", "middle", "--theta", 12, "--section-bend", "15,15,15,15,15",
      "--tl", 300, "--extrapolate", "--direction", "release"),
     "--unit, --theta, --extrapolate, --direction"),
])
def test_single_section_options_on_a_sections_map_are_refused(capsys, fitted, argv, given):
    """They were ignored: `forward MAP --units 2` said --ts had too few values, `inverse` with
    --unit/--theta answered the section bends."""
    _, mp = fitted
    code, out, err = _run(capsys, *(str(mp) if a == "{map}" else a for a in argv))
    assert code == 2 and out == "" and len(err.splitlines()) == 1
    assert f"error: {given}: not used with a sections map ({mp}): give one value per " \
           "section" in err


def test_section_bend_on_a_statics_map_is_refused(capsys):
    code, _, err = _run(capsys, "inverse", "--units", 3, "--unit", "middle", "--theta", 12,
                        "--tl", 400, "--section-bend", "5,5")
    assert code == 2 and "--section-bend: only for a sections map" in err


def test_the_example_robot_files_own_commands_run(capsys, fitted):
    """The forward and inverse commands in the header of examples/robot_5x2.toml run on its
    fitted map (its inverse asked 8 deg per section, inside the onset gaps: exit 2)."""
    import shlex

    _, mp = fitted
    lines = [ln.lstrip("# ").strip() for ln in ROBOT.read_text().splitlines()
             if ln.startswith("#   bendmap forward") or ln.startswith("#   bendmap inverse")]
    assert len(lines) == 2
    for line in lines:
        argv = [str(mp) if a == "map_5x2.json" else a for a in shlex.split(line)[1:]]
        code, out, err = _run(capsys, *argv)
        assert code == 0, (line, err)
        assert len(json.loads(out)["ts_g"]) == 5


def test_a_refused_inverse_says_the_closest_tensions_and_the_bends_they_give(capsys, fitted):
    """8 deg per section sits in the 2-unit sections' onset gaps at 300 g: the one-line refusal
    names the closest T_s the inverse found, and forward at that T_s gives the bends it names."""
    _, mp = fitted
    code, _, err = _run(capsys, "inverse", mp, "--section-bend", "8,8,8,8,8", "--tl", "300")
    assert code == 2 and err.count("\n") == 1
    m = re.search(r"closest found: --ts ([\d,]+) bends the sections ([-\d., ]+) deg", err)
    assert m, err
    code, out, _ = _run(capsys, "forward", mp, "--tl", "300", "--ts", m.group(1), "--json")
    assert code == 0
    said = [float(v) for v in m.group(2).split(",")]
    np.testing.assert_allclose(json.loads(out)["section_bend_deg"], said, atol=0.15)
    assert max(abs(b - 8.0) for b in said) > 0.01  # not a target it reached


def test_one_section_robot_messages_say_one_section(capsys, tmp_path):
    sw, mp = tmp_path / "s1.csv", tmp_path / "m1.json"
    code, out, _ = _run(capsys, "simulate", "--sections", "1", "-o", sw, "--record-every", "30",
                        "--noise", "none")
    assert code == 0 and out.endswith("(1 section) to " + str(sw) + "\n")
    code, out, _ = _run(capsys, "fit", sw, "-o", mp)
    assert code == 0 and out.startswith("sections map: 1 section, no coupling to fit\n")
