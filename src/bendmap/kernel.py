"""Fast evaluation of the interpolated statics map of one unit (the numerical core).

:class:`LevelKernel` packs the fitted curves of every T_l level of one (n_units, unit,
direction) into flat arrays, so that T_s(theta, T_l) for a million queries is a handful of
numpy operations (a gather and a Horner scheme), with no Python loop over the queries.

Each level's curve is extended beyond its fitted range ``[theta_min, theta_max]`` by the
straight line tangent to it at the end (C1), so that two neighbouring levels can be blended at
an angle that lies inside one level's range but just outside the other's; which angles are
*feasible* is decided beforehand (:mod:`bendmap.statics`), not by this extension.

Every level has four pieces: the low extension, the first polynomial, the second polynomial
(the first one again for a one-piece fit) and the high extension. Piece ``k`` of level ``j`` is
``sum_i C[i, 4j + k] * u**i`` with ``u = (theta - center) * scale``.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np

from bendmap.fitting import CurveFit, dts_dtheta_from_curve, ts_from_curve

__all__ = ["LevelKernel"]

_NC = 8  # coefficients per piece (orders up to 7)


def _pieces_of(fit: CurveFit):
    """(center, scale, coef) of the four pieces of one level, and its three breakpoints."""
    lo, hi = fit.theta_min_deg, fit.theta_max_deg
    out = []
    for th in (lo,):
        v = float(ts_from_curve(fit, th))
        d = float(dts_dtheta_from_curve(fit, th))
        out.append((th, 1.0, (v, d)))
    polys = list(fit.pieces) * (2 if len(fit.pieces) == 1 else 1)
    for pc in polys:
        center = 0.5 * (pc.theta_lo_deg + pc.theta_hi_deg)
        scale = 2.0 / (pc.theta_hi_deg - pc.theta_lo_deg)
        out.append((center, scale, pc.coef))
    v = float(ts_from_curve(fit, hi))
    d = float(dts_dtheta_from_curve(fit, hi))
    out.append((hi, 1.0, (v, d)))
    bp = fit.breakpoint_deg if fit.breakpoint_deg is not None else lo
    return out, (lo, bp, hi)


class LevelKernel:
    """Flat arrays for T_s(theta) at each level and their linear blend over T_l.

    Parameters
    ----------
    tl_g : sequence of float, shape (L,)
        The calibrated T_l levels [gf], strictly ascending, L >= 2.
    curves : sequence of CurveFit, shape (L,)
        The fitted curve of each level.
    """

    def __init__(self, tl_g: Sequence[float], curves: Sequence[CurveFit]) -> None:
        tl = np.asarray(tl_g, dtype=float)
        self.n_levels = tl.size
        self.tl = tl
        cen, scl, brk = [], [], []
        coef = np.zeros((_NC, 4 * tl.size))
        dcoef = np.zeros((_NC, 4 * tl.size))
        for j, fit in enumerate(curves):
            pieces, b = _pieces_of(fit)
            brk.append(b)
            for k, (c, s, cf) in enumerate(pieces):
                cen.append(c)
                scl.append(s)
                col = 4 * j + k
                coef[: len(cf), col] = cf
                d = [i * cf[i] * s for i in range(1, len(cf))]
                dcoef[: len(d), col] = d
        self.cen = np.asarray(cen)
        self.scl = np.asarray(scl)
        self.brk = np.asarray(brk)
        order = int(np.max(np.nonzero(np.any(coef != 0, axis=1))[0], initial=1))
        self.coef = np.ascontiguousarray(coef[: order + 1])
        self.dcoef = np.ascontiguousarray(dcoef[: max(order, 1)])
        for a in (self.tl, self.cen, self.scl, self.brk, self.coef, self.dcoef):
            a.setflags(write=False)
        # plain-Python copies for the scalar path
        self._tl = tl.tolist()
        self._brk = [tuple(r) for r in self.brk.tolist()]
        self._cen = self.cen.tolist()
        self._scl = self.scl.tolist()
        self._coef = [tuple(reversed(col)) for col in self.coef.T.tolist()]

    # ----- vectorised -----------------------------------------------------------------
    def interval(self, tl_g: np.ndarray):
        """Index ``j`` of the lower neighbouring level and weight ``w`` of the upper one."""
        j = np.searchsorted(self.tl, tl_g, side="right") - 1
        np.clip(j, 0, self.n_levels - 2, out=j)
        t0 = self.tl[j]
        w = (tl_g - t0) / (self.tl[j + 1] - t0)
        return j, w

    def _piece(self, j: np.ndarray, theta: np.ndarray) -> np.ndarray:
        b = self.brk[j]
        return 4 * j + (theta > b[..., 0]) + (theta > b[..., 1]) + (theta > b[..., 2])

    def level_ts(self, j: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """T_s [gf] of level ``j`` at ``theta`` (arrays of one shape)."""
        p = self._piece(j, theta)
        u = (theta - self.cen[p]) * self.scl[p]
        c = self.coef
        r = c[-1][p]
        for i in range(c.shape[0] - 2, -1, -1):
            r *= u
            r += c[i][p]
        return r

    def level_ts_dts(self, j: np.ndarray, theta: np.ndarray):
        """T_s [gf] and dT_s/dtheta [gf/deg] of level ``j`` at ``theta``."""
        p = self._piece(j, theta)
        u = (theta - self.cen[p]) * self.scl[p]
        c, d = self.coef, self.dcoef
        r = c[-1][p]
        for i in range(c.shape[0] - 2, -1, -1):
            r = r * u + c[i][p]
        dr = d[-1][p]
        for i in range(d.shape[0] - 2, -1, -1):
            dr = dr * u + d[i][p]
        return r, dr

    def blend_ts(self, j, w, theta) -> np.ndarray:
        """(1 - w) T_s,j(theta) + w T_s,j+1(theta) [gf]."""
        a = self.level_ts(j, theta)
        b = self.level_ts(j + 1, theta)
        b -= a
        b *= w
        b += a
        return b

    def blend_ts_dts(self, j, w, theta):
        a, da = self.level_ts_dts(j, theta)
        b, db = self.level_ts_dts(j + 1, theta)
        return a + w * (b - a), da + w * (db - da)

    def levels_interp(self, j, w, values: np.ndarray) -> np.ndarray:
        """Linear interpolation over T_l of a per-level quantity."""
        v0 = values[j]
        return v0 + w * (values[j + 1] - v0)

    # ----- scalar -----------------------------------------------------------------
    def interval_scalar(self, tl: float) -> tuple[int, float]:
        j = bisect.bisect_right(self._tl, tl) - 1
        j = min(max(j, 0), self.n_levels - 2)
        t0 = self._tl[j]
        return j, (tl - t0) / (self._tl[j + 1] - t0)

    def level_ts_scalar(self, j: int, theta: float) -> float:
        b0, b1, b2 = self._brk[j]
        p = 4 * j + (theta > b0) + (theta > b1) + (theta > b2)
        u = (theta - self._cen[p]) * self._scl[p]
        r = 0.0
        for c in self._coef[p]:
            r = r * u + c
        return r

    def blend_ts_scalar(self, j: int, w: float, theta: float) -> float:
        a = self.level_ts_scalar(j, theta)
        return a + w * (self.level_ts_scalar(j + 1, theta) - a)

    def solve_theta(self, j, w, ts, lo, hi, *, tol_deg: float = 1e-10, max_iter: int = 60):
        """Theta in [lo, hi] with blend_ts(j, w, theta) = ts (safeguarded Newton; arrays).

        Requires blend_ts(lo) <= ts <= blend_ts(hi); keeps a bracket and bisects whenever a
        Newton step leaves it.
        """
        lo = np.array(lo, dtype=float)
        hi = np.array(hi, dtype=float)
        f_lo = self.blend_ts(j, w, lo) - ts
        f_hi = self.blend_ts(j, w, hi) - ts
        span = np.where(f_hi > f_lo, f_hi - f_lo, 1.0)
        x = lo + (hi - lo) * np.clip(-f_lo / span, 0.0, 1.0)
        out = x.copy()
        act = np.arange(x.size)
        jj, ww, tt = j, w, ts
        for _ in range(max_iter):
            f, df = self.blend_ts_dts(jj, ww, x)
            f -= tt
            neg = f < 0
            lo = np.where(neg, x, lo)
            hi = np.where(neg, hi, x)
            with np.errstate(divide="ignore", invalid="ignore"):
                step = f / df
            xn = x - step
            bad = ~((xn >= lo) & (xn <= hi))  # also NaN
            xn = np.where(bad, 0.5 * (lo + hi), xn)
            xn = np.where(f == 0, x, xn)
            done = (np.abs(xn - x) <= tol_deg) | (f == 0) | (hi - lo <= tol_deg)
            out[act] = xn
            if done.all():
                break
            keep = ~done
            act, x, lo, hi = act[keep], xn[keep], lo[keep], hi[keep]
            jj, ww, tt = jj[keep], ww[keep], tt[keep]
        return out

    def solve_theta_scalar(self, j: int, w: float, ts: float, lo: float, hi: float,
                           tol_deg: float = 1e-10) -> float:
        """Scalar version of :meth:`solve_theta`."""
        r = self.solve_theta(np.array([j]), np.array([w]), np.array([ts]), np.array([lo]),
                             np.array([hi]), tol_deg=tol_deg)
        return float(r[0])
