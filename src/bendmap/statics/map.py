"""The experimental statics map of a sweep table: every robot size, unit and branch.

:func:`map_from_sweeps` builds a :class:`StaticsMap` from a sweep table (``docs/statics.md``):
per (n_units, unit, direction) and T_l level, the bending onset (:mod:`bendmap.sweeps.onset`), the
largest angle reached and a fitted curve T_s(theta) (:mod:`bendmap.statics.fitting`,
:mod:`bendmap.statics.curve`), gathered in a
:class:`~bendmap.statics.unitmap.UnitMap`. The map answers the inverse ``ts_from_theta``, the forward
``theta_from_ts`` for every unit of a chain, the feasibility codes (:data:`REASONS`) and the
control modes (:meth:`StaticsMap.solve`, :mod:`bendmap.statics.modes`). Save and load it with
:mod:`bendmap.statics.io`.
"""

from __future__ import annotations

import hashlib
import logging
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from bendmap.errors import DataError
from bendmap.naming import check_direction, check_n_units, check_unit, unit_names
from bendmap.statics.curve import CurveFit
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.fitting import fit_curve
from bendmap.statics.modes import Solution, solve
from bendmap.statics.unitmap import LEVEL_FIELDS, REASONS, UnitMap
from bendmap.sweeps.onset import OnsetSettings, branch_from_sweep, onsets_of_level
from bendmap.sweeps.table import Sweeps

__all__ = ["REASONS", "UnitMap", "StaticsMap", "map_from_sweeps", "sweeps_sha256",
           "release_settings"]

log = logging.getLogger(__name__)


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
    _index: dict[tuple[int, str, str], UnitMap] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "unit_maps", tuple(self.unit_maps))
        index: dict[tuple[int, str, str], UnitMap] = {}
        for um in self.unit_maps:
            key = (um.n_units, um.unit, um.direction)
            if key in index:
                raise DataError(f"duplicate unit map for {um.label}")
            index[key] = um
        object.__setattr__(self, "_index", index)
        if not self.bendmap_version:
            from bendmap import __version__
            object.__setattr__(self, "bendmap_version", __version__)

    def __repr__(self) -> str:
        dirs = ", ".join(sorted({um.direction for um in self.unit_maps}))
        return (f"StaticsMap(sizes={self.sizes()}, unit_maps={len(self.unit_maps)} ({dirs}), "
                f"source={self.source!r}, bendmap_version={self.bendmap_version!r})")

    def sizes(self) -> tuple[int, ...]:
        """Robot sizes in the map, ascending."""
        return tuple(sorted({um.n_units for um in self.unit_maps}))

    def directions(self, n_units: int) -> tuple[str, ...]:
        """Branches present for every unit of an ``n_units`` robot (``bend`` first)."""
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

    def ts_from_theta(self, theta_deg: ArrayLike, tl_g: ArrayLike, *, n_units: int, unit: str,
                      direction: str = "bend", errors: str = "raise",
                      extrapolate: bool = False) -> Any:
        """T_s [gf] that bends ``unit`` to ``theta_deg`` [deg] at ``tl_g`` [gf].

        Vectorised over broadcasting arrays (float for scalar input). Scalars raise
        :class:`~bendmap.errors.InfeasibleError` on infeasible input; arrays raise too unless
        ``errors="nan"`` (NaN there; see :meth:`feasibility` for the reason codes).
        ``extrapolate=True`` skips the feasibility checks (explicit opt-in).
        """
        um = self._index.get((n_units, unit, direction)) or self.unit_map(n_units, unit,
                                                                          direction)
        return um.ts_from_theta(theta_deg, tl_g, errors=errors, extrapolate=extrapolate)

    def feasibility(self, theta_deg: ArrayLike, tl_g: ArrayLike, *, n_units: int, unit: str,
                    direction: str = "bend") -> np.ndarray:
        """Reason codes (int8, :data:`REASONS`) of inverse queries, shape of the inputs."""
        return self.unit_map(n_units, unit, direction).feasibility(theta_deg, tl_g)

    def theta_from_ts(self, tl_g: ArrayLike, ts_g: ArrayLike, *, n_units: int,
                      direction: str = "bend", errors: str = "raise",
                      extrapolate: bool = False) -> dict[str, Any]:
        """Angles [deg] of every unit of the chain at tensions (``tl_g``, ``ts_g``) [gf].

        Returns ``{unit name: theta_deg}`` (distal first; float for scalar input, else an array
        of the broadcast shape). Below a unit's onset it stays at rest (0 deg on the bending
        branch); beyond its stop it saturates at theta_max. T_l outside the calibrated levels
        raises (or gives NaN with ``errors="nan"``) unless ``extrapolate=True``.
        When the units share their T_l levels (as calibrated sweeps do), array queries are
        checked and located among the levels once for the whole chain; the angles are the
        same, bit for bit, as each unit's own :meth:`UnitMap.theta_from_ts`.
        """
        n = check_n_units(n_units)
        maps = [self.unit_map(n, u, direction) for u in unit_names(n)]
        if (np.ndim(tl_g) == 0 and np.ndim(ts_g) == 0) or errors not in ("raise", "nan") \
                or not all(np.array_equal(m.levels_g, maps[0].levels_g) for m in maps):
            return {m.unit: m.theta_from_ts(tl_g, ts_g, errors=errors, extrapolate=extrapolate)
                    for m in maps}
        # shared T_l levels: check the queries and find their level intervals once
        shape, tl_c, ts_c, bad = maps[0].forward_queries(tl_g, ts_g, errors=errors,
                                                          extrapolate=extrapolate)
        intervals = maps[0].forward_intervals(tl_c)
        return {m.unit: m.forward_solve(tl_c, ts_c, bad, intervals).reshape(shape)
                for m in maps}

    def ts_calibrated_max_g(self, tl_g: float, *, n_units: int, direction: str = "bend"
                            ) -> float:
        """The largest T_s [gf] the calibration reached at ``tl_g`` [gf]: the largest of the
        T_s at which each unit of the ``n_units`` chain reaches its largest calibrated angle.

        Above it :meth:`theta_from_ts` holds the angles at the largest calibrated ones (a
        saturated extrapolation, not a measurement; ``bendmap forward`` warns). Raises
        :class:`~bendmap.errors.InfeasibleError` (``tl_range``) outside the levels.
        """
        out = 0.0
        for u in unit_names(check_n_units(n_units)):
            um = self.unit_map(n_units, u, direction)
            hi = um.theta_range_deg(tl_g)[1]
            out = max(out, float(um.ts_from_theta(hi, tl_g, extrapolate=True)))
        return out

    def solve(self, n_units: int, given: Mapping[str, Any] | None = None,
              **kwargs: Any) -> Solution:
        """Control modes (Section 3.3): two of thetas / T_l / T_s given, the rest solved.

        See :func:`bendmap.statics.modes.solve`.
        """
        return solve(self, n_units, given, **kwargs)


def map_from_sweeps(sweeps: Sweeps, settings: FitSettings | None = None, *,
                    onset_settings: OnsetSettings | None = None,
                    directions: tuple[str, ...] | None = None,
                    stop_deg: float | None = None) -> StaticsMap:
    """Build the statics map of every (n_units, unit, direction) in a sweep table.

    Parameters
    ----------
    sweeps : Sweeps
    settings : FitSettings, optional
    onset_settings : OnsetSettings, optional
    directions : tuple of str, optional
        Branches to build (default: every direction present).
    stop_deg : float, optional
        The joints' mechanical stop [deg] (``bendmap.geometry.UnitGeometry.max_bend_deg`` of
        the robot the sweeps come from). Each level's angle range (``theta_max_deg``, the
        median top of its sweeps) is clipped to it, so measurement noise at the stop cannot
        give the map angles the robot cannot reach. Default: not clipped (the robot unknown).

    Raises
    ------
    DataError
        Naming the group, when a sweep has no onset, a branch too few samples, or a unit fewer
        than two T_l levels. A releasing branch with fewer samples than the highest order
        needs is fitted with the orders its samples allow (:func:`release_settings`, logged
        as a warning); so is a bending branch (at a high T_l an as-built joint may go from its
        onset to the stop in two or three stick-slip jumps: the proximal sections of an
        8-section robot at 5.5 kg).
    """
    st = settings or FitSettings()
    ost = onset_settings or OnsetSettings()
    stop = None if stop_deg is None else float(stop_deg)
    if stop is not None and not (np.isfinite(stop) and stop > 0):
        raise DataError(f"map_from_sweeps: stop_deg must be a positive angle [deg], got "
                        f"{stop_deg!r}")
    groups = sorted({(k.n_units, k.unit, k.direction) for k in sweeps.keys()},
                    key=lambda g: (g[0], unit_names(g[0]).index(g[1]), g[2]))
    if directions is not None:
        groups = [g for g in groups if g[2] in tuple(check_direction(d) for d in directions)]
    maps = []
    for n, unit, direction in groups:
        rows: dict[str, list[float]] = {k: [] for k in LEVEL_FIELDS}
        curves: list[CurveFit] = []
        part = sweeps.take(sweeps.mask(n_units=n, unit=unit, direction=direction))
        for tl in part.levels(n, direction):
            tl = float(tl)
            found = onsets_of_level(part, n, unit, direction, tl, ost)
            if not found:
                continue
            th_all, ts_all, tmax = [], [], []
            for idx, o in found:
                th = part.theta_deg[idx]
                sl, top = branch_from_sweep(th, o.index, st.stop_tol_deg)
                th_all.append(th[sl])
                ts_all.append(part.ts_g[idx][sl])
                tmax.append(top)
            on = [o for _, o in found]
            th_on = float(np.median([o.theta_after_deg for o in on]))
            th_max = float(np.median(tmax)) if stop is None else min(float(np.median(tmax)),
                                                                      stop)
            if direction == "release" and not th_max > th_on:  # held at the stop all the way
                log.warning("%s: n_units=%d, unit=%s, release, T_l=%g g: the joint does not "
                            "move on its releasing branch (range [%.4g, %.4g] deg is empty); "
                            "level left out", sweeps.source, n, unit, tl, th_on, th_max)
                continue
            th_cat, ts_cat = np.concatenate(th_all), np.concatenate(ts_all)
            st_level = release_settings(st, th_cat.size)
            if st_level is not st:
                log.warning("%s: n_units=%d, unit=%s, %s, T_l=%g g: %d samples, fitted "
                            "with orders %s instead of %s", sweeps.source, n, unit, direction, tl,
                            th_cat.size, st_level.orders, st.orders)
            try:
                fit = fit_curve(th_cat, ts_cat, st_level, theta_range_deg=(th_on, th_max))
            except DataError as exc:
                raise DataError(f"{sweeps.source}: n_units={n}, unit={unit}, direction="
                                f"{direction}, T_l={tl:g} g: {exc}") from None
            fit = _with_key(fit, n, unit, direction, tl)
            rows["levels_g"].append(tl)
            rows["ts_onset_g"].append(float(np.median([o.ts_onset_g for o in on])))
            rows["theta_onset_deg"].append(th_on)
            rows["theta_max_deg"].append(th_max)
            rows["theta_rest_deg"].append(0.0 if direction == "bend" else float(
                np.median([o.baseline_deg for o in on])))
            curves.append(fit)
        try:
            maps.append(UnitMap(n, unit, direction, **{k: np.asarray(v) for k, v in rows.items()},
                                curves=tuple(curves)))
        except DataError as exc:
            raise DataError(f"{sweeps.source}: {exc}") from None
    if not maps:
        raise DataError(f"{sweeps.source}: no sweeps to build a map from")
    return StaticsMap(tuple(maps), st, ost, source_sha256=sweeps_sha256(sweeps),
                      source=sweeps.source)


def release_settings(settings: FitSettings, n_samples: int) -> FitSettings:
    """The fit settings for a branch of ``n_samples`` samples (releasing, or bending at a high
    T_l).

    The releasing branch is near linear (the paper's Figures 6-8), and at high T_l an as-built
    joint releases in steps of 2-4 deg, so a branch may have only three or four distinct
    samples; a bending branch at a high T_l goes from its onset to the stop in a few stick-slip
    jumps. Where the highest candidate order needs more (order + 2 samples), the orders the
    samples allow are kept; if none is, the one order ``n_samples - 2`` (down to a line) is
    used. Two samples or fewer: unchanged (``fit_curve`` says why it cannot fit).
    """
    if n_samples >= max(settings.orders) + 2 or n_samples < 3:
        return settings
    allowed = tuple(p for p in settings.orders if p + 2 <= n_samples)
    return replace(settings, orders=allowed or (n_samples - 2,))


def _with_key(fit: CurveFit, n: int, unit: str, direction: str, tl: float) -> CurveFit:
    return replace(fit, n_units=n, unit=unit, direction=direction, tl_g=tl)
