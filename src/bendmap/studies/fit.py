"""How a study fits each robot's statics map: ``exact`` or ``fast`` (``--fit``).

``exact`` is what ``bendmap fit`` does (:class:`~bendmap.statics.fit_settings.FitSettings`
defaults). ``fast`` refines each two-piece breakpoint by one parabola step through the
breakpoint grid's three best residuals instead of the bounded Brent search
(``refine_breakpoint="parabola"``): about 10 fewer least-squares solves per curve; and it
drops a two-piece fit before any refinement when the breakpoint grid's best cannot give half
the gain the fit must bring (``two_piece_screen=0.5``; the same curve, ``f_test_p`` None);
and it stops the
bisections behind the re-centring gains at 36 halvings instead of 48
(:data:`RECENTRE_HALVINGS`). The
residual sum of squares is nearly flat in the breakpoint, so the fits move by little in
quality but can move visibly in shape near a range's ends, and a near-tie between orders may
go the other way; the bounds measured and tested (``tests/test_studies_fit.py``) are in
docs/studies.md. The hysteresis surfaces and the model selection are the same code for both.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.hysteresis._halving import HALVINGS
from bendmap.statics.curve import ts_from_curve
from bendmap.statics.fit_settings import FitSettings

__all__ = ["FITS", "RECENTRE_HALVINGS", "fit_settings", "FitDrift", "drift_from_maps"]

#: The study fits by name; ``exact`` is the default fit of ``bendmap fit``.
FITS: dict[str, FitSettings] = {
    "exact": FitSettings(),
    "fast": FitSettings(refine_breakpoint="parabola", two_piece_screen=0.5),
}

#: Halvings of the bisections behind each fit's re-centring gains
#: (:func:`bendmap.hysteresis.recentre.recentre_gains_from_sweeps`): 48 (``exact``, resolution
#: about 1e-13 deg) or 36 (``fast``, about 3e-10 deg on a 20 deg range): past about 36 the
#: compiled bisection cannot decide a halving from its Horner bound and takes the exact
#: numpy design, so the last 12 cost about as much as the first 36.
RECENTRE_HALVINGS: dict[str, int] = {"exact": HALVINGS, "fast": 36}


def fit_settings(fit: str) -> FitSettings:
    """The :class:`FitSettings` of study fit ``fit`` (DataError naming the valid ones)."""
    try:
        return FITS[fit]
    except (KeyError, TypeError):
        raise DataError(f"unknown study fit --fit {fit!r}; valid: {', '.join(FITS)}") from None


@dataclass(frozen=True)
class FitDrift:
    """How far one statics map's curves lie from another's, curve by curve (same sweeps).

    ``ts_g``: largest |T_s| difference [gf] on each curve's calibrated range (400 angles);
    ``r2``: largest |R^2| difference; ``rmse_pct``: largest relative RMSE change [%];
    ``order_changes``: curves whose piece orders differ, out of ``curves``."""

    ts_g: float
    r2: float
    rmse_pct: float
    order_changes: int
    curves: int


def drift_from_maps(fast: Any, exact: Any) -> FitDrift:
    """The :class:`FitDrift` of statics map ``fast`` from ``exact`` (same unit maps)."""
    ts = r2 = rmse = 0.0
    changes = curves = 0
    for a, b in zip(fast.unit_maps, exact.unit_maps, strict=True):
        for ca, cb in zip(a.curves, b.curves, strict=True):
            th = np.linspace(cb.theta_min_deg, cb.theta_max_deg, 400)
            ts = max(ts, float(np.max(np.abs(ts_from_curve(ca, th) - ts_from_curve(cb, th)))))
            r2 = max(r2, abs(ca.r2 - cb.r2))
            rmse = max(rmse, 100.0 * abs(ca.rmse_g - cb.rmse_g) / cb.rmse_g)
            changes += ca.orders != cb.orders
            curves += 1
    return FitDrift(ts, r2, rmse, changes, curves)
