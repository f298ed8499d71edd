"""``-q``, ``-v``, ``--progress``: logging and progress on stderr (bendmap._cli._progress)."""

import ast
import io
import logging
from pathlib import Path

import pytest

from bendmap._cli._progress import ProgressHandler
from bendmap.cli import main

SIM = ["simulate", "--units", "1", "--tl", "100,300"]


def test_progress_lines_only_when_asked(tmp_path, capsys):
    assert main([*SIM, "-o", str(tmp_path / "a.csv"), "--progress"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err == ["simulating 2 sweeps on the twin (sizes 1)",
                   "[1/2] simulate: 1 of 2 sweeps done", "[2/2] simulate: 2 of 2 sweeps done"]
    assert main([*SIM, "-o", str(tmp_path / "b.csv")]) == 0  # stderr is not a terminal
    assert capsys.readouterr().err == ""
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_verbose_and_quiet(tmp_path, capsys):
    assert main(["-v", *SIM, "-o", str(tmp_path / "a.csv")]) == 0
    assert capsys.readouterr().err == "bendmap simulate: simulating 2 sweeps on the twin (sizes 1)\n"
    assert main(["-vv", *SIM, "-o", str(tmp_path / "a.csv")]) == 0
    assert "bendmap simulate: simulate: 2 of 2 sweeps done" in capsys.readouterr().err
    argv = ["forward", "--units", "1", "--tl", "400", "--ts", "9000"]
    assert main(argv) == 0
    assert "bendmap forward: warning: T_s=9000 g is above" in capsys.readouterr().err
    assert main(["-q", *argv]) == 0
    assert capsys.readouterr().err == ""
    assert main(["-q", *SIM, "-o", str(tmp_path / "q.csv"), "--progress"]) == 0
    assert capsys.readouterr().err == ""


def test_validate_reports_every_trial(capsys):
    assert main(["validate", "--units", "1", "--grid", "10,12x400", "--progress"]) == 0
    err = capsys.readouterr().err.splitlines()
    assert err[0] == "validating bendmap on twin (n_units=1, approach bend): 2 trials"
    assert [e.split("]")[0] for e in err[1:]] == ["[1/2", "[2/2"]


def test_the_logger_is_restored_after_each_command(tmp_path):
    logger = logging.getLogger("bendmap")
    before = (logger.level, logger.propagate, list(logger.handlers))
    assert main(["-v", *SIM, "-o", str(tmp_path / "a.csv"), "--progress"]) == 0
    assert main(["plan", "--arc-radius", "1", "--no-twin"]) == 2
    assert (logger.level, logger.propagate, list(logger.handlers)) == before


def test_progress_on_a_terminal_rewrites_one_line():
    stream = io.StringIO()
    h = ProgressHandler(stream, in_place=True)
    log = logging.getLogger("bendmap.test_progress")
    log.addHandler(h)
    log.setLevel(logging.DEBUG)
    try:
        log.debug("step", extra={"progress": (1, 3)})
        log.debug("not a step: hidden")
        log.info("a stage")
        log.warning("a warning: not progress")
    finally:
        log.removeHandler(h)
        h.close()
    assert stream.getvalue() == "\r\x1b[K[1/3] step\r\x1b[Ka stage\r\x1b[K"


def test_the_library_never_prints():
    root = Path(__file__).resolve().parents[1] / "src" / "bendmap"
    offenders = []
    for path in root.rglob("*.py"):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("_cli/") or rel == "cli.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "print":
                offenders.append(f"{rel}:{node.lineno}")
    assert offenders == []


@pytest.mark.parametrize("cmd", [["demo"], ["validate"], ["report"], ["simulate"]])
def test_long_commands_take_progress(cmd, capsys):
    with pytest.raises(SystemExit):
        main([*cmd, "--help"])
    assert "--progress" in capsys.readouterr().out


@pytest.mark.parametrize("before, after", [(["-v"], []), ([], ["-v"]), (["-vv"], []),
                                           ([], ["-vv"]), (["-q"], []), ([], ["-q"])])
def test_quiet_and_verbose_before_or_after_the_subcommand(tmp_path, capsys, before, after):
    out = tmp_path / "a.csv"
    assert main([*before, *SIM, "-o", str(out), "--progress", *after]) == 0
    err = capsys.readouterr().err
    flag = (before + after)[0]
    if flag == "-q":
        assert err == ""
    else:
        assert err.startswith("bendmap simulate: simulating 2 sweeps on the twin (sizes 1)\n")
        assert ("simulate: 2 of 2 sweeps done" in err) == (flag == "-vv")


@pytest.mark.parametrize("argv", [["-q", *SIM, "-o", "x.csv", "-v"], [*SIM, "-q", "-v"]])
def test_quiet_and_verbose_together_are_refused(capsys, argv):
    with pytest.raises(SystemExit) as info:
        main(argv)
    err = capsys.readouterr().err
    assert info.value.code == 2 and err.count("\n") == 1
    assert "not allowed with argument" in err and "-q/--quiet" in err


def test_every_subcommand_takes_quiet_and_verbose():
    from bendmap._cli._progress import subparsers_of
    from bendmap.cli import build_parser

    subs = subparsers_of(build_parser())
    assert len(subs) > 15 and any(p.prog == "bendmap plan evaluate" for p in subs)
    for p in subs:
        assert {"-q", "--quiet", "-v", "--verbose"} <= set(p._option_string_actions), p.prog


def test_an_open_progress_line_is_ended_before_a_prompt():
    stream = io.StringIO()
    h = ProgressHandler(stream, in_place=True)
    h.emit(logging.LogRecord("bendmap", logging.DEBUG, "", 0, "step", (), None))
    h.end_line()
    h.end_line()  # nothing open any more
    h.close()
    assert stream.getvalue() == "\r\x1b[Kstep\n"


@pytest.mark.parametrize("flags", [[], ["--progress"], ["-v"], ["--progress", "-q"]])
def test_calibrate_twin_script_shows_its_stages(monkeypatch, capsys, flags):
    import importlib.util
    from types import SimpleNamespace

    path = Path(__file__).resolve().parents[1] / "scripts" / "calibrate_twin.py"
    spec = importlib.util.spec_from_file_location("calibrate_twin_script", path)
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    fit = SimpleNamespace(variant=SimpleNamespace(name="base", free=("a", "b")), rss=1.5,
                          bic=3.25, params=None)
    monkeypatch.setattr(script, "run_calibration", lambda: ([fit, fit], fit))
    monkeypatch.setattr(script, "params_equal", lambda a, b, rel: True)
    assert script.main(["--check", *flags]) == 0
    out = capsys.readouterr()
    assert out.out.splitlines()[-2:] == ["selected: base", "reproduces the shipped parameters"]
    stages = [f"calibrating the twin: fitting {len(script.VARIANTS)} model variants (up to "
              f"{script.CALIBRATION_STARTS} starts each; minutes)", "calibrated: 2 fits, selected base"]
    expected = {(): [], ("--progress",): stages, ("--progress", "-q"): [],
                ("-v",): [f"bendmap calibrate_twin: {s}" for s in stages]}[tuple(flags)]
    assert out.err.splitlines() == expected
