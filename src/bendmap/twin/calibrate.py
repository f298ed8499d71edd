"""Calibration of the twin to the paper's Tables 1-6, with model selection.

Objective
---------
For the free parameters ``x`` of a model variant, the residual vector holds, for every
published row (:func:`bendmap.twin.targets.paper_targets`):

- ``(T_s,twin - T_s,paper) / T_s,paper`` (relative T_s error; Tables 1-6), and
- ``(theta_after,twin - theta_after,paper) / THETA_SCALE_DEG`` (Tables 1-3),

so 1 deg of angle weighs as much as ``100 / THETA_SCALE_DEG`` % of T_s. A row the twin cannot
reach counts as a relative error of 1. The sum of squares is minimised with
``scipy.optimize.least_squares`` (trust region reflective, bounds) from several starts (a
fixed Halton design inside the bounds); the best end point wins.

Model selection
---------------
Each variant (:data:`VARIANTS`) adds one physical ingredient. They are compared by the
Bayesian information criterion ``BIC = m ln(RSS/m) + k ln(m)`` (m residuals, k free
parameters); the simplest variant whose BIC is within :data:`BIC_TOLERANCE` of the lowest is
kept.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from bendmap.twin.params import TwinParams
from bendmap.twin.targets import TABLES, Targets, paper_targets, prediction_from_params

__all__ = ["THETA_SCALE_DEG", "BIC_TOLERANCE", "VARIANTS", "Variant", "FitResult",
           "residuals_from_params", "fit_variant", "select_model", "error_table"]

THETA_SCALE_DEG = 10.0
BIC_TOLERANCE = 2.0

#: Free parameter -> (lower, upper) bound used by every variant.
_BOUNDS: dict[str, tuple[float, float]] = {
    "friction_radius_mm": (1.0, 12.0),
    "kinetic_ratio": (0.3, 1.0),
    "preload_nmm": (0.0, 60.0),
    "clearance_deg": (0.5, 4.0),
    "engage_deg": (0.0, 8.0),
    "rod_k_nmm_per_deg": (2.0, 30.0),
    "tension_loss_per_unit": (0.0, 0.15),
    "fs_distal": (0.6, 1.5), "fs_middle": (0.6, 1.5), "fs_proximal": (0.6, 1.5),
    "rs_distal": (0.6, 1.6), "rs_middle": (0.6, 1.6), "rs_proximal": (0.6, 1.6),
}


@dataclass(frozen=True)
class Variant:
    """A model variant: its name, what it adds, its free parameters and fixed values."""

    name: str
    adds: str
    free: tuple[str, ...]
    fixed: tuple[tuple[str, float], ...] = ()


_BASE = ("friction_radius_mm", "clearance_deg", "rod_k_nmm_per_deg")
VARIANTS: tuple[Variant, ...] = (
    Variant("coulomb", "friction proportional to N, one coefficient, hard rod engagement",
            _BASE, (("kinetic_ratio", 1.0), ("engage_deg", 0.0))),
    Variant("stick_slip", "+ kinetic friction below static friction",
            (*_BASE, "kinetic_ratio"), (("engage_deg", 0.0),)),
    Variant("gradual", "+ gradual rod engagement after the clearance",
            (*_BASE, "kinetic_ratio", "engage_deg")),
    Variant("preload", "+ tension-independent friction moment",
            (*_BASE, "kinetic_ratio", "engage_deg", "preload_nmm")),
    Variant("loss", "+ tendon tension loss along the chain",
            (*_BASE, "kinetic_ratio", "engage_deg", "tension_loss_per_unit")),
    Variant("positions", "+ friction and rod factors per chain position",
            (*_BASE, "kinetic_ratio", "engage_deg", "fs_distal", "fs_middle", "fs_proximal",
             "rs_distal", "rs_middle", "rs_proximal")),
)


def params_from_vector(variant: Variant, x: np.ndarray, base: TwinParams) -> TwinParams:
    """Parameters of ``variant`` with free values ``x`` (order of ``variant.free``)."""
    values = dict(variant.fixed)
    values.update(zip(variant.free, (float(v) for v in x), strict=True))
    fs = list(base.friction_scale)
    rs = list(base.rod_scale)
    for i, pos in enumerate(("unit", "distal", "middle", "proximal")):
        fs[i] = values.pop(f"fs_{pos}", fs[i])
        rs[i] = values.pop(f"rs_{pos}", rs[i])
    return replace(base, **values, friction_scale=tuple(fs), rod_scale=tuple(rs),
                   variant=variant.name)


def residuals_from_params(p: TwinParams, targets: Targets) -> np.ndarray:
    """The objective's residual vector (see the module docstring)."""
    pred = prediction_from_params(p, targets)
    r_ts = (pred.ts_g - targets.ts_g) / targets.ts_g
    r_ts = np.where(np.isfinite(r_ts), r_ts, 1.0)
    on = targets.is_onset
    r_th = (pred.theta_after_deg[on] - targets.theta_deg[on]) / THETA_SCALE_DEG
    r_th = np.where(np.isfinite(r_th), r_th, 1.0)
    return np.concatenate([r_ts, r_th])


@dataclass(frozen=True)
class FitResult:
    """Best fit of one variant: parameters, residual sum of squares, BIC, starts tried."""

    variant: Variant
    params: TwinParams
    rss: float
    n_residuals: int
    bic: float
    n_starts: int


def fit_variant(variant: Variant, *, targets: Targets | None = None, n_starts: int = 6,
                base: TwinParams | None = None, seed: int = 0) -> FitResult:
    """Least-squares fit of one variant from ``n_starts`` Halton starts (deterministic)."""
    targets = paper_targets() if targets is None else targets
    base = TwinParams() if base is None else base
    lo = np.array([_BOUNDS[k][0] for k in variant.free])
    hi = np.array([_BOUNDS[k][1] for k in variant.free])
    starts = qmc.scale(qmc.Halton(len(lo), scramble=True, seed=seed).random(n_starts), lo, hi)

    def fun(x: np.ndarray) -> np.ndarray:
        try:
            p = params_from_vector(variant, x, base)
        except ValueError:
            return np.full(len(targets) + int(targets.is_onset.sum()), 1.0)
        return residuals_from_params(p, targets)

    best = None
    for x0 in starts:
        res = least_squares(fun, x0, bounds=(lo, hi), diff_step=1e-3, x_scale=hi - lo,
                            max_nfev=200 * len(lo))
        rss = float(np.sum(res.fun**2))
        if best is None or rss < best[0]:
            best = (rss, res.x)
    assert best is not None
    m = len(targets) + int(targets.is_onset.sum())
    k = len(variant.free)
    bic = m * np.log(best[0] / m) + k * np.log(m)
    return FitResult(variant, params_from_vector(variant, best[1], base), best[0], m,
                     float(bic), n_starts)


def select_model(results: list[FitResult]) -> FitResult:
    """The simplest variant (fewest free parameters) within BIC_TOLERANCE of the best."""
    best = min(r.bic for r in results)
    ok = [r for r in results if r.bic <= best + BIC_TOLERANCE]
    return min(ok, key=lambda r: (len(r.variant.free), r.bic))


def error_table(p: TwinParams, targets: Targets | None = None) -> list[dict]:
    """Per table 1..6: T_s relative RMS [%], worst point, RMS of theta after bending [deg]."""
    targets = paper_targets() if targets is None else targets
    pred = prediction_from_params(p, targets)
    out = []
    for table, (kind, n) in TABLES.items():
        m = targets.table == table
        rel = (pred.ts_g[m] - targets.ts_g[m]) / targets.ts_g[m]
        rel_f = np.where(np.isfinite(rel), rel, 1.0)
        w = int(np.argmax(np.abs(rel_f)))
        i = np.flatnonzero(m)[w]
        row = {
            "table": table, "kind": kind, "n_units": n, "n_rows": int(m.sum()),
            "ts_rel_rms_pct": round(float(100 * np.sqrt(np.mean(rel_f**2))), 2),
            "worst": {"unit": str(targets.unit[i]), "tl_g": float(targets.tl_g[i]),
                      "theta_deg": float(targets.theta_deg[i]),
                      "ts_paper_g": float(targets.ts_g[i]),
                      "ts_twin_g": round(float(pred.ts_g[i]), 1),
                      "rel_error_pct": round(float(100 * rel_f[w]), 2)},
        }
        if kind == "onset":
            d = pred.theta_after_deg[m] - targets.theta_deg[m]
            row["theta_after_rms_deg"] = round(float(np.sqrt(np.mean(d**2))), 3)
        out.append(row)
    return out
