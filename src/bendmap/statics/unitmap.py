"""The calibrated statics of one unit on one branch: inverse, forward and feasibility.

:class:`UnitMap` holds, per T_l level, the onset, the largest angle and the fitted curve of one
(n_units, unit, direction); :class:`bendmap.statics.map.StaticsMap` holds one per unit and branch.
The method (``docs/statics.md``):

Inverse (the paper's): a query (theta, T_l) is feasible when T_l lies inside the calibrated
levels and ``theta_onset(T_l) <= theta <= theta_max(T_l)``, both linearly interpolated over
T_l (:mod:`bendmap.statics.levels`, the one rule over T_l); then T_s is the linear
interpolation over T_l between the fitted curves of the two neighbouring levels, evaluated at
theta.

Forward: the theta at which that interpolated T_s equals the given T_s (the exact inverse of
the above on the feasible range); below the range the unit stays at rest (straight, 0 deg, on
the bending branch); above it the unit saturates at theta_max.

Feasibility reason codes (:data:`REASONS`): 0 ``ok``, 1 ``below_onset``, 2 ``above_max``,
3 ``tl_range``, 4 ``not_finite``. Scalar calls raise :class:`~bendmap.errors.InfeasibleError`
(with ``reason`` and ``closest``); array calls raise too unless ``errors="nan"``, which puts NaN
where the code is not 0.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bendmap._compiled import compiled
from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.curve import CurveFit
from bendmap.statics.kernel import LevelKernel
from bendmap.statics.levels import blend_levels, interp_levels

Floats = NDArray[np.float64]
Ints = NDArray[np.intp]

__all__ = ["REASONS", "LEVEL_FIELDS", "UnitMap"]

#: The per-level columns of a :class:`UnitMap`, one value per calibrated T_l level.
LEVEL_FIELDS = ("levels_g", "ts_onset_g", "theta_onset_deg", "theta_max_deg", "theta_rest_deg")

REASONS: tuple[str, ...] = ("ok", "below_onset", "above_max", "tl_range", "not_finite")
_ERRORS = ("raise", "nan")
_REAL = (float, int)  # Python numbers (and numpy float64, a float subclass) take the scalar path
_CHUNK = 16384  # queries per block in the vectorised paths (keeps temporaries in cache)


def _ro(a: ArrayLike) -> Floats:
    out = np.array(a, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True)
class _LevelTables:
    """Per-level bounds cached for the fast paths: plain-Python lists for the scalar path,
    the arrays' level-to-level differences for the vectorised forward."""

    onset_deg: list[float]
    max_deg: list[float]
    rest_deg: list[float]
    tl_lo_g: float
    tl_hi_g: float
    d_onset_deg: Floats
    d_max_deg: Floats
    d_rest_deg: Floats


@dataclass(frozen=True, eq=False)
class UnitMap:
    """The calibrated statics of one unit of an n-unit robot on one branch.

    Attributes
    ----------
    n_units, unit, direction
        Which unit and branch (``docs/conventions.md``).
    levels_g : array, shape (L,)
        Calibrated T_l levels [gf], ascending (L >= 2).
    ts_onset_g, theta_onset_deg : array, shape (L,)
        Onset T_s [gf] and the angle right after it [deg] per level (for ``release``: the lower
        end of the releasing branch).
    theta_max_deg : array, shape (L,)
        Largest angle reached per level [deg].
    theta_rest_deg : array, shape (L,)
        Angle below the branch [deg]: 0 on the bending branch (straight), the residual angle
        on the releasing branch.
    curves : tuple of CurveFit, length L
    """

    n_units: int
    unit: str
    direction: str
    levels_g: Floats
    ts_onset_g: Floats
    theta_onset_deg: Floats
    theta_max_deg: Floats
    theta_rest_deg: Floats
    curves: tuple[CurveFit, ...]
    kernel: LevelKernel = field(init=False, repr=False, compare=False)
    _tables: _LevelTables = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in LEVEL_FIELDS:
            object.__setattr__(self, name, _ro(getattr(self, name)))
        L = self.levels_g.size
        where = f"n_units={self.n_units}, unit={self.unit}, direction={self.direction}"
        if L < 2:
            raise DataError(f"{where}: {L} T_l level(s); the map needs at least 2 to interpolate")
        if np.any(np.diff(self.levels_g) <= 0):
            raise DataError(f"{where}: T_l levels must be strictly ascending, got {self.levels_g}")
        for name in ("ts_onset_g", "theta_onset_deg", "theta_max_deg", "theta_rest_deg"):
            if getattr(self, name).shape != (L,):
                raise DataError(f"{where}: {name} has shape {getattr(self, name).shape}, "
                                f"expected ({L},)")
        if len(self.curves) != L:
            raise DataError(f"{where}: {len(self.curves)} curves for {L} levels")
        if np.any(self.theta_max_deg <= self.theta_onset_deg):
            raise DataError(f"{where}: theta_max_deg must exceed theta_onset_deg at every level")
        object.__setattr__(self, "curves", tuple(self.curves))
        object.__setattr__(self, "kernel", LevelKernel(self.levels_g, self.curves))
        object.__setattr__(self, "_tables", _LevelTables(
            onset_deg=self.theta_onset_deg.tolist(), max_deg=self.theta_max_deg.tolist(),
            rest_deg=self.theta_rest_deg.tolist(), tl_lo_g=float(self.levels_g[0]),
            tl_hi_g=float(self.levels_g[-1]), d_onset_deg=np.diff(self.theta_onset_deg),
            d_max_deg=np.diff(self.theta_max_deg), d_rest_deg=np.diff(self.theta_rest_deg)))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, UnitMap):
            return NotImplemented
        arrays = LEVEL_FIELDS
        return ((self.n_units, self.unit, self.direction, self.curves)
                == (other.n_units, other.unit, other.direction, other.curves)
                and all(np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays))

    __hash__ = None  # type: ignore[assignment]

    @property
    def label(self) -> str:
        """``n_units=..., unit=..., direction=...``, for messages."""
        return f"n_units={self.n_units}, unit={self.unit}, direction={self.direction}"

    def __repr__(self) -> str:
        levels = ", ".join(f"{v:g}" for v in self.levels_g)
        return (f"UnitMap({self.label}, levels_g=[{levels}], theta_deg="
                f"{float(self.theta_onset_deg.min()):.3g}..{float(self.theta_max_deg.max()):.3g})")

    # ----- feasibility --------------------------------------------------------------
    def _codes(self, theta: Floats, tl: Floats, j: Ints, w: Floats) -> NDArray[np.int8]:
        # Later reasons win (a non-finite T_l is also outside the levels: code 4), so the code
        # is the largest reason that applies; the bounds are blend_levels' bits, with the
        # level-to-level differences precomputed (w * d + v0 is v0 + w * d: IEEE + and * commute).
        c = self._tables
        with np.errstate(invalid="ignore"):  # T_l = +-inf: w * 0 where levels agree; code 4
            lo = c.d_onset_deg.take(j)
            lo *= w
            lo += self.theta_onset_deg.take(j)
            hi = c.d_max_deg.take(j)
            hi *= w
            hi += self.theta_max_deg.take(j)
        code = np.less(theta, lo).view(np.int8)
        above = np.greater(theta, hi).view(np.int8)
        above += above  # 2 where above the largest angle
        np.maximum(code, above, out=code)
        out = np.less(tl, c.tl_lo_g)
        out |= np.greater(tl, c.tl_hi_g)
        if out.any():
            code[out] = 3
        finite = np.isfinite(theta)
        finite &= np.isfinite(tl)
        if not finite.all():
            code[~finite] = 4
        return code

    def feasibility(self, theta_deg: ArrayLike, tl_g: ArrayLike) -> NDArray[np.int8]:
        """Reason codes (:data:`REASONS`) of inverse queries; shape of the broadcast inputs."""
        th, tl = np.broadcast_arrays(np.asarray(theta_deg, dtype=float),
                                     np.asarray(tl_g, dtype=float))
        j, w = self.kernel.interval(tl.ravel())
        return self._codes(th.ravel(), tl.ravel(), j, w).reshape(th.shape)

    def theta_range_deg(self, tl_g: ArrayLike, *, extrapolate: bool = False) -> tuple[Any, Any]:
        """Feasible angles ``(theta_lo_deg, theta_hi_deg)`` at ``tl_g`` [gf] (linear in T_l).

        Exactly the bounds :meth:`feasibility` applies (floats for a scalar ``tl_g``, else arrays
        of its shape). Outside the calibrated levels raises
        :class:`~bendmap.errors.InfeasibleError` (``reason="tl_range"``) unless
        ``extrapolate`` (:func:`bendmap.statics.levels.interp_levels`).
        """
        lo = interp_levels(tl_g, self.levels_g, self.theta_onset_deg, extrapolate=extrapolate,
                           where=self.label)
        hi = interp_levels(tl_g, self.levels_g, self.theta_max_deg, extrapolate=True)
        if lo.ndim == 0:
            return float(lo), float(hi)
        return lo, hi

    def infeasible_error(self, theta: float, tl: float, code: int) -> InfeasibleError:
        """The error (message, reason, closest feasible point) of one infeasible query."""
        if code == 4:
            return InfeasibleError(f"{self.label}: theta={theta!r} deg, T_l={tl!r} g must be "
                                   "finite", reason="not_finite")
        c = self._tables
        t = min(max(tl, c.tl_lo_g), c.tl_hi_g)
        j, w = self.kernel.interval_scalar(t)
        lo = blend_levels(j, w, c.onset_deg)
        hi = blend_levels(j, w, c.max_deg)
        th = min(max(theta, lo), hi) if np.isfinite(theta) else lo
        closest = {"theta_deg": th, "tl_g": t,
                   "ts_g": self.kernel.blend_ts_scalar(j, w, th)}
        if code == 3:
            msg = (f"T_l={tl:g} g is outside the calibrated levels [{c.tl_lo_g:g}, "
                   f"{c.tl_hi_g:g}] g")
        elif code == 1:
            msg = (f"theta={theta:g} deg is below the onset angle {lo:.4g} deg at T_l={tl:g} g "
                   f"(pre-bending region)")
        else:
            msg = f"theta={theta:g} deg is above the largest angle {hi:.4g} deg at T_l={tl:g} g"
        return InfeasibleError(f"{self.label}: {msg}; feasible theta at T_l={t:g} g: "
                               f"[{lo:.4g}, {hi:.4g}] deg", reason=REASONS[code], closest=closest)

    # ----- inverse -------------------------------------------------------------------
    def ts_from_theta(self, theta_deg: ArrayLike, tl_g: ArrayLike, *, errors: str = "raise",
                      extrapolate: bool = False) -> Any:
        """T_s [gf] for bending angle ``theta_deg`` [deg] at ``tl_g`` [gf] (broadcast shapes).

        A float for scalar input, else an array of the broadcast shape. ``extrapolate=True``
        skips the feasibility checks: the curves and the linear rule over T_l continue.
        """
        if isinstance(theta_deg, _REAL) and isinstance(tl_g, _REAL) and errors in _ERRORS:
            return self._inverse_scalar(float(theta_deg), float(tl_g), errors, extrapolate)
        if errors not in _ERRORS:
            raise DataError(f"errors must be one of {', '.join(_ERRORS)}, got {errors!r}")
        k = self.kernel
        if np.ndim(theta_deg) == 0 and np.ndim(tl_g) == 0:  # 0-d arrays
            return self._inverse_scalar(float(theta_deg), float(tl_g),  # type: ignore[arg-type]
                                        errors, extrapolate)
        th_b, tl_b = np.broadcast_arrays(np.asarray(theta_deg, dtype=float),
                                         np.asarray(tl_g, dtype=float))
        shape = th_b.shape
        th_a, tl_a = th_b.ravel(), tl_b.ravel()
        ts = np.empty(th_a.size)
        codes = np.empty(th_a.size, dtype=np.int8)
        if compiled():  # the same bits, query by query (bendmap.statics._numba_inverse)
            from bendmap.statics._numba_inverse import inverse_batch

            c = self._tables
            inverse_batch(th_a, tl_a, k.levels_g, k.inv_dtl, k._b0, k._b1, k._b2, k.cen, k.scl,
                          k.coef, self.theta_onset_deg, c.d_onset_deg, self.theta_max_deg,
                          c.d_max_deg, c.tl_lo_g, c.tl_hi_g, ts, codes)
        else:
            for a in range(0, th_a.size, _CHUNK):  # cache-sized blocks
                b = a + _CHUNK
                jj, ww = k.interval(tl_a[a:b])
                ts[a:b] = k.blend_ts(jj, ww, th_a[a:b])
                codes[a:b] = self._codes(th_a[a:b], tl_a[a:b], jj, ww)
        if extrapolate:
            codes[codes != 4] = 0
        bad = codes != 0
        if bad.any():
            if errors == "raise":
                i = int(np.flatnonzero(bad)[0])
                err = self.infeasible_error(float(th_a[i]), float(tl_a[i]), int(codes[i]))
                raise InfeasibleError(f"{err} (query {i}; {int(bad.sum())} of {bad.size} "
                                      "infeasible)", reason=err.reason, closest=err.closest)
            ts[bad] = np.nan
        return ts.reshape(shape)

    def _inverse_scalar(self, theta: float, tl: float, errors: str, extrapolate: bool) -> float:
        """:meth:`ts_from_theta` of one query in plain Python (the array path's bits)."""
        k = self.kernel
        levels = k._tl
        j = bisect.bisect_right(levels, tl) - 1  # kernel.interval_scalar, inlined
        if j < 0:
            j = 0
        elif j > k.n_levels - 2:
            j = k.n_levels - 2
        w = (tl - levels[j]) * k._inv_dtl_list[j]
        finite = theta - theta == 0.0 and tl - tl == 0.0  # False for NaN and +-inf
        if not extrapolate or not finite:
            c = self._tables
            code = 0
            if not finite:
                code = 4
            elif tl < c.tl_lo_g or tl > c.tl_hi_g:
                code = 3
            else:
                on, mx = c.onset_deg, c.max_deg  # blend_levels(j, w, ...), inlined
                if theta < on[j] + w * (on[j + 1] - on[j]):
                    code = 1
                elif theta > mx[j] + w * (mx[j + 1] - mx[j]):
                    code = 2
            if code:
                if errors == "nan":
                    return float("nan")
                raise self.infeasible_error(theta, tl, code)
        return k.blend_ts_scalar(j, w, theta)

    # ----- forward -------------------------------------------------------------------
    def theta_from_ts(self, tl_g: ArrayLike, ts_g: ArrayLike, *, errors: str = "raise",
                      extrapolate: bool = False) -> Any:
        """Bending angle [deg] at tensions (``tl_g``, ``ts_g``) [gf]; broadcast shape.

        A float for scalar input, else an array. ``extrapolate=True`` accepts T_l outside the
        levels (the bounds and curves continue linearly over T_l).
        """
        if errors not in _ERRORS:
            raise DataError(f"errors must be one of {', '.join(_ERRORS)}, got {errors!r}")
        if np.ndim(tl_g) == 0 and np.ndim(ts_g) == 0 and not extrapolate:
            tl1, ts1 = float(tl_g), float(ts_g)  # type: ignore[arg-type]
            if self._tables.tl_lo_g <= tl1 <= self._tables.tl_hi_g and 0.0 <= ts1 < np.inf:
                return self._forward_scalar(tl1, ts1)
        shape, tl_c, ts_c, bad = self.forward_queries(tl_g, ts_g, errors=errors,
                                                      extrapolate=extrapolate)
        res = self.forward_solve(tl_c, ts_c, bad, self.forward_intervals(tl_c)).reshape(shape)
        return float(res) if res.ndim == 0 else res

    def forward_intervals(self, tl_c: Floats) -> list[tuple[Ints, Floats]]:
        """``kernel.interval`` of each block of checked T_l (:meth:`forward_queries`)."""
        return [self.kernel.interval(tl_c[a:a + _CHUNK]) for a in range(0, tl_c.size, _CHUNK)]

    def forward_queries(self, tl_g: ArrayLike, ts_g: ArrayLike, *, errors: str = "raise",
                        extrapolate: bool = False
                        ) -> tuple[tuple[int, ...], Floats, Floats, NDArray[np.bool_]]:
        """Checked forward queries: ``(shape, tl_c, ts_c, bad)`` (flat arrays, shape (n,)).

        ``bad`` marks the queries that give NaN (not finite, or T_l outside the levels without
        ``extrapolate``); there ``tl_c``/``ts_c`` hold harmless values. Raises as
        :meth:`theta_from_ts` does.
        """
        tl, ts = np.broadcast_arrays(np.asarray(tl_g, dtype=float), np.asarray(ts_g, dtype=float))
        shape = tl.shape
        tl, ts = tl.ravel(), ts.ravel()
        bad = ~(np.isfinite(tl) & np.isfinite(ts))
        if not extrapolate:
            bad |= (tl < self.levels_g[0]) | (tl > self.levels_g[-1])
        if (ts < 0).any():
            raise DataError(f"{self.label}: T_s must be >= 0 g, got {float(ts[ts < 0][0]):g}")
        if bad.any() and errors == "raise":
            i = int(np.flatnonzero(bad)[0])
            t, v = float(tl[i]), float(ts[i])
            where = f"{self.label}: " + (f"query {i}: " if tl.size > 1 else "")
            if not (np.isfinite(t) and np.isfinite(v)):
                raise InfeasibleError(f"{where}T_l={t!r} g, T_s={v!r} g must be finite",
                                      reason="not_finite")
            lo, hi = self._tables.tl_lo_g, self._tables.tl_hi_g
            raise InfeasibleError(f"{where}T_l={t:g} g is outside the calibrated levels "
                                  f"[{lo:g}, {hi:g}] g", reason="tl_range",
                                  closest={"tl_g": min(max(t, lo), hi), "ts_g": v})
        return shape, np.where(bad, self.levels_g[0], tl), np.where(bad, 0.0, ts), bad

    def forward_solve(self, tl_c: Floats, ts_c: Floats, bad: NDArray[np.bool_],
                      intervals: list[tuple[Ints, Floats]]) -> Floats:
        """Angles [deg] of checked queries (:meth:`forward_queries`), flat, NaN where ``bad``.

        ``intervals``: :meth:`forward_intervals` of ``tl_c``; a chain whose units share their
        T_l levels computes them once for all its units.
        """
        out = np.empty(tl_c.size)
        parts = []
        for a, (j, w) in zip(range(0, tl_c.size, _CHUNK), intervals, strict=True):
            b = a + _CHUNK
            out[a:b], rest = self._forward_block(ts_c[a:b], j, w)
            parts.append(rest + a)
        slow = np.concatenate(parts) if parts else np.empty(0, dtype=np.intp)
        if slow.size:  # the few the fast path left, in one batch
            out[slow] = self._forward_careful(tl_c[slow], ts_c[slow])
        out[bad] = np.nan
        return out

    def _forward_scalar(self, tl: float, ts: float) -> float:
        k = self.kernel
        j, w = k.interval_scalar(tl)
        c = self._tables
        lo = blend_levels(j, w, c.onset_deg)
        hi = blend_levels(j, w, c.max_deg)
        if ts < k.blend_ts_scalar(j, w, lo):
            return blend_levels(j, w, c.rest_deg)
        if ts >= k.blend_ts_scalar(j, w, hi):
            return hi
        return k.solve_theta_scalar(j, w, ts, lo, hi)

    def _forward_block(self, ts: Floats, j: Ints, w: Floats) -> tuple[Floats, Ints]:
        """Fast forward: solve on the extended curve, then clamp (monotone curves).

        ``j``, ``w``: the T_l interval of each query (``kernel.interval``). Returns the angles
        and the indices left to :meth:`_forward_careful`: those the Newton steps did not settle
        and those within 1e-9 deg of a bound.
        """
        k = self.kernel
        c = self._tables
        on, mx, rs = self.theta_onset_deg, self.theta_max_deg, self.theta_rest_deg
        don, dmx, drs = c.d_onset_deg, c.d_max_deg, c.d_rest_deg
        lo = np.take(don, j)  # blend_levels(j, w, on), in place, the differences precomputed
        lo *= w
        lo += np.take(on, j)
        hi = np.take(dmx, j)
        hi *= w
        hi += np.take(mx, j)
        x, ok = k.newton_theta(j, w, ts)
        rest = np.take(drs, j)
        rest *= w
        rest += np.take(rs, j)
        out = np.where(x < lo, rest, np.minimum(x, hi))
        slow = ~ok | (np.abs(x - lo) <= 1e-9) | (np.abs(x - hi) <= 1e-9)
        return out, np.flatnonzero(slow)

    def _forward_careful(self, tl: Floats, ts: Floats) -> Floats:
        """Forward by the definition: compare with T_s at the bounds, solve in between."""
        k = self.kernel
        j, w = k.interval(tl)
        lo = blend_levels(j, w, self.theta_onset_deg)
        hi = blend_levels(j, w, self.theta_max_deg)
        below = ts < k.blend_ts(j, w, lo)
        out = np.where(below, blend_levels(j, w, self.theta_rest_deg), hi)
        mid = np.flatnonzero(~below & (ts < k.blend_ts(j, w, hi)))
        if mid.size:
            out[mid] = k.solve_theta(j[mid], w[mid], ts[mid], lo[mid], hi[mid])
        return out
