import json
import math

import pytest

from bendmap.errors import DataError
from bendmap.studies.montecarlo import MonteCarloConfig, RobotRow, montecarlo_columns, robot_row
from bendmap.studies.protocol import StudyProtocol
from bendmap.studies.results import write_rows_csv
from bendmap.studies.study import montecarlo_study

#: A small protocol: 1-unit robots, three sweep levels, one validation point.
TINY = StudyProtocol(tl_levels_g=(100.0, 500.0, 1000.0), theta_deg=(12.0,), tl_g=(400.0,),
                     approaches=("mixed",))


def test_study_resumes_and_matches_direct_rows_on_two_workers(tmp_path):
    config = MonteCarloConfig(n_units=1, robots=2, seed=11, protocol=TINY)
    cols = montecarlo_columns(TINY)
    (tmp_path / "study.json").write_text(json.dumps(config.to_dict()))
    marker = RobotRow(0, "ok", {c: 123.0 for c in cols})  # "already done": must not rerun
    write_rows_csv(tmp_path / "rows.csv", [marker], cols)
    doc = montecarlo_study(config, tmp_path, workers=2, processes=False, progress=False,
                           figures=False)
    assert doc["resumed"] == 1 and doc["summary"]["robots"] == 2
    direct = robot_row(1, config)
    lines = (tmp_path / "rows.csv").read_text().splitlines()
    assert lines[1].startswith("0,ok,123.0")
    row1 = dict(zip(lines[0].split(","), lines[2].split(","), strict=True))
    assert row1["status"] == direct.status
    for c in cols:
        if not c.startswith("time_"):  # every value bit-identical to the direct computation
            want = direct.values.get(c, float("nan"))
            assert float(row1[c]) == want or (math.isnan(want) and math.isnan(float(row1[c])))
    assert math.isfinite(direct.values["validation_mean_pct_error"])
    summ = json.loads((tmp_path / "summary.json").read_text())
    assert set(summ["summary"]["validation_mean_pct_error"]) >= {"p5", "p50", "p95"}


def test_a_folder_with_another_study_is_refused(tmp_path):
    (tmp_path / "study.json").write_text(json.dumps({"robots": 5}))
    config = MonteCarloConfig(n_units=1, robots=2, protocol=TINY)
    with pytest.raises(DataError, match=r"holds a different study \(study.json differs\)"):
        montecarlo_study(config, tmp_path, progress=False)


def test_zero_robots_is_an_error():
    with pytest.raises(DataError, match=r"a study needs at least one robot, got --robots 0"):
        MonteCarloConfig(robots=0)


def test_design_study_onset_rises_with_friction(tmp_path):
    from bendmap.studies.design import DesignSpace, param_from_text
    from bendmap.studies.study import design_study

    space = DesignSpace((param_from_text("mu_static=0.2:0.4:2"),
                         param_from_text("n_units=1:1:1")), protocol=TINY)
    doc = design_study(space, tmp_path, workers=1, processes=False, progress=False)
    lo, hi = doc["designs"]
    assert (lo["mu_static"], hi["mu_static"]) == (0.2, 0.4)
    assert hi["onset_ts_g"] > lo["onset_ts_g"] > 0
    assert hi["hysteresis_width_g"] > lo["hysteresis_width_g"]
    assert doc["summary"]["designs"] == 2
    assert (tmp_path / "response_onset_ts_g.png").stat().st_size > 0


def _rows_that_warn(indices, config):
    return [RobotRow(i, "ok", {"warnings": 1.0}, (f"warning of robot {i}",)) for i in indices]


def test_the_robots_warnings_are_logged_by_the_study_at_the_caller_s_level(monkeypatch, caplog):
    import logging

    from bendmap.studies import study

    monkeypatch.setattr(study, "robot_rows", _rows_that_warn)
    with caplog.at_level(logging.WARNING, logger="bendmap.studies.study"):
        study.montecarlo_study(MonteCarloConfig(n_units=1, robots=2, seed=1, protocol=TINY),
                               workers=1, processes=False, progress=False)
    assert [r.getMessage() for r in caplog.records] == ["robot 0: warning of robot 0",
                                                         "robot 1: warning of robot 1"]


def test_a_folder_begun_under_another_fast_fit_is_refused(tmp_path):
    config = MonteCarloConfig(n_units=1, robots=2, protocol=TINY)
    spec = config.to_dict()
    assert spec["fit_settings"]["monotone_solver"] == "nnls"  # the fast fit's solver is recorded
    assert spec["fit_settings"]["recentre_halvings"] == 36
    spec["fit_settings"]["monotone_solver"] = "slsqp"  # a folder begun before the solver changed
    (tmp_path / "study.json").write_text(json.dumps(spec))
    with pytest.raises(DataError, match=r"holds a different study \(study.json differs\)"):
        montecarlo_study(config, tmp_path, progress=False)
