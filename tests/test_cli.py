import argparse
import os
import re
import subprocess
import sys
from pathlib import Path

from bendmap.cli import build_parser, main


def test_no_command_exits_2(capsys):
    assert main([]) == 2
    err = capsys.readouterr().err
    assert err.startswith("usage: bendmap ") and "fit a statics map to a sweep CSV file" in err


ROOT = Path(__file__).resolve().parents[1]


def _env():
    src = str(ROOT / "src")
    return {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}


def test_module_entry_point_version():
    out = subprocess.run([sys.executable, "-m", "bendmap", "--version"], capture_output=True,
                         text=True, check=True, env=_env())
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    version = re.search(r'^version = "([^"]+)"$', pyproject, flags=re.M).group(1)
    assert out.stdout.strip() == f"bendmap {version}"  # the packaged version


def test_parser_builds():
    parser = build_parser()
    assert parser.prog == "bendmap"
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    # the commands of the README tour (run there as written) are registered
    assert {"demo", "fit", "inverse", "forward", "solve", "simulate", "twin", "validate", "plan",
            "acquire", "export", "report", "plot"} <= set(sub.choices)
    for name, p in sub.choices.items():
        assert callable(p.get_default("func")), name  # every command has a handler
