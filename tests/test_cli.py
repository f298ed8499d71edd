import os
import subprocess
import sys
from pathlib import Path

from bendmap.cli import build_parser, main


def test_no_command_exits_2(capsys):
    assert main([]) == 2
    assert "usage" in capsys.readouterr().err


def _env():
    src = str(Path(__file__).resolve().parents[1] / "src")
    return {**os.environ, "PYTHONPATH": src + os.pathsep + os.environ.get("PYTHONPATH", "")}


def test_module_entry_point_version():
    out = subprocess.run([sys.executable, "-m", "bendmap", "--version"], capture_output=True,
                         text=True, check=True, env=_env())
    assert out.stdout.startswith("bendmap ")


def test_parser_builds():
    assert build_parser().prog == "bendmap"
