"""The report built from the embedded reference data: every section present, published values
beside computed ones, plans from the registered planners."""

from __future__ import annotations

import re

import numpy as np
import pytest

from bendmap import published
from bendmap.pipeline import report_inputs
from bendmap.reference import reference_map
from bendmap.report.build import build_sections
from bendmap.report.document import render_html
from bendmap.viz.data import (
    fit_rows_from_map,
    fits_from_map,
    inverse_at_paper_points,
    onset_tables_from_map,
    shapes_from_tensions,
)


@pytest.fixture(scope="module")
def smap():
    return reference_map()


@pytest.fixture(scope="module")
def small_validation():
    """The protocol on a reduced grid (the full one runs in the demo), both methods."""
    from bendmap.validation.runs import demo_validation
    from bendmap.validation.settings import ValidationSettings

    return demo_validation(seed=0, sizes=(2,), approaches=("bend", "mixed"),
                           settings=ValidationSettings(theta_deg=(12.0,), tl_g=(400.0,)))


@pytest.fixture(scope="module")
def sections(smap, small_validation):
    return {s.title.split(" (")[0].split(":")[0]: s
            for s in build_sections(report_inputs(statics_map=smap, validation=small_validation))}


def test_every_section_is_present_in_order(sections):
    assert list(sections) == ["Sweeps", "Bending onset", "Curve fits",
                              "Inverse statics at the paper's points", "Bending-releasing loops",
                              "Validation", "Path plan on the R = 40 mm arc",
                              "Multi-section robots"]
    stems = {f.stem for s in sections.values() for f in s.figures}
    assert {"sweeps_1units", "sweeps_2units", "sweeps_3units", "loops_1units", "loops_3units",
            "plan_algorithm1", "plan_actuator", "sections_shape", "sections_errors"} <= stems


def test_multisection_section_from_the_pipeline(sections):
    """S = 1, 2 composed and isolated on the twin; the coupled S = 2 is worse isolated."""
    rows = {(r[0], r[1]): r for r in sections["Multi-section robots"].tables[0].rows}
    assert set(rows) == {(s, m) for s in (1, 2) for m in ("composed", "isolated")}
    assert rows[1, "composed"][2] == rows[1, "isolated"][2]  # one section: the same map
    assert rows[2, "isolated"][2] > 2 * rows[2, "composed"][2]
    assert rows[2, "composed"][5] == 6 and rows[2, "composed"][6] == 0


def test_onset_tables_beside_published(sections, smap):
    t1 = sections["Bending onset"].tables[0]
    row = next(r for r in t1.rows if r[0] == 500.0)
    assert row[3] == 766.0 and row[6] == 2.5  # published T_s and theta after bending
    um = smap.unit_map(1, "unit")
    assert row[2] == pytest.approx(float(um.ts_onset_g[list(um.levels_g).index(500.0)]))
    assert len(sections["Bending onset"].tables) == 3


def test_fit_summary_and_inverse_points(sections, smap):
    summary = sections["Curve fits"].tables[0].rows
    assert [r[4] for r in summary] == [0.9961, 0.9939, 0.9914]
    assert all(0.9 < r[2] <= 1.0 for r in summary)
    inv = sections["Inverse statics at the paper's points"].tables
    assert [len(t.rows) for t in inv] == [len(published.inverse_statics_table(n)["ts_g"]) for n in (1, 2, 3)]
    ours = inverse_at_paper_points(smap)
    pub = published.inverse_statics_table(2)
    assert inv[1].rows[0][3] == pytest.approx(ours[2][0])
    direct = smap.ts_from_theta(float(pub["theta_target_deg"][0]), float(pub["tl_g"][0]),
                                n_units=2, unit=str(pub["unit"][0]))
    assert ours[2][0] == pytest.approx(direct)


def test_plan_section_matches_the_planner(sections, smap):
    from bendmap.planning import arc_path
    from bendmap.planning.registry import get_planner

    plan = get_planner("algorithm1")(arc_path(40.0, 82.3), smap, n_units=3)
    sec = sections["Path plan on the R = 40 mm arc"]
    summary = {r[0]: r for r in sec.tables[0].rows}
    assert summary["algorithm1"][1] == pytest.approx(plan.summary(4)["rss_mean_mm"])
    assert summary["algorithm1"][6] == published.PUBLISHED_PLAN_MEAN_MM
    table = sec.tables[1]
    assert [r[0] for r in table.rows] == list(range(4, 13))
    assert table.rows[0][7] == 1.11  # published rss at step 4
    html = render_html([sec])
    assert "Table 7 analogue, planner actuator" in html
    assert all(np.isfinite(r[-1]) for r in table.rows)  # reached rss column
    assert "applied to the digital twin" in sec.paragraphs[0]


def test_validation_section_both_methods(sections, small_validation):
    sec = sections["Validation"]
    rows = {(r[1], r[2]): r for r in sec.tables[0].rows}
    assert set(rows) == {("bend", "paper"), ("bend", "bendmap"), ("mixed", "paper"),
                         ("mixed", "bendmap")}
    for res in small_validation:
        row = rows[(res.settings.approach, res.method)]
        assert row[5] == pytest.approx(res.summary()["mean_abs_error_deg"])
        assert row[3] == 2 * (2 if res.settings.approach == "mixed" else 1)  # 2 units
    assert rows[("bend", "paper")][10:] == (0.7, 6.6)  # published 2-unit averages
    (fig,) = sec.figures
    assert fig.stem == "validation_2units"
    assert "twin (seed 0)" in sec.paragraphs[0]


def test_plot_adapters(smap):
    fits = fits_from_map(smap)
    th, ts = fits[3]["middle"][500.0]
    # at a calibrated level the map reproduces that level's fitted curve
    inside = (th > smap.unit_map(3, "middle").theta_onset_deg[3]) & (th < 18.0)
    np.testing.assert_allclose(
        ts[inside], smap.ts_from_theta(th[inside], 500.0, n_units=3, unit="middle"), rtol=1e-9)
    onsets = onset_tables_from_map(smap)
    assert list(onsets[3]["unit"][:3]) == ["distal", "middle", "proximal"]
    rows = fit_rows_from_map(smap)
    assert len(rows) == sum(len(um.levels_g) for um in smap.unit_maps)
    fits_in_order = [f for um in smap.unit_maps for f in um.curves]
    for r, fit in zip(rows, fits_in_order, strict=True):
        assert re.fullmatch(r"poly\d(\+poly\d @ \d+\.\d deg)?", r["model"]), r["model"]
        assert ("@" in r["model"]) == (len(fit.pieces) == 2) and r["r2"] == fit.r2
    shapes = shapes_from_tensions(smap, 3, 300.0, [300.0, 3000.0])
    straight, bent = shapes.values()
    np.testing.assert_allclose(straight, [[0, 0], [17.5, 0], [35, 0], [52.5, 0]], atol=1e-9)
    assert bent[0].tolist() == [0.0, 0.0] and bent[-1, 1] > 20.0
