"""The experimental statics map: inverse T_s(theta, T_l), forward theta(T_l, T_s), feasibility.

Built by :func:`map_from_sweeps` from a sweep table (``docs/statics.md``): per (n_units, unit,
direction) and T_l level, the bending onset (:mod:`bendmap.onset`), the maximum angle reached
and a fitted curve T_s(theta) (:mod:`bendmap.fitting`).

Inverse (the paper's method): a query (theta, T_l) is feasible when T_l lies inside the
calibrated levels and ``theta_onset(T_l) <= theta <= theta_max(T_l)``, both linearly
interpolated over T_l; then T_s is the linear interpolation over T_l between the fitted curves
of the two neighbouring levels, evaluated at theta.

Forward: for every unit of the chain, the theta at which that interpolated T_s equals the given
T_s (the exact inverse of the above on the feasible range); below the range the unit stays at
rest (straight, 0 deg, on the bending branch); above it the unit saturates at theta_max.

Feasibility reason codes (:data:`REASONS`, returned by :meth:`StaticsMap.feasibility`):
0 ``ok``, 1 ``below_onset``, 2 ``above_max``, 3 ``tl_range``, 4 ``not_finite``. Scalar calls
raise :class:`~bendmap.errors.InfeasibleError` (with ``reason`` and ``closest``); array calls
raise too unless ``errors="nan"``, which puts NaN where the code is not 0.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from bendmap.errors import DataError, InfeasibleError
from bendmap.fitting import CurveFit, FitSettings, branch_from_sweep, fit_curve
from bendmap.kernel import LevelKernel
from bendmap.onset import OnsetSettings, onsets_of_level
from bendmap.sweeps import Sweeps
from bendmap.units import check_direction, check_n_units, check_unit, unit_names

__all__ = ["REASONS", "UnitMap", "StaticsMap", "map_from_sweeps", "sweeps_sha256"]

REASONS: tuple[str, ...] = ("ok", "below_onset", "above_max", "tl_range", "not_finite")
_ERRORS = ("raise", "nan")
_CHUNK = 16384  # queries per block in the vectorised paths (keeps temporaries in cache)


def _ro(a) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class UnitMap:
    """The calibrated statics of one unit of an n-unit robot on one branch.

    Attributes
    ----------
    n_units, unit, direction
        Which unit and branch (``docs/conventions.md``).
    tl_g : array, shape (L,)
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
    tl_g: np.ndarray
    ts_onset_g: np.ndarray
    theta_onset_deg: np.ndarray
    theta_max_deg: np.ndarray
    theta_rest_deg: np.ndarray
    curves: tuple[CurveFit, ...]
    kernel: LevelKernel = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("tl_g", "ts_onset_g", "theta_onset_deg", "theta_max_deg", "theta_rest_deg"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        L = self.tl_g.size
        where = f"n_units={self.n_units}, unit={self.unit}, direction={self.direction}"
        if L < 2:
            raise DataError(f"{where}: {L} T_l level(s); the map needs at least 2 to interpolate")
        if np.any(np.diff(self.tl_g) <= 0):
            raise DataError(f"{where}: T_l levels must be strictly ascending, got {self.tl_g}")
        for name in ("ts_onset_g", "theta_onset_deg", "theta_max_deg", "theta_rest_deg"):
            if getattr(self, name).shape != (L,):
                raise DataError(f"{where}: {name} has shape {getattr(self, name).shape}, "
                                f"expected ({L},)")
        if len(self.curves) != L:
            raise DataError(f"{where}: {len(self.curves)} curves for {L} levels")
        if np.any(self.theta_max_deg <= self.theta_onset_deg):
            raise DataError(f"{where}: theta_max_deg must exceed theta_onset_deg at every level")
        object.__setattr__(self, "curves", tuple(self.curves))
        object.__setattr__(self, "kernel", LevelKernel(self.tl_g, self.curves))

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, UnitMap):
            return NotImplemented
        arrays = ("tl_g", "ts_onset_g", "theta_onset_deg", "theta_max_deg", "theta_rest_deg")
        return ((self.n_units, self.unit, self.direction, self.curves)
                == (other.n_units, other.unit, other.direction, other.curves)
                and all(np.array_equal(getattr(self, a), getattr(other, a)) for a in arrays))

    __hash__ = None  # type: ignore[assignment]

    @property
    def label(self) -> str:
        return f"n_units={self.n_units}, unit={self.unit}, direction={self.direction}"

    # ----- feasibility --------------------------------------------------------------
    def _codes(self, theta, tl, j, w) -> np.ndarray:
        k = self.kernel
        code = np.zeros(theta.shape, dtype=np.int8)
        lo = k.levels_interp(j, w, self.theta_onset_deg)
        hi = k.levels_interp(j, w, self.theta_max_deg)
        code[theta < lo] = 1
        code[theta > hi] = 2
        code[(tl < self.tl_g[0]) | (tl > self.tl_g[-1])] = 3
        code[~(np.isfinite(theta) & np.isfinite(tl))] = 4
        return code

    def feasibility(self, theta_deg, tl_g) -> np.ndarray:
        """Reason codes (:data:`REASONS`) of inverse queries; shape of the broadcast inputs."""
        th, tl = np.broadcast_arrays(np.asarray(theta_deg, dtype=float),
                                     np.asarray(tl_g, dtype=float))
        j, w = self.kernel.interval(tl.ravel())
        return self._codes(th.ravel(), tl.ravel(), j, w).reshape(th.shape)

    def theta_range(self, tl_g):
        """Feasible angles ``(theta_lo_deg, theta_hi_deg)`` at ``tl_g`` [gf] (linear in T_l).

        Exactly the bounds :meth:`feasibility` applies; outside the levels they extrapolate.
        """
        tl = np.asarray(tl_g, dtype=float)
        j, w = self.kernel.interval(tl.ravel())
        lo = self.kernel.levels_interp(j, w, self.theta_onset_deg).reshape(tl.shape)
        hi = self.kernel.levels_interp(j, w, self.theta_max_deg).reshape(tl.shape)
        if tl.ndim == 0:
            return float(lo), float(hi)
        return lo, hi

    def infeasible_error(self, theta: float, tl: float, code: int) -> InfeasibleError:
        """The error (message, reason, closest feasible point) of one infeasible query."""
        if code == 4:
            return InfeasibleError(f"{self.label}: theta={theta!r} deg, T_l={tl!r} g must be "
                                   "finite", reason="not_finite")
        t = min(max(tl, float(self.tl_g[0])), float(self.tl_g[-1]))
        j, w = self.kernel.interval_scalar(t)
        lo = float(self.theta_onset_deg[j] + w * (self.theta_onset_deg[j + 1] - self.theta_onset_deg[j]))
        hi = float(self.theta_max_deg[j] + w * (self.theta_max_deg[j + 1] - self.theta_max_deg[j]))
        th = min(max(theta, lo), hi) if np.isfinite(theta) else lo
        closest = {"theta_deg": th, "tl_g": t,
                   "ts_g": self.kernel.blend_ts_scalar(j, w, th)}
        if code == 3:
            msg = (f"T_l={tl:g} g is outside the calibrated levels [{self.tl_g[0]:g}, "
                   f"{self.tl_g[-1]:g}] g")
        elif code == 1:
            msg = (f"theta={theta:g} deg is below the onset angle {lo:.4g} deg at T_l={tl:g} g "
                   f"(pre-bending region)")
        else:
            msg = f"theta={theta:g} deg is above the largest angle {hi:.4g} deg at T_l={tl:g} g"
        return InfeasibleError(f"{self.label}: {msg}; feasible theta at this T_l: "
                               f"[{lo:.4g}, {hi:.4g}] deg", reason=REASONS[code], closest=closest)

    # ----- inverse -------------------------------------------------------------------
    def ts_from_theta(self, theta_deg, tl_g, *, errors: str = "raise", extrapolate: bool = False):
        """T_s [gf] for bending angle ``theta_deg`` [deg] at ``tl_g`` [gf] (broadcast shapes)."""
        if errors not in _ERRORS:
            raise DataError(f"errors must be one of {', '.join(_ERRORS)}, got {errors!r}")
        k = self.kernel
        if np.ndim(theta_deg) == 0 and np.ndim(tl_g) == 0:
            theta, tl = float(theta_deg), float(tl_g)
            j, w = k.interval_scalar(tl)
            if not extrapolate or not (np.isfinite(theta) and np.isfinite(tl)):
                lo_j, lo_k = self._lo[j], self._lo[j + 1]
                hi_j, hi_k = self._hi[j], self._hi[j + 1]
                code = 0
                if not (theta == theta and tl == tl) or abs(theta) == np.inf or abs(tl) == np.inf:
                    code = 4
                elif tl < self._tl0 or tl > self._tl1:
                    code = 3
                elif theta < lo_j + w * (lo_k - lo_j):
                    code = 1
                elif theta > hi_j + w * (hi_k - hi_j):
                    code = 2
                if code:
                    if errors == "nan":
                        return float("nan")
                    raise self.infeasible_error(theta, tl, code)
            return k.blend_ts_scalar(j, w, theta)
        th, tl = np.broadcast_arrays(np.asarray(theta_deg, dtype=float),
                                     np.asarray(tl_g, dtype=float))
        shape = th.shape
        th, tl = th.ravel(), tl.ravel()
        ts = np.empty(th.size)
        code = np.empty(th.size, dtype=np.int8)
        for a in range(0, th.size, _CHUNK):  # cache-sized blocks
            b = a + _CHUNK
            j, w = k.interval(tl[a:b])
            ts[a:b] = k.blend_ts(j, w, th[a:b])
            code[a:b] = self._codes(th[a:b], tl[a:b], j, w)
        if extrapolate:
            code[code != 4] = 0
        bad = code != 0
        if bad.any():
            if errors == "raise":
                i = int(np.flatnonzero(bad)[0])
                err = self.infeasible_error(float(th[i]), float(tl[i]), int(code[i]))
                raise InfeasibleError(f"{err} (query {i}; {int(bad.sum())} of {bad.size} "
                                      "infeasible)", reason=err.reason, closest=err.closest)
            ts[bad] = np.nan
        return ts.reshape(shape)

    # ----- forward -------------------------------------------------------------------
    def theta_from_ts(self, tl_g, ts_g, *, errors: str = "raise", extrapolate: bool = False):
        """Bending angle [deg] at tensions (``tl_g``, ``ts_g``) [gf]; broadcast shape."""
        if errors not in _ERRORS:
            raise DataError(f"errors must be one of {', '.join(_ERRORS)}, got {errors!r}")
        k = self.kernel
        if np.ndim(tl_g) == 0 and np.ndim(ts_g) == 0 and not extrapolate:
            tl1, ts1 = float(tl_g), float(ts_g)
            if self._tl0 <= tl1 <= self._tl1 and 0.0 <= ts1 < np.inf:
                return self._forward_scalar(tl1, ts1)
        tl, ts = np.broadcast_arrays(np.asarray(tl_g, dtype=float), np.asarray(ts_g, dtype=float))
        shape = tl.shape
        tl, ts = tl.ravel(), ts.ravel()
        bad = ~(np.isfinite(tl) & np.isfinite(ts))
        if not extrapolate:
            bad |= (tl < self.tl_g[0]) | (tl > self.tl_g[-1])
        if (ts < 0).any():
            raise DataError(f"{self.label}: T_s must be >= 0 g, got {float(ts[ts < 0][0]):g}")
        if bad.any() and errors == "raise":
            i = int(np.flatnonzero(bad)[0])
            code = 4 if not (np.isfinite(tl[i]) and np.isfinite(ts[i])) else 3
            th_probe = float(self.theta_onset_deg[0]) if code == 3 else float("nan")
            err = self.infeasible_error(th_probe, float(tl[i]), code)
            raise InfeasibleError(str(err), reason=err.reason, closest={"tl_g": err.closest[
                "tl_g"], "ts_g": float(ts[i])} if code == 3 else None)
        tl_c = np.where(bad, self.tl_g[0], tl)
        ts_c = np.where(bad, 0.0, ts)
        out = np.empty(tl.size)
        slow = []
        for a in range(0, tl.size, _CHUNK):  # cache-sized blocks
            b = a + _CHUNK
            out[a:b], rest = self._forward_block(tl_c[a:b], ts_c[a:b])
            slow.append(rest + a)
        slow = np.concatenate(slow)
        if slow.size:  # the few the fast path left, in one batch
            out[slow] = self._forward_careful(tl_c[slow], ts_c[slow])
        out[bad] = np.nan
        out = out.reshape(shape)
        return float(out) if out.ndim == 0 else out

    def _forward_scalar(self, tl: float, ts: float) -> float:
        k = self.kernel
        j, w = k.interval_scalar(tl)
        lo = self._lo[j] + w * (self._lo[j + 1] - self._lo[j])
        hi = self._hi[j] + w * (self._hi[j + 1] - self._hi[j])
        if ts < k.blend_ts_scalar(j, w, lo):
            rest = self.kernel_lists[4]
            return rest[j] + w * (rest[j + 1] - rest[j])
        if ts >= k.blend_ts_scalar(j, w, hi):
            return hi
        return k.solve_theta_scalar(j, w, ts, lo, hi)

    def _forward_block(self, tl, ts):
        """Fast forward: solve on the extended curve, then clamp (monotone curves).

        Returns the angles and the indices left to :meth:`_forward_careful`: those the
        Newton steps did not settle and those within 1e-9 deg of a bound.
        """
        k = self.kernel
        j, w = k.interval(tl)
        lo = k.levels_interp(j, w, self.theta_onset_deg)
        hi = k.levels_interp(j, w, self.theta_max_deg)
        x, ok = k.newton_theta(j, w, ts)
        below = x < lo
        out = np.where(below, k.levels_interp(j, w, self.theta_rest_deg), np.minimum(x, hi))
        slow = ~ok | (np.abs(x - lo) <= 1e-9) | (np.abs(x - hi) <= 1e-9)
        return out, np.flatnonzero(slow)

    def _forward_careful(self, tl, ts):
        """Forward by the definition: compare with T_s at the bounds, solve in between."""
        k = self.kernel
        j, w = k.interval(tl)
        lo = k.levels_interp(j, w, self.theta_onset_deg)
        hi = k.levels_interp(j, w, self.theta_max_deg)
        below = ts < k.blend_ts(j, w, lo)
        out = np.where(below, k.levels_interp(j, w, self.theta_rest_deg), hi)
        mid = np.flatnonzero(~below & (ts < k.blend_ts(j, w, hi)))
        if mid.size:
            out[mid] = k.solve_theta(j[mid], w[mid], ts[mid], lo[mid], hi[mid])
        return out

    @property
    def _lo(self):
        return self.kernel_lists[0]

    @property
    def _hi(self):
        return self.kernel_lists[1]

    @property
    def _tl0(self):
        return self.kernel_lists[2]

    @property
    def _tl1(self):
        return self.kernel_lists[3]

    @property
    def kernel_lists(self):
        cache = self.__dict__.get("_lists")
        if cache is None:
            cache = (self.theta_onset_deg.tolist(), self.theta_max_deg.tolist(),
                     float(self.tl_g[0]), float(self.tl_g[-1]), self.theta_rest_deg.tolist())
            object.__setattr__(self, "_lists", cache)
        return cache


def sweeps_sha256(sweeps: Sweeps) -> str:
    """SHA-256 identifying the content of a sweep table (not its file's comments or layout).

    Hashes, per column in file order, the column name and its values: numbers as little-endian
    float64, names as UTF-8 text joined by newlines.
    """
    h = hashlib.sha256(b"bendmap.sweeps/1")
    for name, col in sweeps.columns().items():
        h.update(b"\0" + name.encode("utf-8") + b"\0")
        if col.dtype.kind in "US":
            h.update("\n".join(col.tolist()).encode("utf-8"))
        else:
            h.update(np.ascontiguousarray(col, dtype="<f8").tobytes())
    return h.hexdigest()


@dataclass(frozen=True)
class StaticsMap:
    """The statics maps of every robot size, unit and branch of a sweep table.

    Attributes
    ----------
    unit_maps : tuple of UnitMap
    settings : FitSettings
    onset_settings : OnsetSettings
    source_sha256 : str
        :func:`sweeps_sha256` of the sweeps it was built from.
    source : str
        Where the sweeps came from (file name), for messages.
    bendmap_version : str
        The bendmap version that built it.
    """

    unit_maps: tuple[UnitMap, ...]
    settings: FitSettings = field(default_factory=FitSettings)
    onset_settings: OnsetSettings = field(default_factory=OnsetSettings)
    source_sha256: str = ""
    source: str = "<memory>"
    bendmap_version: str = ""

    def __post_init__(self) -> None:
        object.__setattr__(self, "unit_maps", tuple(self.unit_maps))
        index = {}
        for um in self.unit_maps:
            key = (um.n_units, um.unit, um.direction)
            if key in index:
                raise DataError(f"duplicate unit map for {um.label}")
            index[key] = um
        object.__setattr__(self, "_index", index)
        if not self.bendmap_version:
            from bendmap import __version__
            object.__setattr__(self, "bendmap_version", __version__)

    def sizes(self) -> tuple[int, ...]:
        """Robot sizes in the map, ascending."""
        return tuple(sorted({um.n_units for um in self.unit_maps}))

    def directions(self, n_units: int) -> tuple[str, ...]:
        return tuple(d for d in ("bend", "release")
                     if all((n_units, u, d) in self._index for u in unit_names(n_units)))

    def unit_map(self, n_units: int, unit: str, direction: str = "bend") -> UnitMap:
        """The :class:`UnitMap` of one unit and branch; DataError naming what exists."""
        um = self._index.get((n_units, unit, direction))
        if um is not None:
            return um
        n = check_n_units(n_units)
        check_unit(n, unit)
        check_direction(direction)
        have = ", ".join(f"n_units={k[0]} {k[1]} {k[2]}" for k in self._index) or "none"
        raise DataError(f"the map has no curves for n_units={n}, unit={unit}, "
                        f"direction={direction}; it has: {have}")

    def ts_from_theta(self, theta_deg, tl_g, *, n_units: int, unit: str,
                      direction: str = "bend", errors: str = "raise", extrapolate: bool = False):
        """T_s [gf] that bends ``unit`` to ``theta_deg`` [deg] at ``tl_g`` [gf].

        Vectorised over broadcasting arrays (float for scalar input). Scalars raise
        :class:`~bendmap.errors.InfeasibleError` on infeasible input; arrays raise too unless
        ``errors="nan"`` (NaN there; see :meth:`feasibility` for the reason codes).
        ``extrapolate=True`` skips the feasibility checks (explicit opt-in).
        """
        return self.unit_map(n_units, unit, direction).ts_from_theta(
            theta_deg, tl_g, errors=errors, extrapolate=extrapolate)

    def feasibility(self, theta_deg, tl_g, *, n_units: int, unit: str,
                    direction: str = "bend") -> np.ndarray:
        """Reason codes (int8, :data:`REASONS`) of inverse queries, shape of the inputs."""
        return self.unit_map(n_units, unit, direction).feasibility(theta_deg, tl_g)

    def theta_from_ts(self, tl_g, ts_g, *, n_units: int, direction: str = "bend",
                      errors: str = "raise", extrapolate: bool = False) -> dict:
        """Angles [deg] of every unit of the chain at tensions (``tl_g``, ``ts_g``) [gf].

        Returns ``{unit name: theta_deg}`` (distal first; float for scalar input, else an array
        of the broadcast shape). Below a unit's onset it stays at rest (0 deg on the bending
        branch); beyond its stop it saturates at theta_max. T_l outside the calibrated levels
        raises (or gives NaN with ``errors="nan"``) unless ``extrapolate=True``.
        """
        n = check_n_units(n_units)
        return {u: self.unit_map(n, u, direction).theta_from_ts(
            tl_g, ts_g, errors=errors, extrapolate=extrapolate) for u in unit_names(n)}

    def solve(self, n_units: int, given: dict | None = None, **kwargs):
        """Control modes (Section 3.3): two of thetas / T_l / T_s given, the rest solved.

        See :func:`bendmap.modes.solve`.
        """
        from bendmap.modes import solve

        return solve(self, n_units, given, **kwargs)


def map_from_sweeps(sweeps: Sweeps, settings: FitSettings | None = None, *,
                    onset_settings: OnsetSettings | None = None,
                    directions: tuple[str, ...] | None = None) -> StaticsMap:
    """Build the statics map of every (n_units, unit, direction) in a sweep table.

    Parameters
    ----------
    sweeps : Sweeps
    settings : FitSettings, optional
    onset_settings : OnsetSettings, optional
    directions : tuple of str, optional
        Branches to build (default: every direction present).

    Raises
    ------
    DataError
        Naming the group, when a sweep has no onset, a branch too few samples, or a unit fewer
        than two T_l levels.
    """
    st = settings or FitSettings()
    ost = onset_settings or OnsetSettings()
    groups = sorted({(k.n_units, k.unit, k.direction) for k in sweeps.keys()},
                    key=lambda g: (g[0], unit_names(g[0]).index(g[1]), g[2]))
    if directions is not None:
        groups = [g for g in groups if g[2] in tuple(check_direction(d) for d in directions)]
    maps = []
    for n, unit, direction in groups:
        rows = {k: [] for k in ("tl", "ts_on", "th_on", "th_max", "rest", "curve")}
        for tl in sweeps.levels(n, direction):
            tl = float(tl)
            found = onsets_of_level(sweeps, n, unit, direction, tl, ost)
            if not found:
                continue
            th_all, ts_all, tmax = [], [], []
            for idx, o in found:
                th = sweeps.theta_deg[idx]
                sl, top = branch_from_sweep(th, o.index, st.stop_tol_deg)
                th_all.append(th[sl])
                ts_all.append(sweeps.ts_g[idx][sl])
                tmax.append(top)
            on = [o for _, o in found]
            th_on = float(np.median([o.theta_after_deg for o in on]))
            th_max = float(np.median(tmax))
            try:
                fit = fit_curve(np.concatenate(th_all), np.concatenate(ts_all), st,
                                theta_range_deg=(th_on, th_max))
            except DataError as exc:
                raise DataError(f"{sweeps.source}: n_units={n}, unit={unit}, direction="
                                f"{direction}, T_l={tl:g} g: {exc}") from None
            fit = _with_key(fit, n, unit, direction, tl)
            rows["tl"].append(tl)
            rows["ts_on"].append(float(np.median([o.ts_onset_g for o in on])))
            rows["th_on"].append(th_on)
            rows["th_max"].append(th_max)
            rows["rest"].append(0.0 if direction == "bend" else float(
                np.median([o.baseline_deg for o in on])))
            rows["curve"].append(fit)
        try:
            maps.append(UnitMap(n, unit, direction, rows["tl"], rows["ts_on"], rows["th_on"],
                                rows["th_max"], rows["rest"], tuple(rows["curve"])))
        except DataError as exc:
            raise DataError(f"{sweeps.source}: {exc}") from None
    if not maps:
        raise DataError(f"{sweeps.source}: no sweeps to build a map from")
    return StaticsMap(tuple(maps), st, ost, source_sha256=sweeps_sha256(sweeps),
                      source=sweeps.source)


def _with_key(fit: CurveFit, n: int, unit: str, direction: str, tl: float) -> CurveFit:
    from dataclasses import replace

    return replace(fit, n_units=n, unit=unit, direction=direction, tl_g=tl)
