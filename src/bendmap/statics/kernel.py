"""Fast evaluation of the interpolated statics map of one unit (the numerical core).

:class:`LevelKernel` packs the fitted curves of every T_l level of one (n_units, unit,
direction) into flat arrays, so that T_s(theta, T_l) for a million queries is a handful of
numpy operations (a gather and a Horner scheme), with no Python loop over the queries.

Each level's curve is extended beyond its fitted range ``[theta_min, theta_max]`` by the
straight line tangent to it at the end (C1), so that two neighbouring levels can be blended at
an angle that lies inside one level's range but just outside the other's; which angles are
*feasible* is decided beforehand (:mod:`bendmap.statics.map`), not by this extension.

Every level has four pieces: the low extension, the first polynomial, the second polynomial
(the first one again for a one-piece fit) and the high extension. Piece ``k`` of level ``j`` is
``sum_i C[i, 4j + k] * u**i`` with ``u = (theta - center) * scale``.
"""

from __future__ import annotations

import bisect
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bendmap.statics.curve import CurveFit, dts_dtheta_from_curve, ts_from_curve
from bendmap.statics.levels import interval_from_tl

Floats = NDArray[np.float64]
Ints = NDArray[np.intp]
_Piece = tuple[float, float, tuple[float, ...]]

__all__ = ["LevelKernel"]

_NC = 8  # coefficients per piece (orders up to 7)
_GRID = 1025  # theta grid of the forward solver's start table (2**k + 1 points)


def _horner_terms(col: list[float]) -> tuple[float, tuple[float, ...]]:
    """(leading coefficient, the rest highest first) of ``sum_i col[i] u**i``, leading zeros
    dropped: ``r = lead; r = r * u + c`` for the rest gives the same bits as the full Horner
    scheme from ``r = 0`` (a zero times ``u`` plus zero stays zero; ``0 * u + c`` is ``c``)."""
    terms = list(reversed(col))
    while len(terms) > 1 and terms[0] == 0.0:
        terms.pop(0)
    return terms[0], tuple(terms[1:])


def _pieces_of(fit: CurveFit) -> tuple[list[_Piece], tuple[float, float, float]]:
    """(center, scale, coef) of the four pieces of one level, and its three breakpoints."""
    lo, hi = fit.theta_min_deg, fit.theta_max_deg
    out: list[_Piece] = []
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
    levels_g : sequence of float, shape (L,)
        The calibrated T_l levels [gf], strictly ascending, L >= 2.
    curves : sequence of CurveFit, shape (L,)
        The fitted curve of each level.

    Over T_l, the kernel follows :mod:`bendmap.statics.levels`: :meth:`interval` is
    :func:`~bendmap.statics.levels.interval_from_tl` (outside the levels the end intervals
    continue, ``w`` < 0 or > 1); deciding what is feasible is the caller's job.
    """

    def __init__(self, levels_g: Sequence[float] | Floats, curves: Sequence[CurveFit]) -> None:
        tl = np.asarray(levels_g, dtype=float)
        self.n_levels = tl.size
        self.levels_g = tl
        cen: list[float] = []
        scl: list[float] = []
        brk: list[tuple[float, float, float]] = []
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
        for a in (self.levels_g, self.cen, self.scl, self.brk, self.coef, self.dcoef):
            a.setflags(write=False)
        self._b0, self._b1, self._b2 = (np.ascontiguousarray(self.brk[:, k]) for k in range(3))
        self.inv_dtl = 1.0 / np.diff(tl)  # interval_from_tl's factors (the compiled inverse)
        self.inv_dtl.setflags(write=False)
        # a coarse table of every level on a common theta grid, to start the forward solve
        env_lo = min(c.theta_min_deg for c in curves)
        env_hi = max(c.theta_max_deg for c in curves)
        self.grid_theta = np.linspace(env_lo, env_hi, _GRID)
        self._grid_h = (env_hi - env_lo) / (_GRID - 1)
        tab = np.stack([self.level_ts(np.full(_GRID, j), self.grid_theta)
                        for j in range(tl.size)])
        self._tab = tab.ravel()
        self._dtab = np.concatenate([tab[1:] - tab[:-1], np.zeros((1, _GRID))]).ravel()
        # plain-Python copies for the scalar path
        self._tl = tl.tolist()
        self._inv_dtl_list = (1.0 / np.diff(tl)).tolist()
        self._brk = [tuple(r) for r in self.brk.tolist()]
        self._cen = self.cen.tolist()
        self._scl = self.scl.tolist()
        self._coef = [_horner_terms(col) for col in self.coef.T.tolist()]
        self._dcoef = [_horner_terms(col) for col in self.dcoef.T.tolist()]
        self._tab_list = self._tab.tolist()
        self._dtab_list = self._dtab.tolist()
        self._grid0 = float(self.grid_theta[0])

    # ----- vectorised -----------------------------------------------------------------
    def interval(self, tl_g: ArrayLike) -> tuple[Ints, Floats]:
        """Index ``j`` of the lower neighbouring level and weight ``w`` of the upper one.

        :func:`bendmap.statics.levels.interval_from_tl`: outside the levels, ``j`` is the first
        or last interval and ``w`` < 0 or > 1.
        """
        return interval_from_tl(tl_g, self.levels_g)

    def _piece(self, j: Ints, theta: Floats) -> Ints:
        return self._piece_of(4 * j, j, theta, 0)

    def _piece_of(self, q: Ints, j: Ints, theta: Floats, s: int) -> Ints:
        """Piece index, less ``4 s``, of ``theta`` on level ``j + s`` (``q = 4 j``): the
        breakpoint tables shifted by ``s`` (``b[s:].take(j)`` is ``b.take(j + s)``), the three
        comparisons counted in int8 and added to ``q`` once."""
        sel = np.greater(theta, self._b0[s:].take(j)).view(np.int8)
        sel += np.greater(theta, self._b1[s:].take(j)).view(np.int8)
        sel += np.greater(theta, self._b2[s:].take(j)).view(np.int8)
        return q + sel

    def _level_ts_of(self, q: Ints, j: Ints, theta: Floats, s: int) -> Floats:
        """:meth:`level_ts` of level ``j + s`` (``q = 4 j``), the piece tables shifted by
        ``4 s`` instead of the indices (the same values, so the same bits)."""
        p = self._piece_of(q, j, theta, s)
        o = 4 * s
        u = theta - self.cen[o:].take(p)  # ndarray.take: the values of indexing, faster
        u *= self.scl[o:].take(p)
        c = self.coef
        r = c[-1, o:].take(p)
        for i in range(c.shape[0] - 2, -1, -1):
            r *= u
            r += c[i, o:].take(p)
        return r

    def level_ts(self, j: Ints, theta: Floats) -> Floats:
        """T_s [gf] of level ``j`` at ``theta`` (arrays of one shape)."""
        return self._level_ts_of(4 * j, j, theta, 0)

    def level_ts_dts(self, j: Ints, theta: Floats) -> tuple[Floats, Floats]:
        """T_s [gf] and dT_s/dtheta [gf/deg] of level ``j`` at ``theta``."""
        p = self._piece(j, theta)
        u = theta - self.cen.take(p)
        u *= self.scl.take(p)
        c, d = self.coef, self.dcoef
        r = c[-1].take(p)  # in place: the same operations as r = r * u + c[i], fewer temporaries
        for i in range(c.shape[0] - 2, -1, -1):
            r *= u
            r += c[i].take(p)
        dr = d[-1].take(p)
        for i in range(d.shape[0] - 2, -1, -1):
            dr *= u
            dr += d[i].take(p)
        return r, dr

    def blend_ts(self, j: Ints, w: Floats, theta: Floats) -> Floats:
        """(1 - w) T_s,j(theta) + w T_s,j+1(theta) [gf]."""
        q = 4 * j
        a = self._level_ts_of(q, j, theta, 0)
        b = self._level_ts_of(q, j, theta, 1)
        b -= a
        b *= w
        b += a
        return b

    def blend_ts_dts(self, j: Ints, w: Floats, theta: Floats) -> tuple[Floats, Floats]:
        """The blend of :meth:`blend_ts` and its dT_s/dtheta [gf/deg]."""
        a, da = self.level_ts_dts(j, theta)
        b, db = self.level_ts_dts(j + 1, theta)
        b -= a  # in place: a + w * (b - a), da + w * (db - da)
        b *= w
        b += a
        db -= da
        db *= w
        db += da
        return b, db

    # ----- scalar -----------------------------------------------------------------
    def interval_scalar(self, tl: float) -> tuple[int, float]:
        """:meth:`interval` of one T_l [gf] in plain Python (same arithmetic)."""
        j = bisect.bisect_right(self._tl, tl) - 1
        j = min(max(j, 0), self.n_levels - 2)
        return j, (tl - self._tl[j]) * self._inv_dtl_list[j]

    def _piece_u_scalar(self, j: int, theta: float) -> tuple[int, float]:
        """Piece index and scaled variable of ``theta`` on level ``j``."""
        b0, b1, b2 = self._brk[j]
        p = 4 * j + (theta > b0) + (theta > b1) + (theta > b2)
        return p, (theta - self._cen[p]) * self._scl[p]

    def level_ts_scalar(self, j: int, theta: float) -> float:
        """:meth:`level_ts` of one query in plain Python (the same bits)."""
        p, u = self._piece_u_scalar(j, theta)
        r, rest = self._coef[p]
        for c in rest:
            r = r * u + c
        return r

    def level_ts_dts_scalar(self, j: int, theta: float) -> tuple[float, float]:
        """:meth:`level_ts_dts` of one query in plain Python (the same bits)."""
        p, u = self._piece_u_scalar(j, theta)
        r, rest = self._coef[p]
        for c in rest:
            r = r * u + c
        d, rest = self._dcoef[p]
        for c in rest:
            d = d * u + c
        return r, d

    def blend_ts_scalar(self, j: int, w: float, theta: float) -> float:
        """:meth:`blend_ts` of one query in plain Python (the same bits; inlined: this is the
        scalar inverse's whole cost)."""
        brk, cen, scl, coef = self._brk, self._cen, self._scl, self._coef
        b0, b1, b2 = brk[j]
        p = 4 * j + (theta > b0) + (theta > b1) + (theta > b2)
        u = (theta - cen[p]) * scl[p]
        a, rest = coef[p]
        for c in rest:
            a = a * u + c
        b0, b1, b2 = brk[j + 1]
        p = 4 * j + 4 + (theta > b0) + (theta > b1) + (theta > b2)
        u = (theta - cen[p]) * scl[p]
        b, rest = coef[p]
        for c in rest:
            b = b * u + c
        return a + w * (b - a)

    def start_theta(self, j: Ints, w: Floats, ts: Floats) -> tuple[Floats, Floats, Floats]:
        """Start of the forward solve: bisection over the grid table, then a linear step.

        Returns ``(theta, cell_lo, cell_hi)``: the start and the grid cell that brackets the
        root when the blended curve is monotone.
        """
        g = self.grid_theta.size
        tab, dtab = self._tab, self._dtab
        idx = j * g  # flat index of the lower end of the cell, level j
        step = (g - 1) // 2
        while step:  # the tables shifted by step: tab[step:][idx] is tab[idx + step]
            f = np.take(dtab[step:], idx)
            f *= w
            f += np.take(tab[step:], idx)
            idx += step * (f <= ts)
            step //= 2
        fa = np.take(dtab, idx)
        fa *= w
        fa += np.take(tab, idx)
        fb = np.take(dtab[1:], idx)
        fb *= w
        fb += np.take(tab[1:], idx)
        fb -= fa
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.subtract(ts, fa, out=fa)
            t /= fb
        np.maximum(t, 0.0, out=t)  # clip to [0, 1], NaN (a flat cell) stays NaN
        np.minimum(t, 1.0, out=t)
        t[np.isnan(t)] = 0.5
        cell_lo = self.grid_theta[0] + (idx - j * g) * self._grid_h
        return cell_lo + t * self._grid_h, cell_lo, cell_lo + self._grid_h

    def newton_theta(self, j: Ints, w: Floats, ts: Floats, lo: Floats | None = None,
                     hi: Floats | None = None) -> tuple[Floats, NDArray[np.bool_]]:
        """Fast path of the forward solve: grid start, one or two Newton steps.

        Returns ``(theta, ok)``; ``ok`` marks results whose Newton step was below 1e-5 deg (or,
        after a second step, 1e-7 deg): quadratic convergence then leaves an error of order
        ``|T_s''/(2 T_s')| step**2``, about 1e-10 deg or less on these curves; and, when bounds
        are given, inside [lo, hi]. The others need :meth:`solve_theta_safe`. Without bounds the
        root is sought on the whole (extended) curve.
        """
        x = self.start_theta(j, w, ts)[0]
        if lo is not None and hi is not None:
            x = np.clip(x, lo, hi)
        f, df = self.blend_ts_dts(j, w, x)
        f -= ts
        with np.errstate(divide="ignore", invalid="ignore"):
            step = f / df
        x = x - step
        ok = np.abs(step) <= 1e-5
        again = np.flatnonzero(~ok)
        if again.size:  # a second step where the first was large
            ja, wa, xa = j[again], w[again], x[again]
            f, df = self.blend_ts_dts(ja, wa, xa)
            f -= ts[again]
            with np.errstate(divide="ignore", invalid="ignore"):
                step = f / df
            x[again] = xa - step
            ok[again] = np.abs(step) <= 1e-7
        if lo is not None and hi is not None:
            ok &= (x >= lo) & (x <= hi)
        return x, ok

    def solve_theta_safe(self, j: Ints, w: Floats, ts: Floats, lo: Floats, hi: Floats, *,
                         tol_deg: float = 1e-10, max_iter: int = 100) -> Floats:
        """Theta in [lo, hi] with blend_ts(j, w, theta) = ts: safeguarded Newton (arrays).

        Requires blend_ts(lo) <= ts <= blend_ts(hi). Keeps a bracket (the start grid cell when
        it brackets the root, else [lo, hi]) and bisects whenever a Newton step leaves it.
        """
        x, c_lo, c_hi = self.start_theta(j, w, ts)
        c_lo, c_hi = np.maximum(c_lo, lo), np.minimum(c_hi, hi)
        use = (c_lo <= c_hi) & (self.blend_ts(j, w, c_lo) <= ts) & (self.blend_ts(j, w, c_hi) >= ts)
        lo = np.where(use, c_lo, lo)
        hi = np.where(use, c_hi, hi)
        x = np.clip(x, lo, hi)
        out = x.copy()
        act = np.arange(x.size)
        for _ in range(max_iter):
            f, df = self.blend_ts_dts(j, w, x)
            f -= ts
            neg = f < 0
            lo = np.where(neg, x, lo)
            hi = np.where(neg, hi, x)
            with np.errstate(divide="ignore", invalid="ignore"):
                xn = x - f / df
            bad = ~((xn >= lo) & (xn <= hi))  # also NaN
            xn = np.where(bad, 0.5 * (lo + hi), xn)
            xn = np.where(f == 0, x, xn)
            done = (np.abs(xn - x) <= tol_deg) | (f == 0) | (hi - lo <= tol_deg)
            out[act] = xn
            if done.all():
                break
            keep = ~done
            act, x, lo, hi = act[keep], xn[keep], lo[keep], hi[keep]
            j, w, ts = j[keep], w[keep], ts[keep]
        return out

    def solve_theta(self, j: Ints, w: Floats, ts: Floats, lo: Floats, hi: Floats) -> Floats:
        """:meth:`newton_theta`, with :meth:`solve_theta_safe` where it did not converge."""
        x, ok = self.newton_theta(j, w, ts, lo, hi)
        if not ok.all():
            bad = np.flatnonzero(~ok)
            x[bad] = self.solve_theta_safe(j[bad], w[bad], ts[bad], lo[bad], hi[bad])
        return x

    def solve_theta_scalar(self, j: int, w: float, ts: float, lo: float, hi: float,
                           tol_deg: float = 1e-10, max_iter: int = 200) -> float:
        """Scalar :meth:`solve_theta_safe` in plain Python (bracketed Newton)."""
        g = self.grid_theta.size
        tab, dtab = self._tab_list, self._dtab_list
        cell = j * g
        step = (g - 1) // 2
        while step:  # the start of the vectorised path, in plain Python
            c = cell + step
            if tab[c] + w * dtab[c] <= ts:
                cell = c
            step //= 2
        fa, fb = tab[cell] + w * dtab[cell], tab[cell + 1] + w * dtab[cell + 1]
        t = min(max((ts - fa) / (fb - fa), 0.0), 1.0) if fb > fa else 0.5
        x = min(max(self._grid0 + (cell - j * g + t) * self._grid_h, lo), hi)
        for _ in range(max_iter):
            a, da = self.level_ts_dts_scalar(j, x)
            b, db = self.level_ts_dts_scalar(j + 1, x)
            f = a + w * (b - a) - ts
            if f == 0:
                return x
            if f < 0:
                lo = x
            else:
                hi = x
            df = da + w * (db - da)
            xn = x - f / df if df != 0 else lo - 1.0
            if not lo <= xn <= hi:
                xn = 0.5 * (lo + hi)
            if abs(xn - x) <= tol_deg or hi - lo <= tol_deg:
                return xn
            x = xn
        return x
