"""Least-squares building blocks of the curve fits (:mod:`bendmap.statics.fitting`).

Polynomial designs in a scaled variable ``u`` in [-1, 1]; the continuous two-piece design;
the information criteria and k-fold cross-validation used to choose orders. (The breakpoint
refinement and the two-piece F-test use :func:`scipy.optimize.minimize_scalar` and
:data:`scipy.stats.f`.)
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

Floats = NDArray[np.float64]

__all__ = ["vander", "u_from_range", "design_single", "design_two", "design_two_many",
           "score_ic", "lstsq", "rss_many", "cv_error", "monotone_lstsq", "MONOTONE_SOLVERS"]

#: Solvers of :func:`monotone_lstsq`: ``slsqp`` (maps written before NNLS) or ``nnls`` (exact;
#: the default fit's).
MONOTONE_SOLVERS = ("slsqp", "nnls")


def vander(u: Floats, p: int) -> Floats:
    """Columns ``u**0 .. u**p``, shape (m, p + 1)."""
    return np.vander(u, p + 1, increasing=True)


def u_from_range(theta: Floats, lo: float, hi: float) -> Floats:
    """Map theta on [lo, hi] [deg] linearly to u on [-1, 1]."""
    return (2.0 * theta - lo - hi) / (hi - lo)


def design_single(theta: Floats, lo: float, hi: float, p: int) -> Floats:
    """Design matrix of one polynomial of order ``p`` on [lo, hi], shape (m, p + 1)."""
    return vander(u_from_range(theta, lo, hi), p)


def design_two(theta: Floats, lo: float, b: float, hi: float, pl: int, pr: int) -> Floats:
    """Columns for a two-piece fit, continuous at b: [a_1..a_pl | c_0..c_pr], shape
    (m, pl + pr + 1) (:func:`design_two_many` at one breakpoint)."""
    return design_two_many(theta, lo, np.array([b], dtype=float), hi, pl, pr)[0]


def design_two_many(theta: Floats, lo: float, b: Floats, hi: float, pl: int,
                    pr: int) -> Floats:
    """:func:`design_two` at every breakpoint of ``b`` at once, shape (len(b), m, pl + pr + 1).

    Left of a breakpoint (``theta <= b``) the columns are ``ul**i - 1`` (i = 1..pl) and
    ``(-1)**k`` (the right piece's value at its start), right of it 0 and ``ur**k``; ``ul``,
    ``ur`` are theta scaled to [-1, 1] on each piece. The powers are the running products
    that :func:`numpy.vander` forms, so every entry has the same bits as a one-breakpoint
    design; each slice is C-contiguous, as the solvers expect.
    """
    bb = np.asarray(b, dtype=float)[:, None]
    t2 = 2.0 * theta
    left = theta <= bb
    ul = (t2 - lo - bb) / (bb - lo)
    ur = (t2 - bb - hi) / (hi - bb)
    rows = np.empty((bb.shape[0], pl + pr + 1, theta.size))  # built by rows, then transposed
    power = ul
    for i in range(pl):
        if i:
            power = power * ul
        np.subtract(power, 1.0, out=rows[:, i])
    np.copyto(rows[:, :pl], 0.0, where=~left[:, None, :])
    rows[:, pl] = 1.0
    power = ur
    for k in range(1, pr + 1):
        if k > 1:
            power = power * ur
        rows[:, pl + k] = power
    signs = (-1.0) ** np.arange(1, pr + 1)
    np.copyto(rows[:, pl + 1:], signs[None, :, None], where=left[:, None, :])
    return np.ascontiguousarray(rows.transpose(0, 2, 1))


def score_ic(rss: float, n: int, k: int, criterion: str) -> float:
    """AICc (default) or BIC of a least-squares fit with ``k`` coefficients; lower is better."""
    rss = max(rss, 1e-300)
    if criterion == "bic":
        return n * math.log(rss / n) + k * math.log(n)
    if n - k - 1 <= 0:
        return math.inf
    return n * math.log(rss / n) + 2 * k + 2 * k * (k + 1) / (n - k - 1)


def lstsq(x: Floats, y: Floats) -> tuple[Floats, float]:
    """Least squares by the normal equations (columns are scaled to [-1, 1], so they are well
    conditioned); falls back to an SVD solve when the system is singular."""
    try:
        beta = np.linalg.solve(x.T @ x, x.T @ y)
    except np.linalg.LinAlgError:
        beta = np.linalg.lstsq(x, y, rcond=None)[0]
    r = y - x @ beta
    return beta, float(r @ r)


def rss_many(x: Floats, y: Floats) -> Floats:
    """Residual sums of squares of :func:`lstsq` on every design of a stack ``x`` (k, m, c)
    against one ``y`` (m,), shape (k,): the same BLAS and LAPACK calls slice by slice (the
    same bits as ``lstsq(x[i], y)[1]``), batched; a singular slice falls back to
    :func:`lstsq` one by one."""
    xt = x.transpose(0, 2, 1)
    try:
        beta = np.linalg.solve(xt @ x, xt @ y[:, None])
    except np.linalg.LinAlgError:
        return np.array([lstsq(xi, y)[1] for xi in x])
    r = y - (x @ beta)[..., 0]
    return np.asarray((r[:, None, :] @ r[:, :, None])[:, 0, 0])


def cv_error(x: Floats, y: Floats, folds: int) -> float:
    """Mean squared prediction error of ``x @ beta ~ y`` over ``folds`` interleaved folds
    (inf when a training fold has no more samples than coefficients)."""
    n = y.size
    idx = np.arange(n) % folds
    err = 0.0
    for f in range(folds):
        tr, te = idx != f, idx == f
        if tr.sum() <= x.shape[1]:
            return math.inf
        beta, _ = lstsq(x[tr], y[tr])
        r = y[te] - x[te] @ beta
        err += float(r @ r)
    return err / n


def monotone_lstsq(x: Floats, y: Floats, p: int, *, min_slope: float,
                   n_grid: int = 129, solver: str = "slsqp") -> tuple[Floats, float] | None:
    """Least squares of a power-basis polynomial in ``u`` (design ``x``, order ``p``) under
    ``dy/du >= min_slope`` at ``n_grid`` points of [-1, 1].

    ``solver``: ``slsqp`` (this function's default; SciPy's SLSQP from the unconstrained
    fit, which can stop short of the optimum: what maps written before ``nnls`` became
    :class:`~bendmap.statics.fit_settings.FitSettings`' default used) or ``nnls`` (the exact
    optimum as least-distance programming, :func:`_ldp_lstsq`; about 10x faster, and the same
    bits whatever the BLAS thread count; ``bendmap fit``, the studies and the shipped maps).
    Returns ``(beta, rss)``, or None when the constrained problem does not converge.
    """
    u = np.linspace(-1.0, 1.0, n_grid)
    k = np.arange(1, p + 1)
    d = np.zeros((n_grid, p + 1))
    d[:, 1:] = k * u[:, None] ** (k - 1)
    beta = _ldp_lstsq(x, y, d, min_slope) if solver == "nnls" else \
        _slsqp_lstsq(x, y, d, min_slope)
    if beta is None or float((d @ beta).min()) < 0.5 * min_slope:
        return None
    r = y - x @ beta
    return beta, float(r @ r)


def _slsqp_lstsq(x: Floats, y: Floats, d: Floats, min_slope: float) -> Floats | None:
    """SLSQP on ``min |x b - y|^2`` s.t. ``d b >= min_slope`` from the unconstrained fit."""
    from scipy.optimize import minimize  # only for the rare non-monotone fallback

    xtx, xty = x.T @ x, x.T @ y
    beta0, _ = lstsq(x, y)
    scale = float(y @ y) or 1.0
    res = minimize(lambda b: (b @ xtx @ b - 2.0 * b @ xty) / scale, beta0,
                   jac=lambda b: 2.0 * (xtx @ b - xty) / scale, method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda b: d @ b - min_slope,
                                 "jac": lambda b: d}],
                   options={"maxiter": 500, "ftol": 1e-12})
    return np.asarray(res.x) if res.success else None


def _ldp_lstsq(x: Floats, y: Floats, d: Floats, min_slope: float) -> Floats | None:
    """The exact ``min |x b - y|^2`` s.t. ``d b >= min_slope``: with ``x = QR`` and
    ``z = R b - Q^T y`` it is the least-distance problem ``min |z|`` s.t. ``G z >= f``
    (``G = d R^-1``), solved by one non-negative least squares (Lawson and Hanson,
    "Solving Least Squares Problems", ch. 23). None if the constraints are incompatible or
    the solve fails (a rank-deficient design, non-finite data, NNLS out of iterations), as
    for the SLSQP solve."""
    from scipy.linalg import LinAlgError, solve_triangular
    from scipy.optimize import nnls

    try:
        q, r = np.linalg.qr(x)
        c = q.T @ y
        g = solve_triangular(r, d.T, trans="T").T  # d @ inv(r)
        f = min_slope - g @ c
        e = np.vstack([g.T, f[None, :]])
        target = np.zeros(e.shape[0])
        target[-1] = 1.0
        w, _ = nnls(e, target, maxiter=50 * e.shape[1])
    except (RuntimeError, ValueError, LinAlgError):
        return None
    res = e @ w - target
    if abs(res[-1]) < 1e-12:
        return None
    z = -res[:-1] / res[-1]
    return np.asarray(solve_triangular(r, z + c))
