"""The studies' fast fit (bendmap.studies.fit): the exact fit is bendmap fit's, bit for bit;
the fast one drifts from it within the bounds docs/studies.md gives."""

import inspect
import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.reference import reference_sweeps
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.map import map_from_sweeps
from bendmap.studies.fit import FITS, RECENTRE_HALVINGS, drift_from_maps, fit_settings
from bendmap.studies.montecarlo import MonteCarloConfig, calibrate, robot_row
from bendmap.studies.protocol import PAPER_PROTOCOL, StudyProtocol
from bendmap.studies.scatter import params_from_scatter, robot_seeds
from bendmap.twin.params import shipped_twin_params

# bounds (docs/studies.md, "On the re-calibrated twin";
# `python3 benchmarks/fit_drift.py`): measured maxima on the reference sweeps (20.9 g,
# 1.8e-5, 0.75 %, 3 of 84 curves) and on robots 0-7 of seed 1 (27.8 g, 1.7e-5, 0.48 %, 5-10
# of 84), with some headroom; the exact fit (`bendmap fit`) and the fast fit both use the
# NNLS monotone fallback now, so they catch drift from the breakpoint refinement and the screen
REF_TS_G, REF_R2, REF_RMSE_PCT, REF_ORDER_CHANGES = 30.0, 5e-5, 1.0, 5
ROBOT_TS_G, ROBOT_R2, ROBOT_RMSE_PCT, ROBOT_ORDER_CHANGES = 40.0, 5e-5, 1.0, 12
# the small-protocol validation of robots 0-1 of seed 5 moves by up to 0.20 points (robots
# 0-5: up to 0.72, robot 4's paper mixed; docs/studies.md)
VALIDATION_PTS = 0.3
SLSQP = FitSettings(monotone_solver="slsqp")  # the fallback of maps written before NNLS


def test_exact_is_the_default_fit_and_fast_only_changes_the_breakpoint_refinement():
    assert FITS["exact"] == FitSettings()
    assert fit_settings("fast") == FitSettings(refine_breakpoint="parabola", two_piece_screen=0.5)
    # both fits solve the monotone fallback exactly (NNLS, the default since the twin's
    # re-calibration), and a map file always says which solver it was fitted with
    assert FitSettings().monotone_solver == fit_settings("fast").monotone_solver == "nnls"
    assert FitSettings().to_dict()["monotone_solver"] == "nnls"
    assert SLSQP.to_dict()["monotone_solver"] == "slsqp"
    with pytest.raises(DataError, match="monotone_solver 'cvx'; valid: slsqp, nnls"):
        FitSettings(monotone_solver="cvx")
    from bendmap.hysteresis._halving import HALVINGS
    from bendmap.hysteresis.recentre import recentre_gains_from_sweeps

    # the exact study fit bisects as far as `bendmap fit` (the function's default) does
    default = inspect.signature(recentre_gains_from_sweeps).parameters["halvings"].default
    assert RECENTRE_HALVINGS["exact"] == HALVINGS == default
    assert RECENTRE_HALVINGS["fast"] < HALVINGS
    assert "two_piece_screen" not in FitSettings().to_dict()
    with pytest.raises(DataError, match="two_piece_screen must be in \\[0, 1\\)"):
        FitSettings(two_piece_screen=1.0)
    assert "refine_breakpoint" not in FitSettings().to_dict()  # saved maps unchanged
    assert FitSettings(refine_breakpoint="parabola").to_dict()["refine_breakpoint"] == "parabola"
    with pytest.raises(DataError, match="--fit 'quick'; valid: exact, fast"):
        fit_settings("quick")
    with pytest.raises(DataError, match="refine_breakpoint 'golden'"):
        FitSettings(refine_breakpoint="golden")
    with pytest.raises(DataError, match="--fit 'slow'"):
        MonteCarloConfig(fit="slow")


def test_fast_fit_on_the_reference_sweeps_stays_within_its_bounds():
    sw = reference_sweeps()
    exact, fast = map_from_sweeps(sw), map_from_sweeps(sw, fit_settings("fast"))
    d = drift_from_maps(fast, exact)
    assert d.curves == len([c for um in exact.unit_maps for c in um.curves]) > 0
    assert 0 < d.ts_g <= REF_TS_G  # it does move (else the option would be pointless)
    assert d.r2 <= REF_R2 and d.rmse_pct <= REF_RMSE_PCT
    assert d.order_changes <= REF_ORDER_CHANGES


@pytest.mark.parametrize("index", [0, 3])
def test_fast_fit_on_as_built_robots_stays_within_its_bounds(index):
    s_params, s_sweeps, _, _ = (int(v) for v in robot_seeds(1, index).generate_state(4))
    params = params_from_scatter(shipped_twin_params(), MonteCarloConfig().scatter,
                                 np.random.default_rng(s_params))
    sw = calibrate(params, 3, PAPER_PROTOCOL, s_sweeps)
    fast, exact = map_from_sweeps(sw, fit_settings("fast")), map_from_sweeps(sw)
    d = drift_from_maps(fast, exact)
    assert 0 < d.ts_g <= ROBOT_TS_G and d.r2 <= ROBOT_R2 and d.rmse_pct <= ROBOT_RMSE_PCT
    assert d.order_changes <= ROBOT_ORDER_CHANGES


SMALL = StudyProtocol(tl_levels_g=(100.0, 500.0, 1000.0), theta_deg=(8.0, 14.0),
                      tl_g=(150.0, 400.0), approaches=("bend", "mixed"))


def test_fast_fit_moves_the_validation_errors_by_at_most_three_tenths_of_a_point():
    # on these robots (measured 0.20 / 0.08 points on the re-calibrated twin; robots 2-5 of
    # the same seed up to 0.72: docs/studies.md, `python3 benchmarks/fit_drift.py`)
    for index in (0, 1):
        rows = {fit: robot_row(index, MonteCarloConfig(n_units=2, robots=2, seed=5,
                                                       protocol=SMALL, fit=fit))
                for fit in ("exact", "fast")}
        assert rows["exact"].status == rows["fast"].status == "ok"
        cols = [k for k in rows["exact"].values if k.startswith("validation_")]
        assert len(cols) == 5
        for k in cols:
            a, b = rows["exact"].values[k], rows["fast"].values[k]
            assert math.isfinite(a) and abs(a - b) <= VALIDATION_PTS, (index, k, a, b)


def test_the_two_piece_screen_alone_keeps_every_curve_of_the_reference_sweeps():
    sw = reference_sweeps()
    exact = map_from_sweeps(sw)
    screened = map_from_sweeps(sw, FitSettings(two_piece_screen=0.5))
    dropped = 0
    for a, b in zip(screened.unit_maps, exact.unit_maps, strict=True):
        for ca, cb in zip(a.curves, b.curves, strict=True):
            assert ca.pieces == cb.pieces and ca.r2 == cb.r2  # the same curve, bit for bit
            dropped += ca.f_test_p is None and cb.f_test_p is not None
    assert dropped > 0  # the screen did skip two-piece searches
