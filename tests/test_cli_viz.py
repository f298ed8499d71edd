"""``bendmap plot`` and ``bendmap report`` from the command line."""

from __future__ import annotations

import pytest
from matplotlib.image import imread

from _viz_synth import synthetic_sweeps
from bendmap.cli import main
from bendmap.sweeps.io import write_sweeps
from bendmap.viz.results import plot_validation_grid as _REAL_GRID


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
    assert "unknown figure file type '.jpg'; valid: .png, .svg, .pdf" in capsys.readouterr().err
    assert main(["plot", "loops", "--sweeps", str(sweeps_csv), "--tl", "1,a",
                 "-o", str(tmp_path / "x.png")]) == 2
    assert "--tl: expected comma-separated numbers, got '1,a'" in capsys.readouterr().err


def test_report_command_writes_html_and_markdown(sweeps_csv, tmp_path, capsys):
    out = tmp_path / "rep"
    assert main(["report", "--sweeps", str(sweeps_csv), "-o", str(out), "--skip",
                 "validation"]) == 0
    page = (out / "report.html").read_text()
    md = (out / "report.md").read_text()
    assert "Not computed: skipped on request (--skip validation)" in page
    # the 3-unit plan cannot be made from 1- and 2-unit sweeps, and the page says so
    assert "the statics map has no 3-unit curves" in page
    assert page.count("data:image/png;base64,") == len(list((out / "figures").glob("*.png"))) >= 4
    assert "## Sweeps: T_s vs theta (Figures 3-5)" in md
    assert "wrote" in capsys.readouterr().out
    assert main(["report", "--sweeps", str(sweeps_csv), "-o", str(out), "--skip", "fits"]) == 2
    assert "cannot skip fits; valid: validation, plans" in capsys.readouterr().err


def test_export_command_writes_c_and_table(tmp_path, capsys):
    out = tmp_path / "c"
    assert main(["export", "--c", str(out), "--table", "--table-points", "64",
                 "--prefix", "tdcr"]) == 0
    printed = capsys.readouterr().out
    assert sorted(p.name for p in out.iterdir()) == ["tdcr_map.c", "tdcr_map.h", "tdcr_table.c"]
    bound = float(printed.split("interpolation error bound ")[1].split(" g")[0])
    assert bound > 0 and "64 angles per level" in printed
    assert f"{bound:.4g} gf over all maps" in (out / "tdcr_table.c").read_text()
    assert main(["export", "--c", str(out), "--prefix", "9x"]) == 2
    assert "prefix '9x' must be a C identifier" in capsys.readouterr().err
    assert main(["export", str(tmp_path / "missing.json"), "--c", str(out)]) == 2
    assert "missing.json: cannot read map file: No such file" in capsys.readouterr().err


def test_export_from_a_saved_map_equals_the_embedded_one(tmp_path, capsys):
    from bendmap.reference import reference_map
    from bendmap.statics.io import save_map

    save_map(reference_map(), tmp_path / "map.json")
    assert main(["export", str(tmp_path / "map.json"), "--c", str(tmp_path / "a")]) == 0
    assert main(["export", "--c", str(tmp_path / "b")]) == 0
    capsys.readouterr()
    a = (tmp_path / "a" / "bendmap_map.c").read_text().split("\n", 1)[1]
    b = (tmp_path / "b" / "bendmap_map.c").read_text().split("\n", 1)[1]
    assert a == b  # the same tables, whether the map was saved and loaded or built


def test_plot_plan_and_shape(tmp_path, capsys):
    assert main(["plot", "plan", "--planner", "algorithm1", "-o", str(tmp_path / "p.png")]) == 0
    img = imread(tmp_path / "p.png")
    assert img.shape[1] > 2.5 * img.shape[0]  # three panels, Figure 11 a-c
    assert main(["plot", "plan", "--planner", "algorithm1", "-o", str(tmp_path / "p.svg")]) == 0
    assert "algorithm1" in (tmp_path / "p.svg").read_text()  # the title names the planner
    assert main(["plot", "shape", "--units", "3", "--tl", "300", "--ts", "500,3000",
                 "-o", str(tmp_path / "s.svg")]) == 0
    svg = (tmp_path / "s.svg").read_text()
    assert svg.startswith("<?xml")
    # one labelled shape per --ts value, under the title naming the robot and T_l
    assert "<!-- $T_s$ = 500 gf -->" in svg and "<!-- $T_s$ = 3000 gf -->" in svg
    assert "<!-- 3-unit robot at $T_l$ = 300 g -->" in svg
    assert main(["plot", "shape", "--units", "3", "--tl", "300,400", "--ts", "500",
                 "-o", str(tmp_path / "s.png")]) == 2
    assert "give one --tl G and one or more --ts G" in capsys.readouterr().err


@pytest.fixture(scope="module")
def cubic_map_json(tmp_path_factory):
    """A map of the 1-unit reference sweeps fitted with cubics only (the default picks 3-5)."""
    from bendmap.reference import reference_sweeps
    from bendmap.statics.fit_settings import FitSettings
    from bendmap.statics.io import save_map
    from bendmap.statics.map import map_from_sweeps

    sw = reference_sweeps()
    path = tmp_path_factory.mktemp("cli") / "cubic.json"
    save_map(map_from_sweeps(sw.take(sw.n_units == 1), FitSettings(orders=(3,))), path)
    return path


def _plotted_validation(monkeypatch, tmp_path, *extra):
    """The columns handed to plot_validation_grid by ``bendmap plot validation``, and the PNG."""
    import bendmap.viz.results as results

    seen = {}
    real = _REAL_GRID

    def spy(data, units, **kw):
        seen.update(data)
        return real(data, units, **kw)

    monkeypatch.setattr(results, "plot_validation_grid", spy)
    out = tmp_path / f"v{len(list(tmp_path.iterdir()))}.png"
    assert main(["plot", "validation", *extra, "-o", str(out)]) == 0
    return seen, out.read_bytes()


@pytest.fixture(scope="module")
def default_validation(tmp_path_factory):
    """What ``bendmap plot validation`` draws without --map or --sweeps (the reference)."""
    with pytest.MonkeyPatch.context() as mp:
        return _plotted_validation(mp, tmp_path_factory.mktemp("default"))


def test_plot_validation_uses_the_given_map(default_validation, cubic_map_json, monkeypatch,
                                            tmp_path, capsys):
    default, png_default = default_validation
    cubic, png_cubic = _plotted_validation(monkeypatch, tmp_path, "--map", str(cubic_map_json))
    assert list(default) == list(cubic) == ["paper", "bendmap"]
    # the same targets, other commands: the paper method's measured angles move
    assert (default["paper"]["theta_target_deg"] == cubic["paper"]["theta_target_deg"]).all()
    assert not (default["paper"]["theta_measured_deg"]
                == cubic["paper"]["theta_measured_deg"]).all()
    assert png_default != png_cubic


def test_plot_validation_uses_the_given_sweeps_and_hysteresis_map(default_validation, sweeps_csv,
                                                                  monkeypatch, tmp_path, capsys):
    from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
    from bendmap.statics.io_hysteresis import save_hysteresis_map
    from bendmap.sweeps.io import read_sweeps

    default = default_validation[0]
    synth, _ = _plotted_validation(monkeypatch, tmp_path, "--sweeps", str(sweeps_csv))
    assert list(synth) == ["paper", "bendmap"]
    assert not (default["paper"]["theta_measured_deg"].size
                == synth["paper"]["theta_measured_deg"].size
                and (default["paper"]["theta_measured_deg"]
                     == synth["paper"]["theta_measured_deg"]).all())
    hmap = tmp_path / "h.json"
    save_hysteresis_map(hmap, hysteresis_map_from_sweeps(read_sweeps(sweeps_csv)))
    only_ours, _ = _plotted_validation(monkeypatch, tmp_path, "--map", str(hmap))
    assert list(only_ours) == ["bendmap"]  # the paper method needs a statics map


def test_plot_sweeps_honours_or_refuses_tl(sweeps_csv, tmp_path, capsys, monkeypatch):
    """``plot sweeps --tl`` draws only those levels; a level the sweeps lack is refused."""
    from bendmap.sweeps.io import read_sweeps
    from bendmap.viz import sweeps as plots

    drawn = []
    real = plots.plot_sweeps_grid

    def spy(sweeps, n_units, **kw):
        drawn.append((sorted(set(sweeps.tl_g.tolist())), sorted((kw["fits"] or {})["unit"])))
        return real(sweeps, n_units, **kw)

    monkeypatch.setattr(plots, "plot_sweeps_grid", spy)
    have = sorted(set(read_sweeps(sweeps_csv).tl_g.tolist()))
    out = tmp_path / "s.png"
    assert main(["plot", "sweeps", "--sweeps", str(sweeps_csv), "--tl", f"{have[0]:g}",
                 "-o", str(out)]) == 0
    assert main(["plot", "sweeps", "--sweeps", str(sweeps_csv), "-o", str(out)]) == 0
    assert drawn == [([have[0]], [have[0]]), (have, have)] and len(have) > 1
    capsys.readouterr()
    assert main(["plot", "sweeps", "--sweeps", str(sweeps_csv), "--tl", "123", "-o",
                 str(tmp_path / "x.png")]) == 2
    assert "--tl 123: no 1-unit sweeps at T_l 123 g; levels: " in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_figures_page_names_every_plot_kind():
    """docs/figures.md lists the KINDs of `bendmap plot` (it had left out `sections`)."""
    import re
    from pathlib import Path

    from bendmap._cli.viz import PLOT_KINDS

    page = (Path(__file__).resolve().parents[1] / "docs" / "figures.md").read_text()
    listed = page.split("with KIND one of ", 1)[1].split("(see", 1)[0]
    assert tuple(re.findall(r"`(\w+)`", listed)) == PLOT_KINDS
