"""Curve fits of T_s as a polynomial of theta on one T_l level: order selection, two pieces.

Method (``docs/statics.md``):

- every polynomial is fitted by least squares in a scaled variable ``u`` in [-1, 1] (its
  piece's theta range mapped linearly, as ``numpy.polynomial`` does with ``domain``/``window``);
- the order (``FitSettings.orders``, 3..5) is chosen by an information criterion, AICc by
  default (BIC or k-fold cross-validation on request), among candidates that are monotone
  (T_s rising with theta) on the range; if none is, the best by the criterion is kept and the
  fit is flagged ``monotone=False``;
- a two-piece fit (continuous at a fitted breakpoint, orders chosen the same way) replaces the
  single polynomial when a nested F-test rejects the single polynomial at
  ``FitSettings.piecewise_alpha`` *and* the residual RMS drops by at least
  ``FitSettings.piecewise_min_gain`` (the breakpoint counts as a parameter).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from bendmap.errors import DataError

__all__ = ["FitSettings", "Piece", "CurveFit", "fit_curve", "ts_from_curve",
           "dts_dtheta_from_curve", "CRITERIA"]

CRITERIA = ("aicc", "bic", "cv")


@dataclass(frozen=True)
class FitSettings:
    """How curves are fitted (see the module docstring).

    Attributes
    ----------
    orders : tuple of int
        Candidate polynomial orders (each 1..7; the paper uses 3..5).
    criterion : str
        ``aicc`` (default), ``bic`` or ``cv`` (k-fold cross-validated squared error).
    cv_folds : int
        Folds for ``cv`` (interleaved, deterministic).
    piecewise : bool
        Whether to test a two-piece fit at all.
    piecewise_alpha : float
        Significance level of the F-test for the second piece.
    piecewise_min_gain : float
        Smallest relative drop of the residual RMS that a second piece must bring.
    n_breakpoints : int
        Candidate breakpoints scanned before the breakpoint is refined.
    min_piece_fraction : float
        Smallest share of the samples on each side of a breakpoint.
    stop_tol_deg : float
        A sample within this of the maximum angle has reached the stop [deg]; the fit uses the
        samples from the onset up to the first one that reaches the stop.
    """

    orders: tuple[int, ...] = (3, 4, 5)
    criterion: str = "aicc"
    cv_folds: int = 5
    piecewise: bool = True
    piecewise_alpha: float = 1e-3
    piecewise_min_gain: float = 0.1
    n_breakpoints: int = 24
    min_piece_fraction: float = 0.15
    stop_tol_deg: float = 0.25

    def __post_init__(self) -> None:
        orders = tuple(self.orders)
        if not orders or any(int(p) != p or not 1 <= p <= 7 for p in orders):
            raise DataError(f"orders must be integers in 1..7, got {self.orders!r}")
        object.__setattr__(self, "orders", tuple(sorted({int(p) for p in orders})))
        if self.criterion not in CRITERIA:
            raise DataError(f"unknown criterion {self.criterion!r}; valid: {', '.join(CRITERIA)}")
        if int(self.cv_folds) != self.cv_folds or self.cv_folds < 2:
            raise DataError(f"cv_folds must be an integer >= 2, got {self.cv_folds!r}")
        if not 0 < self.piecewise_alpha < 1:
            raise DataError(f"piecewise_alpha must be in (0, 1), got {self.piecewise_alpha!r}")
        if not 0 <= self.piecewise_min_gain < 1:
            raise DataError(f"piecewise_min_gain must be in [0, 1), got {self.piecewise_min_gain!r}")
        if int(self.n_breakpoints) != self.n_breakpoints or self.n_breakpoints < 3:
            raise DataError(f"n_breakpoints must be an integer >= 3, got {self.n_breakpoints!r}")
        if not 0 < self.min_piece_fraction < 0.5:
            raise DataError(f"min_piece_fraction must be in (0, 0.5), got {self.min_piece_fraction!r}")
        if not (math.isfinite(self.stop_tol_deg) and self.stop_tol_deg >= 0):
            raise DataError(f"stop_tol_deg must be >= 0, got {self.stop_tol_deg!r}")

    def to_dict(self) -> dict:
        """Plain JSON-ready values."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["orders"] = list(self.orders)
        return d


@dataclass(frozen=True)
class Piece:
    """One polynomial piece: ``T_s = sum_k coef[k] * u**k``, ``u`` = theta mapped to [-1, 1].

    Attributes
    ----------
    theta_lo_deg, theta_hi_deg : float
        The piece's domain [deg]; ``u = (2 theta - lo - hi) / (hi - lo)``.
    coef : tuple of float
        Power-basis coefficients in ``u``, lowest first [gf].
    """

    theta_lo_deg: float
    theta_hi_deg: float
    coef: tuple[float, ...]

    @property
    def order(self) -> int:
        return len(self.coef) - 1

    def u_from_theta(self, theta_deg):
        return (2.0 * np.asarray(theta_deg, dtype=float) - self.theta_lo_deg - self.theta_hi_deg) / (
            self.theta_hi_deg - self.theta_lo_deg)


@dataclass(frozen=True)
class CurveFit:
    """A fitted curve T_s(theta) of one (n_units, unit, direction, T_l level).

    Attributes
    ----------
    theta_min_deg, theta_max_deg : float
        The range the curve is valid on [deg] (onset angle .. maximum reached).
    pieces : tuple of Piece
        One or two pieces; with two, they meet (continuously) at ``breakpoint_deg``.
    breakpoint_deg : float or None
        Where the second piece starts [deg].
    r2 : float
        Coefficient of determination on the fitted samples.
    rmse_g : float
        Residual RMS [gf].
    n_samples : int
        Samples fitted.
    monotone : bool
        T_s rises strictly with theta on the whole range.
    min_slope_g_per_deg : float
        Smallest dT_s/dtheta on the range [gf/deg].
    f_test_p : float or None
        p-value of the two-piece F-test (None when not tested).
    """

    theta_min_deg: float
    theta_max_deg: float
    pieces: tuple[Piece, ...]
    breakpoint_deg: float | None
    r2: float
    rmse_g: float
    n_samples: int
    monotone: bool
    min_slope_g_per_deg: float
    f_test_p: float | None = None
    n_units: int = 0
    unit: str = ""
    direction: str = "bend"
    tl_g: float = float("nan")
    criterion: str = field(default="aicc")

    @property
    def orders(self) -> tuple[int, ...]:
        return tuple(p.order for p in self.pieces)


def _vander(u: np.ndarray, p: int) -> np.ndarray:
    return np.vander(u, p + 1, increasing=True)


def _horner(coef, u):
    r = np.zeros_like(u) + coef[-1]
    for c in coef[-2::-1]:
        r = r * u + c
    return r


def _map(theta, lo, hi):
    return (2.0 * theta - lo - hi) / (hi - lo)


def _design_single(theta, lo, hi, p):
    return _vander(_map(theta, lo, hi), p)


def _design_two(theta, lo, b, hi, pl, pr):
    """Columns for a two-piece fit, continuous at b: [a_1..a_pl | c_0..c_pr]."""
    left = theta <= b
    ul = _map(theta, lo, b)
    ur = _map(theta, b, hi)
    cols = np.zeros((theta.size, pl + pr + 1))
    vl = _vander(ul, pl)
    cols[:, :pl] = np.where(left[:, None], vl[:, 1:] - 1.0, 0.0)
    k = np.arange(pr + 1)
    cols[:, pl:] = np.where(left[:, None], (-1.0) ** k, _vander(ur, pr))
    return cols


def _pieces_two(beta, lo, b, hi, pl, pr):
    a = beta[:pl]
    c = beta[pl:]
    a0 = float(np.sum(c * (-1.0) ** np.arange(pr + 1)) - np.sum(a))
    return (Piece(lo, b, (a0, *map(float, a))), Piece(b, hi, tuple(map(float, c))))


def _score(rss, n, k, criterion):
    rss = max(rss, 1e-300)
    if criterion == "bic":
        return n * math.log(rss / n) + k * math.log(n)
    if n - k - 1 <= 0:
        return math.inf
    return n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)


def _lstsq(x, y):
    """Least squares by the normal equations (columns are scaled to [-1, 1], so they are well
    conditioned); falls back to an SVD solve when the system is singular."""
    try:
        beta = np.linalg.solve(x.T @ x, x.T @ y)
    except np.linalg.LinAlgError:
        beta = np.linalg.lstsq(x, y, rcond=None)[0]
    r = y - x @ beta
    return beta, float(r @ r)


def _golden_min(f, a: float, b: float, tol: float) -> tuple[float, float]:
    """Minimise a unimodal f on [a, b] by golden-section search; returns (x, f(x))."""
    g = (math.sqrt(5.0) - 1.0) / 2.0
    c, d = b - g * (b - a), a + g * (b - a)
    fc, fd = f(c), f(d)
    while b - a > tol:
        if fc < fd:
            b, d, fd = d, c, fc
            c = b - g * (b - a)
            fc = f(c)
        else:
            a, c, fc = c, d, fd
            d = a + g * (b - a)
            fd = f(d)
    return (c, fc) if fc < fd else (d, fd)


def _f_sf(f: float, d1: int, d2: int) -> float:
    """Survival function of the F distribution (p-value of the F-test)."""
    from scipy.special import betainc

    if f <= 0:
        return 1.0
    return float(betainc(d2 / 2.0, d1 / 2.0, d2 / (d2 + d1 * f)))


def _cv_error(x, y, folds):
    n = y.size
    idx = np.arange(n) % folds
    err = 0.0
    for f in range(folds):
        tr, te = idx != f, idx == f
        if tr.sum() <= x.shape[1]:
            return math.inf
        beta, _ = _lstsq(x[tr], y[tr])
        r = y[te] - x[te] @ beta
        err += float(r @ r)
    return err / n


def ts_from_curve(fit: CurveFit, theta_deg) -> np.ndarray:
    """Evaluate a fitted curve T_s(theta) [gf] (no range check; shape of ``theta_deg``)."""
    th = np.asarray(theta_deg, dtype=float)
    pieces = fit.pieces
    out = _horner(pieces[0].coef, pieces[0].u_from_theta(th))
    if len(pieces) == 2:
        right = th > fit.breakpoint_deg
        out = np.where(right, _horner(pieces[1].coef, pieces[1].u_from_theta(th)), out)
    return out


def _dcoef(coef):
    return tuple(k * c for k, c in enumerate(coef))[1:] or (0.0,)


def dts_dtheta_from_curve(fit: CurveFit, theta_deg) -> np.ndarray:
    """dT_s/dtheta of a fitted curve [gf/deg] (shape of ``theta_deg``)."""
    th = np.asarray(theta_deg, dtype=float)
    out = None
    for i, pc in enumerate(fit.pieces):
        d = _horner(_dcoef(pc.coef), pc.u_from_theta(th)) * 2.0 / (pc.theta_hi_deg - pc.theta_lo_deg)
        out = d if i == 0 else np.where(th > fit.breakpoint_deg, d, out)
    return out


def _min_slope(pieces, breakpoint, lo, hi):
    tmp = CurveFit(lo, hi, pieces, breakpoint, 0.0, 0.0, 0, True, 0.0)
    grid = np.linspace(lo, hi, 513)
    if breakpoint is not None:
        grid = np.union1d(grid, [breakpoint])
    return float(dts_dtheta_from_curve(tmp, grid).min())


def check_fit_input(theta_deg, ts_g, min_samples: int):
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


def fit_curve(theta_deg, ts_g, settings: FitSettings | None = None, *,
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
    lo, hi = (float(th.min()), float(th.max())) if theta_range_deg is None else map(
        float, theta_range_deg)
    if not hi > lo:
        raise DataError(f"fit_curve: theta range [{lo:g}, {hi:g}] deg is empty")
    n = th.size
    tss = float(np.sum((ts - ts.mean()) ** 2))

    def score(x, rss):
        if st.criterion == "cv":
            return _cv_error(x, ts, st.cv_folds)
        return _score(rss, n, x.shape[1], st.criterion)

    singles = []
    for p in st.orders:
        x = _design_single(th, lo, hi, p)
        beta, rss = _lstsq(x, ts)
        pieces = (Piece(lo, hi, tuple(map(float, beta))),)
        singles.append((score(x, rss), rss, pieces, None, x.shape[1]))
    best = _pick(singles, lo, hi)
    p_value = None
    if st.piecewise:
        two = _two_piece(th, ts, lo, hi, st, score)
        if two is not None:
            cand = _pick(two, lo, hi)
            rss1, k1 = best[1], best[4]
            rss2, k2 = cand[1], cand[4] + 1  # + the breakpoint
            if k2 > k1 and n - k2 > 0 and rss2 > 0:
                f = ((rss1 - rss2) / (k2 - k1)) / (rss2 / (n - k2))
                p_value = _f_sf(f, k2 - k1, n - k2)
                gain = 1.0 - math.sqrt(rss2 / rss1) if rss1 > 0 else 0.0
                if p_value < st.piecewise_alpha and gain >= st.piecewise_min_gain and (
                        cand[5] or not best[5]):
                    best = cand
    _, rss, pieces, bp, _, _, slope = best
    return CurveFit(theta_min_deg=lo, theta_max_deg=hi, pieces=pieces, breakpoint_deg=bp,
                    r2=1.0 - rss / tss if tss > 0 else 1.0, rmse_g=math.sqrt(rss / n),
                    n_samples=n, monotone=slope > 0, min_slope_g_per_deg=slope,
                    f_test_p=p_value, criterion=st.criterion)


def _pick(cands, lo, hi):
    """Best candidate by score among the monotone ones (all if none is monotone)."""
    rows = []
    for sc, rss, pieces, bp, k in cands:
        slope = _min_slope(pieces, bp, lo, hi)
        rows.append((sc, rss, pieces, bp, k, slope > 0, slope))
    mono = [r for r in rows if r[5]]
    return min(mono or rows, key=lambda r: r[0])


def _two_piece(th, ts, lo, hi, st, score):
    """Candidates of the continuous two-piece fit at the best breakpoint, one per order pair."""
    n = th.size
    pmax = max(st.orders)
    need = max(pmax + 2, int(math.ceil(st.min_piece_fraction * n)))
    srt = np.sort(th)
    if n < 2 * need + 1:
        return None
    b_lo, b_hi = srt[need - 1], srt[n - need]
    if not b_hi > b_lo:
        return None

    def rss_at(b):
        return _lstsq(_design_two(th, lo, b, hi, pmax, pmax), ts)[1]

    grid = np.linspace(b_lo, b_hi, st.n_breakpoints)
    vals = [rss_at(b) for b in grid]
    i = int(np.argmin(vals))
    a, c = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    xb, fb = _golden_min(rss_at, float(a), float(c), 1e-3)
    b = xb if fb < vals[i] else float(grid[i])
    full = _design_two(th, lo, b, hi, pmax, pmax)
    out = []
    for pl in st.orders:
        for pr in st.orders:
            cols = list(range(pl)) + list(range(pmax, pmax + pr + 1))
            x = full[:, cols]
            beta, rss = _lstsq(x, ts)
            out.append((score(x, rss), rss, _pieces_two(beta, lo, b, hi, pl, pr), b, x.shape[1]))
    return out


def branch_from_sweep(theta_deg, onset_index: int, stop_tol_deg: float) -> tuple[slice, float]:
    """The samples of a sweep's branch and the largest angle it reaches.

    Parameters
    ----------
    theta_deg : array, shape (m,)
        Angles of one sweep in branch order (T_s rising) [deg].
    onset_index : int
        First bent sample (:attr:`bendmap.onset.Onset.index`).
    stop_tol_deg : float
        Tolerance of "at the stop" [deg].

    Returns
    -------
    (slice, float)
        The samples from the onset up to the first that reaches the stop, and the maximum angle
        [deg], taken on a 5-sample running median so that no single noisy sample sets it.
    """
    th = np.asarray(theta_deg, dtype=float)
    w = min(5, th.size)
    med = np.median(np.lib.stride_tricks.sliding_window_view(th, w), axis=1)
    theta_max = float(med[onset_index:].max()) if med[onset_index:].size else float(th.max())
    reached = np.flatnonzero(med[onset_index:] >= theta_max - stop_tol_deg)
    end = onset_index + int(reached[0]) + w // 2 + 1 if reached.size else th.size
    return slice(onset_index, min(end, th.size)), theta_max
