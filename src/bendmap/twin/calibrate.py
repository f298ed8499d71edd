"""Calibration of the twin to the paper's Tables 1-6, with model selection.

Objective
---------
For the free parameters ``x`` of a model variant, the residual vector holds, for every
published row (:func:`bendmap.twin.targets.paper_targets`):

- ``(T_s,twin - T_s,paper) / T_s,paper`` (relative T_s error; Tables 1-6), and
- ``(theta_after,twin - theta_after,paper) / THETA_SCALE_DEG`` (Tables 1-3),
- the relative T_s error of the Table 7 points (large angles, as one more table),

so 1 deg of angle weighs as much as ``100 / THETA_SCALE_DEG`` % of T_s. A row the twin cannot
reach counts as a relative error of 1. Every table weighs the same: the residuals of a table
of ``m_t`` rows are multiplied by ``sqrt(m_mean / m_t)`` (the targets are per table). The sum
of squares is minimised with ``scipy.optimize.least_squares`` (trust region reflective,
bounds) from several starts (a fixed Halton design inside the bounds, plus warm starts, see
:func:`bendmap.twin.report.run_calibration`); the best end point wins.

Model selection
---------------
Each variant (:data:`VARIANTS`) adds physical ingredients to a simpler one. They are compared
by the small-sample Akaike criterion ``AICc = m ln(RSS/m) + 2k + 2k(k+1)/(m-k-1)`` (m
residuals, k free parameters; BIC ``m ln(RSS/m) + k ln(m)`` is reported beside it). A variant
is *adequate* when it meets the targets of issue 3 in every table (T_s relative RMS <=
:data:`TS_RMS_TARGET_PCT`, theta after bending RMS <= :data:`THETA_RMS_TARGET_DEG`). Among
the adequate variants (all, if none is), the simplest whose AICc is within
:data:`IC_TOLERANCE` of the lowest is kept.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from bendmap.twin.params import POSITIONS, TwinParams
from bendmap.twin.targets import TABLES, Targets, paper_targets, prediction_from_params

__all__ = ["THETA_SCALE_DEG", "IC_TOLERANCE", "TS_RMS_TARGET_PCT", "THETA_RMS_TARGET_DEG",
           "MIN_STEP_G", "VARIANTS", "Variant", "FitResult", "residuals_from_params",
           "fit_variant", "result_from_fit", "select_model", "error_table", "is_adequate"]

THETA_SCALE_DEG = 10.0
IC_TOLERANCE = 2.0
TS_RMS_TARGET_PCT = 8.0
THETA_RMS_TARGET_DEG = 0.8
#: T_s resolution of the ramp the calibration evaluates [gf] (smallest step between slips).
MIN_STEP_G = 4.0
#: Largest number of objective evaluations per start (finite-difference Jacobians excluded).
MAX_NFEV = 100

#: Free parameter -> (lower, upper) bound used by every variant.
_BOUNDS: dict[str, tuple[float, float]] = {
    "friction_radius_mm": (1.0, 12.0),
    "kinetic_ratio": (0.3, 1.0),
    "preload_nmm": (0.0, 60.0),
    "clearance_deg": (0.5, 4.0),
    "engage_deg": (0.0, 8.0),
    "rod_k_nmm_per_deg": (2.0, 30.0),
    "tension_loss_per_unit": (0.0, 0.15),
    "wedge_deg": (0.0, 14.0),
    "wedge_k_nmm_per_deg": (0.0, 150.0),
    **{f"fs_{k}": (0.6, 1.6) for k in POSITIONS[1:]},
    **{f"rs_{k}": (0.5, 2.0) for k in POSITIONS[1:]},
    **{f"ws_{k}": (0.0, 6.0) for k in POSITIONS[1:]},
    "seat_ratio": (0.0, 3.0),
    "seat_g": (20.0, 1000.0),
    **{f"st_{k}": (-2.0, 4.0) for k in POSITIONS[1:]},
    "breakaway_ratio": (1.0, 2.5),
}


@dataclass(frozen=True)
class Variant:
    """A model variant: its name, what it adds, its free parameters and fixed values."""

    name: str
    adds: str
    free: tuple[str, ...]
    fixed: tuple[tuple[str, float], ...] = ()
    #: Halton starts of this variant (None: the run's default; 0: only warm starts, for
    #: slow check variants).
    halton_starts: int | None = None


_BASE = ("friction_radius_mm", "clearance_deg", "rod_k_nmm_per_deg")
_GRADUAL = (*_BASE, "kinetic_ratio", "engage_deg")
_WEDGE = ("wedge_deg", "wedge_k_nmm_per_deg")
_AS_BUILT = tuple(f"{a}_{k}" for a in ("fs", "rs") for k in POSITIONS[1:])
_AB_WEDGING = (*_GRADUAL, *_WEDGE, *_AS_BUILT, *(f"ws_{k}" for k in POSITIONS[1:]))
_SEATING = ("seat_ratio", "seat_g")
_SEATING_PER_JOINT = (*_SEATING, *(f"st_{k}" for k in POSITIONS[1:]))
#: Prefix of a per-joint free factor -> the TwinParams tuple it sets.
_FACTOR_FIELDS = {"fs": "friction_scale", "rs": "rod_scale", "ws": "wedge_scale",
                  "st": "seat_scale"}
VARIANTS: tuple[Variant, ...] = (
    Variant("coulomb", "friction proportional to N, one coefficient, hard rod engagement",
            _BASE, (("kinetic_ratio", 1.0), ("engage_deg", 0.0))),
    Variant("stick_slip", "+ kinetic friction below static friction",
            (*_BASE, "kinetic_ratio"), (("engage_deg", 0.0),)),
    Variant("gradual", "+ gradual rod engagement after the clearance", _GRADUAL),
    Variant("preload", "gradual + tension-independent friction moment",
            (*_GRADUAL, "preload_nmm")),
    Variant("loss", "gradual + tendon tension loss per unit along the chain",
            (*_GRADUAL, "tension_loss_per_unit")),
    Variant("wedging", "gradual + rod-hole friction past an angle (rods wedge while bending)",
            (*_GRADUAL, *_WEDGE)),
    Variant("as_built", "gradual + friction and rod factors per joint of each assembly",
            (*_GRADUAL, *_AS_BUILT)),
    Variant("as_built_wedging", "as_built + rod-hole wedging, its strength per joint",
            (*_GRADUAL, *_WEDGE, *_AS_BUILT, *(f"ws_{k}" for k in POSITIONS[1:]))),
    Variant("as_built_wedging_preload", "as_built_wedging + tension-independent friction",
            (*_GRADUAL, *_WEDGE, *_AS_BUILT, *(f"ws_{k}" for k in POSITIONS[1:]),
             "preload_nmm")),
    Variant("as_built_wedging_seating", "as_built_wedging + rod seating: rods stiffer until "
            "the antagonist tension presses the joint home", (*_AB_WEDGING, *_SEATING)),
    Variant("as_built_wedging_seating_per_joint", "as_built_wedging_seating, its strength "
            "per joint", (*_AB_WEDGING, *_SEATING_PER_JOINT)),
    Variant("as_built_wedging_breakaway", "as_built_wedging + break-loose friction: a joint "
            "at rest breaks away above the static friction of its later slips",
            (*_AB_WEDGING, "breakaway_ratio")),
    Variant("as_built_wedging_seating_per_joint_breakaway", "as_built_wedging_seating_per_joint"
            " + break-loose friction", (*_AB_WEDGING, *_SEATING_PER_JOINT, "breakaway_ratio")),
    Variant("as_built_wedging_no_slip", "as_built_wedging with kinetic = static friction",
            tuple(k for k in (*_GRADUAL, *_WEDGE, *_AS_BUILT,
                              *(f"ws_{k}" for k in POSITIONS[1:])) if k != "kinetic_ratio"),
            (("kinetic_ratio", 1.0),), halton_starts=0),
)


def params_from_vector(variant: Variant, x: np.ndarray, base: TwinParams) -> TwinParams:
    """Parameters of ``variant`` with free values ``x`` (order of ``variant.free``)."""
    values: dict[str, Any] = dict(variant.fixed)
    values.update(zip(variant.free, (float(v) for v in x), strict=True))
    factors: dict[str, Any] = {}
    for prefix, name in _FACTOR_FIELDS.items():
        f = list(getattr(base, name))
        for i, pos in enumerate(POSITIONS):
            f[i] = values.pop(f"{prefix}_{pos}", f[i])
        factors[name] = tuple(f)
    return replace(base, **values, **factors, variant=variant.name)


def residuals_from_params(p: TwinParams, targets: Targets) -> np.ndarray:
    """The objective's residual vector (see the module docstring)."""
    pred = prediction_from_params(p, targets)
    counts = np.bincount(targets.table)
    w = np.sqrt(len(targets) / (len(TABLES) * counts[targets.table]))
    r_ts = (pred.ts_g - targets.ts_g) / targets.ts_g
    r_ts = w * np.where(np.isfinite(r_ts), r_ts, 1.0)
    on = targets.is_onset
    r_th = (pred.theta_after_deg[on] - targets.theta_deg[on]) / THETA_SCALE_DEG
    r_th = w[on] * np.where(np.isfinite(r_th), r_th, 1.0)
    return np.concatenate([r_ts, r_th])


@dataclass(frozen=True)
class FitResult:
    """Best fit of one variant: parameters, residual sum of squares, criteria, adequacy."""

    variant: Variant
    params: TwinParams
    rss: float
    n_residuals: int
    aicc: float
    bic: float
    adequate: bool
    n_starts: int


def vector_from_params(variant: Variant, p: TwinParams) -> np.ndarray:
    """The free values of ``variant`` read from ``p`` (inverse of :func:`params_from_vector`)."""
    out = []
    for name in variant.free:
        prefix, _, key = name.partition("_")
        if prefix in _FACTOR_FIELDS and key in POSITIONS:
            field = _FACTOR_FIELDS[prefix]
            out.append(getattr(p, field)[POSITIONS.index(key)])
        else:
            out.append(getattr(p, name))
    return np.asarray(out, float)


def fit_variant(variant: Variant, *, targets: Targets | None = None, n_starts: int = 6,
                base: TwinParams | None = None, warm: TwinParams | None = None,
                seed: int = 0) -> FitResult:
    """Least-squares fit of one variant from ``n_starts`` Halton starts (deterministic), plus
    a warm start at ``warm`` (e.g. the best fit of a simpler, nested variant)."""
    targets = paper_targets() if targets is None else targets
    base = TwinParams() if base is None else base
    lo = np.array([_BOUNDS[k][0] for k in variant.free])
    hi = np.array([_BOUNDS[k][1] for k in variant.free])
    starts = np.empty((0, len(lo)))
    if n_starts > 0:
        unit = qmc.Halton(len(lo), scramble=True, seed=seed).random(n_starts)
        starts = qmc.scale(unit, lo, hi)
    if warm is not None:
        starts = np.vstack([np.clip(vector_from_params(variant, warm), lo, hi), starts])

    def fun(x: np.ndarray) -> np.ndarray:
        try:
            p = params_from_vector(variant, x, base)
        except ValueError:
            return np.full(len(targets) + int(targets.is_onset.sum()), 1.0)
        return residuals_from_params(p, targets)

    best = None
    for x0 in starts:
        res = least_squares(fun, x0, bounds=(lo, hi), diff_step=1e-3, x_scale=hi - lo,
                            max_nfev=MAX_NFEV)

        rss = float(np.sum(res.fun**2))
        if best is None or rss < best[0]:
            best = (rss, res.x)
    assert best is not None
    p = params_from_vector(variant, best[1], base)
    return result_from_fit(variant, p, best[0], targets, len(starts))


def result_from_fit(variant: Variant, p: TwinParams, rss: float, targets: Targets | None = None,
                    n_starts: int = 1) -> FitResult:
    """The :class:`FitResult` of parameters ``p`` of ``variant`` with residual sum of squares
    ``rss`` (AICc and BIC with every free parameter of the variant counted)."""
    targets = paper_targets() if targets is None else targets
    m = len(targets) + int(targets.is_onset.sum())
    k = len(variant.free)
    fit = m * np.log(rss / m)
    return FitResult(variant, p, rss, m, float(fit + 2 * k + 2 * k * (k + 1) / (m - k - 1)),
                     float(fit + k * np.log(m)), is_adequate(p, targets), n_starts)


def is_adequate(p: TwinParams, targets: Targets | None = None) -> bool:
    """Whether ``p`` meets the accuracy targets in every one of Tables 1-6."""
    for row in error_table(p, targets):
        if row["kind"] == "plan":
            continue
        if row["ts_rel_rms_pct"] > TS_RMS_TARGET_PCT:
            return False
        if row.get("theta_after_rms_deg", 0.0) > THETA_RMS_TARGET_DEG:
            return False
    return True


def select_model(results: list[FitResult]) -> FitResult:
    """The simplest adequate variant within IC_TOLERANCE of the lowest AICc (see above)."""
    pool = [r for r in results if r.adequate] or list(results)
    best = min(r.aicc for r in pool)
    ok = [r for r in pool if r.aicc <= best + IC_TOLERANCE]
    return min(ok, key=lambda r: (len(r.variant.free), r.aicc))


def error_table(p: TwinParams, targets: Targets | None = None) -> list[dict]:
    """Per table 1..7: T_s relative RMS [%], worst point, RMS of theta after bending [deg]."""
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
