import json
import os
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from bendmap.cli import main
from bendmap.planning.registry import planner_names
from bendmap.published import PUBLISHED_PLAN_MEAN_MM, path_plan_table

TABLE7 = str(resources.files("bendmap").joinpath("data", "paper", "table7_path_plan_arc.csv"))


def _env():
    src = str(Path(__file__).resolve().parents[1] / "src")
    return {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}


def test_evaluate_table7_json(capsys):
    assert main(["plan", "evaluate", TABLE7, "--arc-radius", "40", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    steps = data["steps"]
    assert [s["step"] for s in steps] == list(range(4, 13))
    paper = path_plan_table()["avg_position_difference_mm"]
    for s, p in zip(steps, paper, strict=True):
        assert abs(s["rss_mm"] - p) < 0.3
        assert s["mean_mm"] <= s["max_mm"] <= s["rss_mm"] + 1e-12


def test_evaluate_text_and_output(tmp_path, capsys):
    out = tmp_path / "scored.csv"
    assert main(["plan", "--arc-radius", "40", "evaluate", TABLE7, "-o", str(out)]) == 0
    text = capsys.readouterr().out
    rows = out.read_text().splitlines()
    assert rows[0].split(",")[:3] == ["step", "depth_mm", "n_outside"] and len(rows) == 10
    rss = [float(r.split(",")[rows[0].split(",").index("rss_mm")]) for r in rows[1:]]
    mean = sum(rss) / len(rss)
    # the printed summary is the mean of the written scores, close to the paper's 6.29 mm
    assert "evaluated configuration" in text and f"rss mean {mean:.2f} mm" in text
    assert f"max {max(rss):.2f} mm" in text
    assert abs(mean - PUBLISHED_PLAN_MEAN_MM) < 0.1


def test_list_planners_subprocess():
    out = subprocess.run([sys.executable, "-m", "bendmap", "plan", "--list-planners"],
                         capture_output=True, text=True, check=True, env=_env())
    names = out.stdout.split()
    assert names[:2] == ["algorithm1", "actuator"]
    assert names == list(planner_names())  # every registered planner, in registry order


@pytest.mark.parametrize("argv, match", [
    (["plan", "evaluate", "--arc-radius", "40"], "give exactly one CONFIG.csv"),
    (["plan", "evaluate", TABLE7], "give exactly one reference path"),
    (["plan", "evaluate", TABLE7, "--arc-radius", "40", "--path", "p.csv"],
     "give exactly one reference path"),
    (["plan", "evaluate", TABLE7, "--arc-radius", "40", "--planner", "actuator"],
     "--planner does not apply"),
    (["plan", "evaluate", TABLE7, "--arc-radius", "-3"], "arc radius must be a finite number > 0"),
    (["plan", "a.json", "b.json", "--arc-radius", "40"], "expected at most one MAP.json"),
    (["plan", "--list-planners", "m.json"], "--list-planners takes no"),
    (["plan", "--arc-radius", "40", "--planner", "straight"],
     "--planner straight plans a multi-section robot: give --sections S, or one of algorithm1"),
    (["plan", "evaluate", "missing.csv", "--arc-radius", "40"], "missing.csv: cannot read"),
])
def test_plan_errors_exit_2(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("bendmap plan: error: ") and match in err
    assert err.count("\n") == 1


def test_evaluate_figure(tmp_path, capsys):
    fig = tmp_path / "fig11.png"
    assert main(["plan", "evaluate", TABLE7, "--arc-radius", "40", "--figure", str(fig)]) == 0
    assert fig.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert [p.name for p in tmp_path.iterdir()] == ["fig11.png"]


def test_plan_reference_map_json(tmp_path, capsys):
    out = tmp_path / "plan.csv"
    assert main(["plan", "--arc-radius", "40", "--arc-angle", "82.3", "--json", "-o", str(out)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["planner"] == "algorithm1" and len(data["steps"]) == 12
    s4 = data["steps"][3]
    assert set(s4) >= {"step", "theta_deg", "tl_g", "ts_g", "rss_mm", "mean_mm", "max_mm"}
    assert round(s4["theta_deg"]["proximal"], 2) == 10.03
    assert [round(s["theta_deg"]["proximal"], 2) for s in data["steps"][3:7]] == [10.03, 17.53, 18.78, 18.78]
    rows = out.read_text().splitlines()
    assert len(rows) == 13 and rows[4].startswith("4,17.5,1,")
    # the written plan evaluates to the same scores
    assert main(["plan", "evaluate", str(out), "--arc-radius", "40", "--json"]) == 0
    ev = json.loads(capsys.readouterr().out)["steps"]
    for a, b in zip(ev, data["steps"], strict=True):
        assert a["rss_mm"] == pytest.approx(b["rss_mm"], abs=1e-5)


def test_plan_other_planner_and_path_csv(tmp_path, capsys):
    pts = tmp_path / "path.csv"
    s = [i * 2.0 for i in range(31)]
    import math

    pts.write_text("x_mm,y_mm\n" + "\n".join(f"{60 * math.sin(v / 60)!r},{60 * (1 - math.cos(v / 60))!r}"
                                             for v in s) + "\n")
    assert main(["plan", "--path", str(pts), "--path-kind", "spline", "--planner", "actuator"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("planner: actuator") and "steps 4-12: rss mean" in text


def test_plan_map_file_unreadable(tmp_path, capsys):
    assert main(["plan", str(tmp_path / "nope.json"), "--arc-radius", "40"]) == 2
    assert "nope.json: cannot read map file: No such file" in capsys.readouterr().err


def test_plan_on_twin_reached_and_map_file(tmp_path, capsys):
    from bendmap.reference import reference_map
    from bendmap.statics.io import save_map

    mp = tmp_path / "map.json"
    save_map(reference_map(), mp)
    assert main(["plan", str(mp), "--arc-radius", "40", "--planner", "monotone", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verification"] == "digital twin, approach direct"
    for s in data["steps"]:
        r = s["reached"]
        assert set(r) >= {"theta_deg", "rss_mm", "mean_mm", "max_mm"}
        assert set(r["theta_deg"]) == {"distal", "middle", "proximal"}
    # the monotone schedule stays on the bending branch: the twin reaches the plan closely, up
    # to its stick-slip steps (about 1 deg just below the stop, i.e. < 1 mm of rss here)
    for s in data["steps"][3:]:
        assert abs(s["reached"]["rss_mm"] - s["rss_mm"]) < 1.0
    assert "reached_rss_mean_mm" in data["summary"]
    assert main(["plan", "--arc-radius", "40", "--no-twin", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["verification"] == "not verified (--no-twin)" and "reached" not in data["steps"][5]


def test_figure_file_type_checked(tmp_path, capsys):
    fig = tmp_path / "fig11.eps"
    assert main(["plan", "evaluate", TABLE7, "--arc-radius", "40", "--figure", str(fig)]) == 2
    assert "unknown figure file type 'eps'; valid: .png, .svg, .pdf" in capsys.readouterr().err
    assert not fig.exists()


def test_plan_figure_as_pdf(tmp_path, capsys):
    fig = tmp_path / "fig11.pdf"
    assert main(["plan", "--arc-radius", "40", "--no-twin", "--planner", "algorithm1",
                 "--figure", str(fig)]) == 0
    data = fig.read_bytes()
    assert data.startswith(b"%PDF-") and len(data) > 1000


@pytest.mark.parametrize(("argv", "match"), [
    (["plan", "--sections", "9", "--arc-radius", "60"], "--sections 9 is outside 1..8"),
    (["plan", "--sections", "4", "--arc-radius", "60", "--arc-angle", "90"],
     "needs at least 210 mm"),
    (["plan", "--sections", "2", "--arc-radius", "70", "--planner", "algorithm1"],
     "unknown planner 'algorithm1' for a multi-section robot; valid: sections-algorithm1"),
    (["plan", "--sections", "2", "--arc-radius", "70", "--execute", "closed-loop"],
     "--execute closed-loop: bendmap.control does not drive a multi-section robot yet"),
    (["plan", "--arc-radius", "40", "--approach", "relax-insert"],
     "--approach relax-insert relaxes the sections of a multi-section robot"),
    (["plan", "--arc-radius", "40", "--calibration-wrap", "on"],
     "--calibration-wrap sets the composed map of a multi-section robot: give --sections S"),
])
def test_plan_sections_errors_exit_2(argv, match, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1


def test_plan_sections_list_planners(capsys):
    assert main(["plan", "--sections", "4", "--list-planners"]) == 0
    assert capsys.readouterr().out.split() == ["sections-algorithm1", "sections-warm",
                                               "sections-warm-smooth", "sections-ftl",
                                               "sections-ftl-smooth", "sections-history",
                                               "straight"]


def test_execute_closed_loop_scores_reached_with_the_controller(capsys):
    import json

    assert main(["plan", "--arc-radius", "40", "--units", "2", "--execute", "closed-loop",
                 "--json"]) == 0
    closed = json.loads(capsys.readouterr().out)
    assert main(["plan", "--arc-radius", "40", "--units", "2", "--json"]) == 0
    opened = json.loads(capsys.readouterr().out)
    assert closed["verification"] == "digital twin, closed loop on the measured angles"
    assert opened["verification"].startswith("digital twin, approach")
    reached_c = [s["reached"]["theta_deg"] for s in closed["steps"] if s.get("reached")]
    reached_o = [s["reached"]["theta_deg"] for s in opened["steps"] if s.get("reached")]
    assert len(reached_c) == len(reached_o) > 0 and reached_c != reached_o
    assert [s["theta_deg"] for s in closed["steps"]] == [s["theta_deg"] for s in opened["steps"]]


def test_execute_closed_loop_needs_the_twin(capsys):
    assert main(["plan", "--arc-radius", "40", "--execute", "closed-loop", "--no-twin"]) == 2
    assert "--execute closed-loop runs the plan on the twin" in capsys.readouterr().err


def test_short_arc_is_refused_in_the_users_words(capsys):
    assert main(["plan", "--arc-radius", "5", "--no-twin"]) == 2
    err = capsys.readouterr().err
    assert err == ("bendmap plan: error: --arc-radius 5 --arc-angle 82.3: the arc is 7.182 mm "
                   "long, shorter than the 3-unit robot (3 x 17.5 = 52.5 mm) that is inserted "
                   "along it; give a longer arc (radius x angle), e.g. --arc-radius 37 at "
                   "82.3 deg\n")
    # the suggested radius is long enough
    assert main(["plan", "--arc-radius", "37", "--no-twin"]) == 0


def test_map_without_the_smaller_sizes_explains_insertion(tmp_path, capsys):
    from bendmap.reference import reference_sweeps
    from bendmap.sweeps.io import write_sweeps

    sw = reference_sweeps()
    write_sweeps(tmp_path / "s.csv", sw.take((sw.n_units == 2) & (sw.tl_g <= 300)))
    m2 = tmp_path / "m2.json"
    assert main(["fit", str(tmp_path / "s.csv"), "-o", str(m2)]) == 0
    capsys.readouterr()
    assert main(["plan", str(m2), "--units", "2", "--arc-radius", "40", "--no-twin"]) == 2
    err = capsys.readouterr().err
    assert err == (f"bendmap plan: error: {m2}: a map of 2-unit robots; planning for --units 2 "
                   "needs a map for every number of units outside the channel during insertion "
                   "(1..2); missing: 1 (fit it from sweeps of robots of 1..2 units)\n")


@pytest.fixture(scope="module")
def sections2_map_file(sections2, tmp_path_factory):
    from bendmap.statics.io_sections import save_sections_map

    path = tmp_path_factory.mktemp("plan_sections") / "map2.json"
    save_sections_map(sections2[1], path)
    return path


@pytest.mark.parametrize(("name", "magic"), [("fig.png", b"\x89PNG\r\n\x1a\n"),
                                             ("fig.pdf", b"%PDF-"), ("fig.svg", b"<?xml")])
def test_plan_sections_figure_writes_both_panels(sections2_map_file, tmp_path, capsys, name,
                                                 magic):
    fig, csv = tmp_path / name, tmp_path / "plan.csv"
    assert main(["plan", "--sections", "2", str(sections2_map_file), "--arc-radius", "70",
                 "--arc-angle", "90", "--planner", "straight", "--no-twin", "--step-mm", "8.75",
                 "--figure", str(fig), "-o", str(csv)]) == 0
    data = fig.read_bytes()
    assert data.startswith(magic) and len(data) > 5000
    assert csv.read_text().startswith("step,depth_mm,n_outside,n_active,")
    if name.endswith(".svg"):  # both panels: the insertion (a) and the tensions (b)
        text = data.decode()
        assert "(a) straight: steps 4, 8, 12" in text and "(b) straight: tensions" in text
    assert "planner: straight (2 sections, 6 units)" in capsys.readouterr().out


def test_plan_sections_bad_figure_type_fails_before_planning(sections2_map_file, tmp_path,
                                                             capsys):
    fig, csv = tmp_path / "fig.jpg", tmp_path / "plan.csv"
    assert main(["plan", "--sections", "2", str(sections2_map_file), "--arc-radius", "70",
                 "--arc-angle", "90", "--planner", "straight", "--no-twin",
                 "--figure", str(fig), "-o", str(csv)]) == 2
    err = capsys.readouterr().err
    assert "fig.jpg: unknown figure file type 'jpg'; valid: .png, .svg, .pdf" in err
    assert err.count("\n") == 1
    assert not fig.exists() and not csv.exists()  # nothing written


def test_plan_sections_history_planner_refuses_a_map_file_without_branches(sections2_map_file,
                                                                          capsys):
    assert main(["plan", "--sections", "2", str(sections2_map_file), "--arc-radius", "70",
                 "--arc-angle", "90", "--planner", "sections-history", "--no-twin"]) == 2
    err = capsys.readouterr().err
    assert ("map2.json: field 'release_joints': the map holds no releasing branches (schema "
            "version 1, or saved without them)") in err and err.count("\n") == 1


def test_plan_sections_history_planner_reads_the_branches_of_a_v2_map_file(sections2_release,
                                                                          tmp_path, capsys):
    import json

    from bendmap.statics.io_sections import save_sections_map

    _, rel = sections2_release
    path = tmp_path / "map2r.json"
    save_sections_map(rel.smap, path, rel)  # what `bendmap fit` writes for section sweeps
    assert main(["plan", "--sections", "2", str(path), "--arc-radius", "70", "--arc-angle", "90",
                 "--planner", "sections-history", "--no-twin", "--step-mm", "17.5",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["planner"] == "sections-history" and len(doc["steps"]) >= 1


def test_plan_sections_default_planner_with_a_map_file_is_ftl(sections2_map_file, capsys):
    import json

    assert main(["plan", "--sections", "2", str(sections2_map_file), "--arc-radius", "70",
                 "--arc-angle", "90", "--no-twin", "--step-mm", "17.5", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["planner"] == "sections-ftl"


@pytest.mark.parametrize(("extra", "with_file", "want"), [
    ([], False, True), (["--calibration-wrap", "off"], False, False),
    ([], True, False), (["--calibration-wrap", "on"], True, True)])
def test_plan_sections_calibration_wrap_defaults(extra, with_file, want, sections2_release,
                                                 monkeypatch, tmp_path, capsys):
    """On for the map fitted from twin sweeps, the file's own setting for a MAP.json (off for
    a `bendmap fit` map), and --calibration-wrap overrides both."""
    from bendmap.errors import DataError
    from bendmap.planning import sections_registry as reg
    from bendmap.robot import default_robot
    from bendmap.statics.io_sections import save_sections_map

    _, rel = sections2_release
    seen = []

    def fake_plan(name, path, smap, desc, **kw):
        seen.append(smap)
        raise DataError("planned")

    monkeypatch.setattr(reg, "cached_sections_release", lambda d, f: rel)
    monkeypatch.setattr(reg, "plan_sections", fake_plan)
    monkeypatch.setattr("bendmap.planning.sections_insertion.sections_insertion_steps",
                        lambda *a, **k: None)
    ops = []
    if with_file:
        save_sections_map(rel.smap, tmp_path / "map.json", rel)
        ops = [str(tmp_path / "map.json")]
    assert default_robot(2).n_sections == 2
    argv = ["plan", "--sections", "2", *ops, "--arc-radius", "70", "--planner",
            "sections-history", *extra]
    assert main(argv) == 2 and "planned" in capsys.readouterr().err
    (smap,) = seen
    assert smap.smap.calibration_wrap is want
    assert not rel.smap.calibration_wrap  # the cached fit itself is left as it is


def test_plan_without_sections_refuses_a_sections_map_saying_to_add_sections(
        sections2_map_file, capsys):
    """A multi-section map given without --sections: one line that says to add it (it was a
    schema error naming the one-section map's schema)."""
    assert main(["plan", str(sections2_map_file), "--arc-radius", "70", "--no-twin"]) == 2
    err = capsys.readouterr().err
    assert err == (f"bendmap plan: error: {sections2_map_file}: a multi-section map (2 sections); "
                   "plan it with --sections 2\n")


def test_plan_help_names_the_sections_planners_defaults(capsys):
    from bendmap._cli._plan_sections import (
        DEFAULT_SECTIONS_PLANNER,
        DEFAULT_SECTIONS_PLANNER_WITH_MAP,
    )

    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    import re

    text = re.sub(r"-\s+", "-", " ".join(capsys.readouterr().out.split()))  # argparse wraps at "-"
    assert f"(default {DEFAULT_SECTIONS_PLANNER}, {DEFAULT_SECTIONS_PLANNER_WITH_MAP} with a " \
           "MAP.json)" in text


def test_plan_sections_refuses_a_map_of_other_tendon_arms(sections2, tmp_path, capsys):
    """Sections of three units but other arms passed the units check and were planned with
    the default robot's geometry: refused in one line naming the arms."""
    import dataclasses

    from bendmap.statics.io_sections import save_sections_map

    smap = dataclasses.replace(sections2[1], arm_mm=(7.0, 6.5))
    path = tmp_path / "arms.json"
    save_sections_map(smap, path)
    assert main(["plan", "--sections", "2", str(path), "--arc-radius", "70", "--no-twin"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"bendmap plan: error: {path}: a map of tendon arms 7, 6.5 mm; bendmap "
                          "plan --sections 2 plans the default robot (arms 8.5, 8.36799 mm)")
    assert err.count("\n") == 1
