"""The studies' fast fit (bendmap.studies.fit): the exact fit is bendmap fit's, bit for bit;
the fast one drifts from it within the bounds docs/studies.md gives."""

import inspect
import math

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.reference import reference_sweeps
from bendmap.statics.fitting import FitSettings
from bendmap.statics.map import map_from_sweeps
from bendmap.studies.fit import FITS, RECENTRE_HALVINGS, drift_from_maps, fit_settings
from bendmap.studies.montecarlo import MonteCarloConfig, calibrate, robot_row
from bendmap.studies.protocol import PAPER_PROTOCOL, StudyProtocol
from bendmap.studies.scatter import params_from_scatter, robot_seeds
from bendmap.twin.params import shipped_twin_params

# bounds (docs/studies.md, "The fast fit"): measured maxima on the reference sweeps and on
# robots 0-7 of seed 1, with some headroom; against the exact fit with the fast fit's
# monotone fallback (NNLS), so they catch drift from anything but that solver
REF_TS_G, REF_R2, REF_RMSE_PCT = 30.0, 1e-5, 0.1
ROBOT_TS_G, ROBOT_R2, ROBOT_RMSE_PCT, ROBOT_ORDER_CHANGES = 75.0, 5e-4, 2.0, 2
# against `bendmap fit` itself (SLSQP's fallback, which stops short of the optimum: the
# curves it fits move further, and only towards a lower residual; docs/studies.md, seventh
# pass): measured 115 g on the reference sweeps, 77 g on robot 3
REF_TS_VS_SLSQP_G, ROBOT_TS_VS_SLSQP_G = 120.0, 85.0
VALIDATION_PTS = 0.1
SAME_FALLBACK = FitSettings(monotone_solver="nnls")  # the exact fit, NNLS fallback


def test_exact_is_the_default_fit_and_fast_only_changes_the_breakpoint_refinement():
    assert FITS["exact"] == FitSettings()
    assert fit_settings("fast") == FitSettings(refine_breakpoint="parabola", two_piece_screen=0.5,
                                               monotone_solver="nnls")
    assert "monotone_solver" not in FitSettings().to_dict()  # saved maps unchanged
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
    exact, fast = map_from_sweeps(sw, SAME_FALLBACK), map_from_sweeps(sw, fit_settings("fast"))
    d = drift_from_maps(fast, exact)
    assert d.curves == len([c for um in exact.unit_maps for c in um.curves]) > 0
    assert 0 < d.ts_g <= REF_TS_G  # it does move (else the option would be pointless)
    assert d.r2 <= REF_R2 and d.rmse_pct <= REF_RMSE_PCT and d.order_changes == 0
    _no_worse_than_bendmap_fit(fast, map_from_sweeps(sw), REF_TS_VS_SLSQP_G, REF_RMSE_PCT)


def _no_worse_than_bendmap_fit(fast, default, ts_g, rmse_pct):
    """Against `bendmap fit`'s map: T_s within ``ts_g``, and no curve's RMSE more than
    ``rmse_pct`` % higher (NNLS's fallback may only lower it)."""
    assert drift_from_maps(fast, default).ts_g <= ts_g
    for a, b in zip(fast.unit_maps, default.unit_maps, strict=True):
        for ca, cb in zip(a.curves, b.curves, strict=True):
            assert ca.rmse_g <= cb.rmse_g * (1 + rmse_pct / 100), (ca.rmse_g, cb.rmse_g)


@pytest.mark.parametrize("index", [0, 3])
def test_fast_fit_on_as_built_robots_stays_within_its_bounds(index):
    s_params, s_sweeps, _, _ = (int(v) for v in robot_seeds(1, index).generate_state(4))
    params = params_from_scatter(shipped_twin_params(), MonteCarloConfig().scatter,
                                 np.random.default_rng(s_params))
    sw = calibrate(params, 3, PAPER_PROTOCOL, s_sweeps)
    fast = map_from_sweeps(sw, fit_settings("fast"))
    d = drift_from_maps(fast, map_from_sweeps(sw, SAME_FALLBACK))
    assert d.ts_g <= ROBOT_TS_G and d.r2 <= ROBOT_R2 and d.rmse_pct <= ROBOT_RMSE_PCT
    assert d.order_changes <= ROBOT_ORDER_CHANGES
    _no_worse_than_bendmap_fit(fast, map_from_sweeps(sw), ROBOT_TS_VS_SLSQP_G, ROBOT_RMSE_PCT)


SMALL = StudyProtocol(tl_levels_g=(100.0, 500.0, 1000.0), theta_deg=(8.0, 14.0),
                      tl_g=(150.0, 400.0), approaches=("bend", "mixed"))


def test_fast_fit_moves_the_validation_errors_by_at_most_a_tenth_of_a_point():
    # on these robots; the NNLS fallback moves single robots of the paper protocol by more
    # (up to about 1.5 points in a 100-robot run, docs/studies.md, seventh pass)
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
