"""``bendmap plot`` and ``bendmap report`` from the command line."""

from __future__ import annotations

import pytest
from matplotlib.image import imread

from _viz_synth import synthetic_sweeps
from bendmap.cli import main
from bendmap.sweeps import write_sweeps


@pytest.fixture(scope="module")
def sweeps_csv(tmp_path_factory):
    p = tmp_path_factory.mktemp("cli") / "sweeps.csv"
    write_sweeps(p, synthetic_sweeps(sizes=(1, 2), n_samples=20, noise_deg=0.05))
    return p


def test_plot_sweeps_and_loops_files(sweeps_csv, tmp_path, capsys):
    out = tmp_path / "s.png"
    assert main(["plot", "sweeps", "--sweeps", str(sweeps_csv), "--units", "2", "--no-fits",
                 "-o", str(out)]) == 0
    assert imread(out).shape[1] > 2 * imread(out).shape[0]  # two panels side by side
    assert f"wrote {out}" in capsys.readouterr().out
    svg = tmp_path / "l.svg"
    assert main(["plot", "loops", "--sweeps", str(sweeps_csv), "--tl", "100,1000",
                 "-o", str(svg)]) == 0
    text = svg.read_text()
    assert "<svg" in text and text.count("<g id=\"axes_") == 2


def test_plot_errors_are_one_line(sweeps_csv, tmp_path, capsys):
    assert main(["plot", "loops", "--sweeps", str(sweeps_csv), "--tl", "150",
                 "-o", str(tmp_path / "x.png")]) == 2
    assert "no sweeps for n_units=1 at T_l = 150 g" in capsys.readouterr().err
    assert main(["plot", "loops", "--sweeps", str(sweeps_csv), "-o", str(tmp_path / "x.jpg")]) == 2
    assert "unknown figure file type '.jpg'; valid: .png, .svg" in capsys.readouterr().err
    assert main(["plot", "loops", "--sweeps", str(sweeps_csv), "--tl", "1,a",
                 "-o", str(tmp_path / "x.png")]) == 2
    assert "--tl: expected comma-separated numbers, got '1,a'" in capsys.readouterr().err


def test_report_command_writes_html_and_markdown(sweeps_csv, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["report", "--sweeps", str(sweeps_csv), "-o", str(out)]) == 0
    page = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    assert page.count("data:image/png;base64,") == len(list((out / "figures").glob("*.png"))) >= 4
    assert "## Sweeps: T_s vs theta (Figures 3-5)" in md
    assert "wrote" in capsys.readouterr().out
