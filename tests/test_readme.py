"""The README's set-up commands and its tour: every command runs as written (from a folder laid
out like the repository root), so the README cannot go stale."""

import shlex
import shutil
from pathlib import Path

import pytest

from bendmap.cli import main

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
# run elsewhere in the suite (tests/test_demo.py, tests/test_report*.py); too slow to repeat here
SLOW = ("demo", "report")


def _tour() -> list[str]:
    block = README.split("From the repository root", 1)[1].split("```", 2)[1]
    return [line.split("#", 1)[0].strip() for line in block.splitlines()
            if line.startswith("bendmap ")]


def test_readme_opens_with_the_two_setup_commands():
    first_block = README.split("```", 2)[1].strip().splitlines()
    assert first_block == ["python3 -m pip install . && bendmap demo",
                           "python3 -m pip install '.[test]' && python3 -m pytest"]


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8")
    assert "python3 -m pip install --quiet '.[test]'" in ci and "python3 -m pytest" in ci


def test_tour_commands_run_as_written(tmp_path, monkeypatch, capsys):
    (tmp_path / "examples").mkdir()
    shutil.copy(ROOT / "examples" / "bench_sim.toml", tmp_path / "examples")
    paper = tmp_path / "src" / "bendmap" / "data" / "paper"
    paper.mkdir(parents=True)
    shutil.copy(ROOT / "src" / "bendmap" / "data" / "paper" / "table7_path_plan_arc.csv", paper)
    (tmp_path / "out").mkdir()  # what `bendmap demo --out out/` would have written first
    shutil.copy(ROOT / "src" / "bendmap" / "data" / "reference_sweeps.csv", tmp_path / "out")
    monkeypatch.chdir(tmp_path)
    commands = _tour()
    assert len(commands) >= 10 and commands[0].startswith("bendmap demo")
    ran = 0
    for command in commands:
        argv = shlex.split(command)[1:]
        if argv[0] in SLOW:
            continue
        rc = main(argv)
        err = capsys.readouterr().err
        assert rc == 0, f"{command!r} exited {rc}: {err}"
        ran += 1
    assert ran == len(commands) - 2
    assert (tmp_path / "map.json").exists() and (tmp_path / "acquired.csv").exists()
    assert any((tmp_path / "firmware").glob("*.c"))


@pytest.mark.parametrize("name", sorted(p.stem for p in (ROOT / "docs").glob("*.md")))
def test_every_docs_page_is_linked_from_the_readme(name):
    assert f"[`docs/{name}.md`](docs/{name}.md)" in README


def test_readme_names_every_optional_extra():
    try:
        import tomllib
    except ModuleNotFoundError:  # Python 3.10
        import tomli as tomllib
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    section = README.split("## Optional extras", 1)[1].split("\n## ", 1)[0]
    for name in extras:
        assert f"`bendmap[{name}]`" in section, name
