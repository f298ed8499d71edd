"""One chunk of Monte-Carlo robots (bendmap.studies.montecarlo.robot_rows): every row the
same as the robot run alone, and the lock-stepped validation the same as the runs one after
the other on plain TwinRobots (the path before the lock step)."""

import math

import numpy as np

from bendmap.studies.montecarlo import (
    MonteCarloConfig,
    calibrate,
    methods_from_sweeps,
    robot_row,
    robot_rows,
    validation_errors,
)
from bendmap.studies.protocol import StudyProtocol
from bendmap.studies.scatter import params_from_scatter, robot_seeds
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.params import shipped_twin_params
from bendmap.twin.robot import TwinRobot
from bendmap.validation.protocol import run_validation

SMALL = StudyProtocol(tl_levels_g=(100.0, 500.0, 1000.0), theta_deg=(8.0, 14.0),
                      tl_g=(150.0, 400.0), approaches=("bend", "mixed"))


def _same(a, b):
    assert a.index == b.index and a.status == b.status
    keys = [k for k in a.values if not k.startswith("time_")]
    assert keys == [k for k in b.values if not k.startswith("time_")]
    for k in keys:
        x, y = a.values[k], b.values[k]
        assert x == y or (math.isnan(x) and math.isnan(y)), k


def test_a_chunk_gives_every_robot_the_row_it_has_alone():
    config = MonteCarloConfig(n_units=2, robots=3, seed=5, protocol=SMALL)
    chunk = robot_rows([2, 0, 1], config)
    assert [r.index for r in chunk] == [2, 0, 1]
    for row in chunk:
        _same(row, robot_row(row.index, config))
    assert all(r.status == "ok" for r in chunk)
    assert all(r.values["time_validation_s"] > 0 for r in chunk)


def test_lockstep_validation_equals_the_runs_one_after_the_other():
    config = MonteCarloConfig(n_units=2, robots=1, seed=3, protocol=SMALL)
    s_params, s_sweeps, s_val, _ = (int(v) for v in robot_seeds(3, 0).generate_state(4))
    params = params_from_scatter(shipped_twin_params(), config.scatter,
                                 np.random.default_rng(s_params))
    _, methods = methods_from_sweeps(calibrate(params, 2, SMALL, s_sweeps), SMALL)
    sequential = {}
    for m in SMALL.methods:
        for a in SMALL.approaches:
            robot = TwinRobot(2, params, noise=DEFAULT_NOISE, seed=s_val)
            res = run_validation(robot, methods[m], SMALL.validation(a))
            sequential[f"validation_{m}_{a}_pct"] = float(res.summary()["mean_pct_error"])
    assert validation_errors(params, 2, methods, SMALL, s_val) == sequential
    assert len(sequential) == 4 and all(math.isfinite(v) for v in sequential.values())


def test_a_robot_s_fit_warnings_go_into_its_row_not_to_the_terminal(monkeypatch):
    """A warning logged while a robot's map is fitted (as ``bendmap.statics.map`` logs a
    releasing level fitted with fewer orders) is counted in its row, not printed."""
    import io
    import logging

    import bendmap.studies.montecarlo as mc

    printed = io.StringIO()  # a worker: no handlers, warnings went to the last resort
    monkeypatch.setattr(logging.getLogger("bendmap"), "propagate", False)  # no handler above
    monkeypatch.setattr(logging.getLogger("bendmap"), "handlers", [])
    monkeypatch.setattr(logging, "lastResort", logging.StreamHandler(printed))
    fit = mc.methods_from_sweeps

    def warn_then_fit(*args, **kwargs):
        logging.getLogger("bendmap.statics.map").warning("T_l=%d g: 3 samples", 1000)
        return fit(*args, **kwargs)

    monkeypatch.setattr(mc, "methods_from_sweeps", warn_then_fit)
    row = robot_rows([0], MonteCarloConfig(n_units=1, robots=1, seed=2, protocol=SMALL))[0]
    assert row.status == "ok" and row.values["warnings"] == len(row.warnings) >= 1
    assert "T_l=1000 g: 3 samples" in row.warnings
    assert printed.getvalue() == ""
