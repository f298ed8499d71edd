"""Curve fits of T_s as a polynomial of theta on one T_l level: order selection, two pieces.

The fitted curve itself (:class:`~bendmap.statics.curve.CurveFit`) and its evaluation are in
:mod:`bendmap.statics.curve`; the settings (:class:`~bendmap.statics.fit_settings.FitSettings`)
in :mod:`bendmap.statics.fit_settings`.

Method (``docs/statics.md``):

- every polynomial is fitted by least squares in a scaled variable ``u`` in [-1, 1] (its
  piece's theta range mapped linearly, as ``numpy.polynomial`` does with ``domain``/``window``);
- the order (``FitSettings.orders``, 3..5) is chosen by an information criterion, AICc by
  default (BIC or k-fold cross-validation on request), among candidates that are monotone
  (T_s rising with theta) on the range; if none is, each order is refitted under the
  constraint dT_s/dtheta >= 0.1 % of the mean slope on a 129-point grid (SLSQP), and only if
  that fails too is the best unconstrained fit kept and flagged ``monotone=False``;
- a two-piece fit (continuous at a fitted breakpoint, orders chosen the same way) replaces the
  single polynomial when a nested F-test rejects the single polynomial at
  ``FitSettings.piecewise_alpha`` *and* the residual RMS drops by at least
  ``FitSettings.piecewise_min_gain`` (the breakpoint counts as a parameter).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bendmap.errors import DataError
from bendmap.statics import lsq
from bendmap.statics.curve import CurveFit, Piece, dcoef_from_coef
from bendmap.statics.fit_settings import FitSettings

Floats = NDArray[np.float64]
_Score = Callable[[Floats, float], float]

__all__ = ["fit_curve"]


@dataclass(frozen=True)
class _Candidate:
    """One candidate fit while choosing orders: its score, residual sum of squares [gf^2],
    pieces, breakpoint [deg], number of coefficients and (once :func:`_pick` has checked it)
    smallest slope on the range [gf/deg]."""

    score: float
    rss: float
    pieces: tuple[Piece, ...]
    breakpoint_deg: float | None
    n_coef: int
    min_slope: float = float("nan")

    @property
    def monotone(self) -> bool:
        return self.min_slope > 0


def _pieces_two(beta: Floats, lo: float, b: float, hi: float, pl: int,
                pr: int) -> tuple[Piece, Piece]:
    a = beta[:pl]
    c = beta[pl:]
    a0 = float(np.sum(c * (-1.0) ** np.arange(pr + 1)) - np.sum(a))
    return (Piece(lo, b, (a0, *map(float, a))), Piece(b, hi, tuple(map(float, c))))


def _min_slopes(cands: list[_Candidate], lo: float, hi: float) -> list[float]:
    """Smallest dT_s/dtheta [gf/deg] of every candidate on a 513-point grid of [lo, hi] (plus
    its breakpoint), as :func:`~bendmap.statics.curve.dts_dtheta_from_curve` computes it.

    The candidates of one breakpoint share the grid, each piece's ``u`` and one Horner pass
    over all of them, their coefficients padded with leading zeros (``0 * u + c`` is ``c``):
    elementwise the same operations, so the same bits."""
    groups: dict[float | None, list[int]] = {}
    for i, c in enumerate(cands):
        groups.setdefault(c.breakpoint_deg, []).append(i)
    out = [math.nan] * len(cands)
    base = np.linspace(lo, hi, 513)
    for bp, members in groups.items():
        grid = base if bp is None else np.union1d(base, [bp])
        slopes = []
        for k, pc in enumerate(cands[members[0]].pieces):
            d = [dcoef_from_coef(cands[i].pieces[k].coef) for i in members]
            width = max(map(len, d))
            dcoef = np.array([c + (0.0,) * (width - len(c)) for c in d])[:, ::-1]
            u = pc.u_from_theta(grid)
            r = np.zeros((len(members), grid.size)) + dcoef[:, :1]
            for j in range(1, width):
                r = r * u + dcoef[:, j:j + 1]
            slopes.append(r * 2.0 / (pc.theta_hi_deg - pc.theta_lo_deg))
        dd = slopes[0] if bp is None else np.where(grid > bp, slopes[1], slopes[0])
        for i, m in zip(members, dd.min(axis=1), strict=True):
            out[i] = float(m)
    return out


def check_fit_input(theta_deg: ArrayLike, ts_g: ArrayLike,
                    min_samples: int) -> tuple[Floats, Floats]:
    """Validate fit samples; return them as float arrays."""
    th = np.asarray(theta_deg, dtype=float).ravel()
    ts = np.asarray(ts_g, dtype=float).ravel()
    if th.shape != ts.shape:
        raise DataError(f"fit_curve: theta_deg has {th.size} samples, ts_g {ts.size}")
    if not (np.isfinite(th).all() and np.isfinite(ts).all()):
        raise DataError("fit_curve: theta_deg and ts_g must be finite")
    if th.size < min_samples:
        raise DataError(f"fit_curve: {th.size} samples; at least {min_samples} are needed for "
                        f"a polynomial of order {min_samples - 2}")
    if np.ptp(th) <= 0:
        raise DataError("fit_curve: theta_deg spans no range (all samples equal)")
    return th, ts


def fit_curve(theta_deg: ArrayLike, ts_g: ArrayLike, settings: FitSettings | None = None, *,
              theta_range_deg: tuple[float, float] | None = None) -> CurveFit:
    """Fit T_s(theta) [gf] by one or two polynomials (see the module docstring).

    Parameters
    ----------
    theta_deg, ts_g : array, shape (m,)
        Samples of the bending branch [deg], [gf].
    settings : FitSettings, optional
    theta_range_deg : (float, float), optional
        The range the curve is valid on [deg]; default the samples' min and max.

    Returns
    -------
    CurveFit

    Raises
    ------
    DataError
        On mismatched, non-finite or too few samples, or an empty range.
    """
    st = settings or FitSettings()
    th, ts = check_fit_input(theta_deg, ts_g, max(st.orders) + 2)
    lo, hi = ((float(th.min()), float(th.max())) if theta_range_deg is None
              else (float(theta_range_deg[0]), float(theta_range_deg[1])))
    if not hi > lo:
        raise DataError(f"fit_curve: theta range [{lo:g}, {hi:g}] deg is empty")
    n = th.size
    tss = float(np.sum((ts - ts.mean()) ** 2))

    def score(x: Floats, rss: float) -> float:
        if st.criterion == "cv":
            return lsq.cv_error(x, ts, st.cv_folds)
        return lsq.score_ic(rss, n, x.shape[1], st.criterion)

    singles = []
    for p in st.orders:
        x = lsq.design_single(th, lo, hi, p)
        beta, rss = lsq.lstsq(x, ts)
        pieces = (Piece(lo, hi, tuple(map(float, beta))),)
        singles.append(_Candidate(score(x, rss), rss, pieces, None, x.shape[1]))
    best = _pick(singles, lo, hi)
    if not best.monotone:  # no unconstrained polynomial is monotone: fit under a slope constraint
        best = _pick(singles + _monotone_singles(th, ts, lo, hi, st, score), lo, hi)
    p_value = None
    if st.piecewise:
        two = _two_piece(th, ts, lo, hi, st, score, best.rss)
        if two is not None:
            cand = _pick(two, lo, hi)
            rss1, k1 = best.rss, best.n_coef
            rss2, k2 = cand.rss, cand.n_coef + 1  # + the breakpoint
            if k2 > k1 and n - k2 > 0 and rss2 > 0:
                f = ((rss1 - rss2) / (k2 - k1)) / (rss2 / (n - k2))
                from scipy.stats import f as f_dist  # lazily: scipy.stats is slow to import

                p_value = float(f_dist.sf(f, k2 - k1, n - k2))
                gain = 1.0 - math.sqrt(rss2 / rss1) if rss1 > 0 else 0.0
                if p_value < st.piecewise_alpha and gain >= st.piecewise_min_gain and (
                        cand.monotone or not best.monotone):
                    best = cand
    rss, bp, slope = best.rss, best.breakpoint_deg, best.min_slope
    return CurveFit(theta_min_deg=lo, theta_max_deg=hi, pieces=best.pieces, breakpoint_deg=bp,
                    r2=1.0 - rss / tss if tss > 0 else 1.0, rmse_g=math.sqrt(rss / n),
                    n_samples=n, monotone=slope > 0, min_slope_g_per_deg=slope,
                    f_test_p=p_value, criterion=st.criterion)


def _monotone_singles(th: Floats, ts: Floats, lo: float, hi: float, st: FitSettings,
                      score: _Score) -> list[_Candidate]:
    """Single polynomials fitted under dT_s/dtheta >= a small positive slope on the range."""
    # 0.1 % of the mean slope over the range, in gf per unit of u
    min_slope = 1e-3 * max(float(np.ptp(ts)), 1.0) / 2.0
    out = []
    for p in st.orders:
        x = lsq.design_single(th, lo, hi, p)
        fit = lsq.monotone_lstsq(x, ts, p, min_slope=min_slope, solver=st.monotone_solver)
        if fit is None:
            continue
        beta, rss = fit
        out.append(_Candidate(score(x, rss), rss, (Piece(lo, hi, tuple(map(float, beta))),),
                              None, x.shape[1]))
    return out


def _pick(cands: list[_Candidate], lo: float, hi: float) -> _Candidate:
    """Best candidate by score among the monotone ones (all if none is monotone)."""
    rows = [replace(c, min_slope=m) for c, m in zip(cands, _min_slopes(cands, lo, hi),
                                                    strict=True)]
    mono = [r for r in rows if r.monotone]
    return min(mono or rows, key=lambda r: r.score)


def _refined(grid: Floats, vals: Floats, i: int, rss_at: Callable[[float], float],
             how: str) -> float:
    """The breakpoint [deg] refined from the grid's best ``grid[i]`` (``FitSettings``)."""
    a, c = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    if how == "brent":
        from scipy.optimize import minimize_scalar

        found = minimize_scalar(rss_at, bounds=(float(a), float(c)), method="bounded",
                                options={"xatol": 0.005})
        xb, fb = float(found.x), float(found.fun)
        return xb if fb < vals[i] else float(grid[i])
    if not 0 < i < grid.size - 1:
        return float(grid[i])
    fa, fb, fc = float(vals[i - 1]), float(vals[i]), float(vals[i + 1])
    h = float(grid[i + 1] - grid[i])  # an even grid
    curv = fa - 2.0 * fb + fc
    if not curv > 0:
        return float(grid[i])
    x = float(grid[i]) + 0.5 * h * (fa - fc) / curv
    return x if rss_at(x) < fb else float(grid[i])


def _two_piece(th: Floats, ts: Floats, lo: float, hi: float, st: FitSettings,
               score: _Score, rss1: float) -> list[_Candidate] | None:
    """Candidates of the continuous two-piece fit at the best breakpoint, one per order pair."""
    n = th.size
    pmax = max(st.orders)
    need = max(pmax + 2, int(math.ceil(st.min_piece_fraction * n)))
    srt = np.sort(th)
    if n < 2 * need + 1:
        return None
    # a breakpoint strictly inside (lo, hi): noise-free sweeps repeat angles (stuck samples), so
    # the sample quantiles can sit exactly on an end of the range
    eps = 1e-6 * (hi - lo)
    b_lo, b_hi = max(float(srt[need - 1]), lo + eps), min(float(srt[n - need]), hi - eps)
    if not b_hi > b_lo:
        return None

    def rss_at(b: float) -> float:
        return lsq.lstsq(lsq.design_two(th, lo, b, hi, pmax, pmax), ts)[1]

    grid = np.linspace(b_lo, b_hi, st.n_breakpoints)
    vals = lsq.rss_many(lsq.design_two_many(th, lo, grid, hi, pmax, pmax), ts)
    i = int(np.argmin(vals))
    if st.two_piece_screen > 0 and rss1 > 0 and \
            1.0 - math.sqrt(max(float(vals[i]), 0.0) / rss1) < st.two_piece_screen * st.piecewise_min_gain:
        return None
    b = _refined(grid, vals, i, rss_at, st.refine_breakpoint)
    full = lsq.design_two(th, lo, b, hi, pmax, pmax)
    out = []
    for pl in st.orders:
        for pr in st.orders:
            cols = list(range(pl)) + list(range(pmax, pmax + pr + 1))
            x = full[:, cols]
            beta, rss = lsq.lstsq(x, ts)
            out.append(_Candidate(score(x, rss), rss, _pieces_two(beta, lo, b, hi, pl, pr), b,
                                  x.shape[1]))
    return out
