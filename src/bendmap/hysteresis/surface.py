"""Smooth 2-D surfaces ``T_s(theta, T_l)`` fitted over every T_l level at once.

The paper fits one polynomial per T_l level and interpolates linearly over T_l between the two
neighbouring levels. Eq. 2 with a friction moment proportional to the joint's normal force
(about ``T_s + T_l``) makes ``T_s`` *affine in T_l* at a fixed angle::

    T_s(theta, T_l) = sum_i a_i theta^i + T_l * sum_j b_j theta^j

so one surface pooled over all levels can use every sample for every T_l instead of two
levels' worth, and does not kink at the calibrated levels. The surface here is the general
tensor polynomial ``sum_{i<=p, j<=q} c_ij u^i v^j`` in the scaled coordinates
``u = (theta - 10 deg) / 10 deg`` and ``v = (T_l - 550 gf) / 450 gf`` (both about [-1, 1]);
``q = 1`` is the affine form above.
:func:`surface_from_points` chooses ``(p, q)`` by leave-one-level-out cross-validation over
the *interior* levels (the use case: a T_l between calibrated levels), the stated criterion.

Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bendmap._compiled import compiled
from bendmap.errors import DataError
from bendmap.hysteresis._halving import HALVINGS, design_buffer, exact_halving

__all__ = ["SurfaceFit", "surface_from_points", "check_orders", "DEFAULT_ORDERS",
           "theta_by_bisection", "lsq_coef"]

_U_MID_DEG, _U_HALF_DEG = 10.0, 10.0
_V_MID_G, _V_HALF_G = 550.0, 450.0
#: Candidate (theta order, T_l order) pairs tried by :func:`surface_from_points`.
DEFAULT_ORDERS: tuple[tuple[int, int], ...] = tuple(
    (p, q) for q in (1, 2) for p in (1, 2, 3, 4, 5))


def _design(theta_deg: np.ndarray, tl_g: np.ndarray, p: int, q: int) -> np.ndarray:
    u = (np.asarray(theta_deg, dtype=float) - _U_MID_DEG) / _U_HALF_DEG
    v = (np.asarray(tl_g, dtype=float) - _V_MID_G) / _V_HALF_G
    out = np.empty((*np.broadcast_shapes(u.shape, v.shape), (p + 1) * (q + 1)))
    up = [u ** i for i in range(p + 1)]  # each power once: the same bits as u ** i * v ** j
    vp = [v ** j for j in range(q + 1)]
    for j in range(q + 1):
        for i in range(p + 1):
            np.multiply(up[i], vp[j], out=out[..., j * (p + 1) + i])
    return out


def _ts_scalar(theta_deg: float, tl_g: float, coef: np.ndarray, p: int, q: int) -> np.ndarray:
    """``_design(theta, tl) @ coef`` for one point, by the same float64 operations (the
    scalar powers and products :func:`_design` computes on 0-d input, then the same 1-D dot
    product), without the array overhead: the bisections call it 48 times per query."""
    u = (np.float64(theta_deg) - _U_MID_DEG) / _U_HALF_DEG
    v = (np.float64(tl_g) - _V_MID_G) / _V_HALF_G
    up = [u ** i for i in range(p + 1)]
    row = np.array([up[i] * v ** j for j in range(q + 1) for i in range(p + 1)])
    return row @ coef  # type: ignore[no-any-return]


def check_orders(orders: object) -> tuple[tuple[int, int], ...]:
    """Validate candidate ``(theta order, T_l order)`` pairs (1..7 and 0..3) and return them."""
    try:
        pairs = tuple((int(p), int(q)) for p, q in orders)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        raise DataError(f"surface orders must be (theta_order, tl_order) pairs, got {orders!r}"
                        ) from None
    if not pairs:
        raise DataError("surface orders: at least one (theta_order, tl_order) pair is needed")
    for p, q in pairs:
        if not (1 <= p <= 7 and 0 <= q <= 3):
            raise DataError(f"surface order ({p}, {q}) out of range: theta order 1..7, "
                            "T_l order 0..3")
    return pairs


@dataclass(frozen=True)
class SurfaceFit:
    """A fitted surface ``T_s(theta, T_l)`` [gf].

    Attributes
    ----------
    coef : ndarray, shape ((p + 1) * (q + 1),)
        Coefficients of ``u^i v^j`` (``i`` fastest), in the scaled ``u``, ``v`` above.
    theta_order, tl_order : int
        ``p`` and ``q``.
    rms_g : float
        RMS residual over the fitted samples [gf].
    cv_rms_g : float
        Leave-one-level-out RMS over the interior levels [gf] (NaN with fewer than 3 levels).
    n_samples : int
        Number of fitted samples.
    """

    coef: np.ndarray
    theta_order: int
    tl_order: int
    rms_g: float
    cv_rms_g: float
    n_samples: int

    def __post_init__(self) -> None:
        c = np.array(self.coef, dtype=float)
        if c.shape != ((self.theta_order + 1) * (self.tl_order + 1),):
            raise DataError(f"surface: {c.size} coefficients do not match orders "
                            f"({self.theta_order}, {self.tl_order})")
        c.setflags(write=False)
        object.__setattr__(self, "coef", c)

    def ts_g(self, theta_deg: np.ndarray | float, tl_g: np.ndarray | float) -> np.ndarray:
        """``T_s`` [gf] at ``theta_deg`` [deg] and ``tl_g`` [gf] (broadcast shapes)."""
        if isinstance(theta_deg, float) and isinstance(tl_g, float):
            return _ts_scalar(theta_deg, tl_g, self.coef, self.theta_order, self.tl_order)
        th, tl = np.broadcast_arrays(np.asarray(theta_deg, float), np.asarray(tl_g, float))
        return _design(th, tl, self.theta_order, self.tl_order) @ self.coef

    def theta_from_ts(self, tl_g: np.ndarray | float, ts_g: np.ndarray | float,
                      lo_deg: np.ndarray | float, hi_deg: np.ndarray | float, *,
                      halvings: int = HALVINGS) -> np.ndarray:
        """Invert ``T_s(theta, T_l) = ts_g`` for theta in ``[lo_deg, hi_deg]`` [deg].

        Vectorised bisection (the surface is increasing in theta on a calibrated range) of
        ``halvings`` halvings (default :data:`~bendmap.hysteresis._halving.HALVINGS`); values
        beyond the range saturate at its ends.
        """
        if all(np.ndim(a) == 0 for a in (tl_g, ts_g, lo_deg, hi_deg)):
            if compiled():
                from bendmap.hysteresis._numba_surface import bisect_one

                t = float(tl_g)  # type: ignore[arg-type]
                v = (np.float64(t) - _V_MID_G) / _V_HALF_G  # as _ts_scalar
                return bisect_one(self.coef, self.theta_order, self.tl_order, self.ts_g, v, t,
                                  float(ts_g), float(lo_deg),  # type: ignore[arg-type]
                                  float(hi_deg), (_U_MID_DEG, _U_HALF_DEG),  # type: ignore[arg-type]
                                  halvings)
            return theta_by_bisection(self.ts_g, tl_g, ts_g, lo_deg, hi_deg, halvings=halvings)
        return _bisect_surface(self.coef, self.theta_order, self.tl_order, tl_g, ts_g,
                               lo_deg, hi_deg, halvings)

    def to_dict(self) -> dict[str, object]:
        """Plain JSON-ready dict (see :meth:`from_dict`)."""
        return {"coef": self.coef.tolist(), "theta_order": self.theta_order,
                "tl_order": self.tl_order, "rms_g": self.rms_g, "cv_rms_g": self.cv_rms_g,
                "n_samples": self.n_samples}

    @classmethod
    def from_dict(cls, d: dict[str, object]) -> SurfaceFit:
        """Rebuild from :meth:`to_dict` output (raises DataError on missing fields)."""
        try:
            return cls(coef=np.asarray(d["coef"], dtype=float),
                       theta_order=int(d["theta_order"]),  # type: ignore[call-overload]
                       tl_order=int(d["tl_order"]),  # type: ignore[call-overload]
                       rms_g=float(d["rms_g"]),  # type: ignore[arg-type]
                       cv_rms_g=float(d["cv_rms_g"]),  # type: ignore[arg-type]
                       n_samples=int(d["n_samples"]))  # type: ignore[call-overload]
        except (KeyError, TypeError, ValueError) as exc:
            raise DataError(f"surface: malformed fit record ({exc})") from None


def theta_by_bisection(ts_of: Callable[[np.ndarray, np.ndarray], np.ndarray],
                       tl_g: np.ndarray | float, ts_g: np.ndarray | float,
                       lo_deg: np.ndarray | float, hi_deg: np.ndarray | float, *,
                       halvings: int = HALVINGS) -> np.ndarray:
    """Solve ``ts_of(theta, tl_g) = ts_g`` for theta in ``[lo_deg, hi_deg]`` [deg].

    ``ts_of`` must increase with theta on the range; ``halvings`` vectorised halvings (48 by
    default: resolution ~1e-13 deg on a 20 deg range); values beyond the range saturate at its ends. One query
    (all scalars) runs the same halvings in plain Python floats: the same numbers, without the
    per-halving array overhead.
    """
    if np.ndim(tl_g) == 0 and np.ndim(ts_g) == 0 and np.ndim(lo_deg) == 0 \
            and np.ndim(hi_deg) == 0:
        t, s = float(tl_g), float(ts_g)  # type: ignore[arg-type]
        a, b = float(lo_deg), float(hi_deg)  # type: ignore[arg-type]
        for _ in range(halvings):
            m = 0.5 * (a + b)
            if ts_of(m, t) < s:  # type: ignore[arg-type]
                a = m
            else:
                b = m
        return np.float64(0.5 * (a + b))  # type: ignore[return-value]
    tl, ts, lo, hi = (np.array(a, dtype=float) for a in
                      np.broadcast_arrays(tl_g, ts_g, lo_deg, hi_deg))
    for _ in range(halvings):
        mid = 0.5 * (lo + hi)
        up = ts_of(mid, tl) < ts
        lo = np.where(up, mid, lo)
        hi = np.where(up, hi, mid)
    return 0.5 * (lo + hi)


def _bisect_surface(coef: np.ndarray, p: int, q: int, tl_g: np.ndarray | float,
                    ts_g: np.ndarray | float, lo_deg: np.ndarray | float,
                    hi_deg: np.ndarray | float, halvings: int = HALVINGS) -> np.ndarray:
    """:func:`theta_by_bisection` of ``_design(theta, tl) @ coef`` on arrays, by the same
    float64 operations: the T_l powers and the ``u**0`` columns, which do not change from one
    halving to the next, are computed once, and the design is written into one buffer."""
    tl, ts, lo, hi = (np.array(a, dtype=float) for a in
                      np.broadcast_arrays(tl_g, ts_g, lo_deg, hi_deg))
    v = (tl - _V_MID_G) / _V_HALF_G
    vp = [v ** j for j in range(q + 1)]
    if tl.ndim == 1 and compiled():
        from bendmap.hysteresis._numba_surface import bisect_arrays

        return bisect_arrays(coef, p, q, vp, ts, lo, hi, (_U_MID_DEG, _U_HALF_DEG), halvings)
    out = design_buffer(vp, p, q, tl.shape)
    for _ in range(halvings):
        lo, hi = exact_halving(out, coef, vp, p, q, ts, lo, hi, (_U_MID_DEG, _U_HALF_DEG))
    return 0.5 * (lo + hi)  # type: ignore[no-any-return]


def _columns(p: int, q: int, p_max: int) -> np.ndarray:
    return np.asarray([j * (p_max + 1) + i for j in range(q + 1) for i in range(p + 1)])


def lsq_coef(a: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Least-squares coefficients of ``a @ c ~ y`` by the normal equations.

    The design's columns are monomials of coordinates scaled to about [-1, 1], so the Gram
    matrix stays well conditioned for the orders allowed; a small solve instead of an SVD or
    QR of the tall matrix (those are slow when LAPACK threads compete for the cores).
    """
    return _solve(a.T @ a, a.T @ y)


def _solve(gram: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    return np.asarray(np.linalg.lstsq(gram, rhs, rcond=None)[0])


def surface_from_points(theta_deg: np.ndarray, tl_g: np.ndarray, ts_g: np.ndarray, *,
                        orders: tuple[tuple[int, int], ...] = DEFAULT_ORDERS) -> SurfaceFit:
    """Fit ``T_s(theta, T_l)`` to samples of several T_l levels.

    Parameters
    ----------
    theta_deg, tl_g, ts_g : array_like, shape (n,)
        Samples [deg], [gf], [gf]; ``tl_g`` takes a few discrete levels.
    orders : sequence of (int, int)
        Candidate ``(theta order, T_l order)``; the one with the smallest leave-one-level-out
        RMS over the interior levels wins (ties: fewer coefficients). With fewer than three
        levels the smallest in-sample BIC decides instead.

    Returns
    -------
    SurfaceFit
    """
    th, tl, ts = (np.asarray(a, dtype=float).ravel() for a in (theta_deg, tl_g, ts_g))
    if not (th.size == tl.size == ts.size):
        raise DataError(f"surface: theta_deg, tl_g and ts_g differ in length "
                        f"({th.size}, {tl.size}, {ts.size})")
    if not np.all(np.isfinite(th) & np.isfinite(tl) & np.isfinite(ts)):
        raise DataError("surface: samples must be finite (NaN or inf found)")
    pairs = check_orders(orders)
    levels = np.unique(tl)
    interior = levels[1:-1]
    use_cv = interior.size > 0
    p_max = max(p for p, _ in pairs)
    q_max = max(q for _, q in pairs)
    full = _design(th, tl, p_max, q_max)
    lev_idx = np.searchsorted(levels, tl)
    # per-level normal equations: every candidate and every held-out level reuses them
    grams = np.stack([full[lev_idx == i].T @ full[lev_idx == i] for i in range(levels.size)])
    rhss = np.stack([full[lev_idx == i].T @ ts[lev_idx == i] for i in range(levels.size)])
    gram_all, rhs_all = grams.sum(axis=0), rhss.sum(axis=0)
    best: tuple[float, int, int, int] | None = None
    for p, q in pairs:
        k = (p + 1) * (q + 1)
        if q + 1 > levels.size - int(use_cv) or k >= th.size:
            continue
        cols = _columns(p, q, p_max)
        if use_cv:
            sq = []
            for i in range(1, levels.size - 1):
                g = (gram_all - grams[i])[np.ix_(cols, cols)]
                c = _solve(g, (rhs_all - rhss[i])[cols])
                out = lev_idx == i
                sq.append((full[out][:, cols] @ c - ts[out]) ** 2)
            score = float(np.sqrt(np.mean(np.concatenate(sq))))
        else:
            c = _solve(gram_all[np.ix_(cols, cols)], rhs_all[cols])
            rss = float(np.sum((full[:, cols] @ c - ts) ** 2))
            score = th.size * np.log(max(rss, 1e-300) / th.size) + k * np.log(th.size)
        if best is None or (score, k) < (best[0], best[3]):
            best = (score, p, q, k)
    if best is None:
        raise DataError(f"surface: too few samples ({th.size}) or T_l levels ({levels.size}) "
                        f"for any candidate order in {pairs}")
    _, p, q, _ = best
    a = _design(th, tl, p, q)
    coef = lsq_coef(a, ts)
    rms = float(np.sqrt(np.mean((a @ coef - ts) ** 2)))
    cv = best[0] if use_cv else float("nan")
    return SurfaceFit(coef=coef, theta_order=p, tl_order=q, rms_g=rms, cv_rms_g=cv,
                      n_samples=int(th.size))
