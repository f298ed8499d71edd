"""Bending and releasing branches, the dead band between them, and a hysteresis forward model.

Section 2.3.2 of the paper: when ``T_s`` is released from the maximum angle, the joint first
sticks (the static friction moment ``M_f`` of Eq. 2 reverses sign without motion), then follows
a releasing branch that is near linear. So for one angle there are two tensions: ``T_s`` on the
bending branch (reached with ``T_s`` rising) and on the releasing branch (``T_s`` falling), and
between them a *dead band* of tensions where the joint holds its angle.

:func:`hysteresis_map_from_sweeps` fits both branches of every (n_units, unit) from bend and
release sweeps, each as a :class:`~bendmap.hysteresis.surface.SurfaceFit` over all T_l levels, with the
calibrated angle range of each branch per level (interpolated linearly over T_l by
:func:`bendmap.statics.levels.interp_levels`: outside the levels it raises unless told to
extrapolate). The names are those of :class:`bendmap.statics.unitmap.UnitMap` (``levels_g``,
``theta_onset_deg``, ``theta_max_deg``, ``theta_range_deg``), prefixed by the branch. The forward
model :meth:`UnitBranches.theta_after` is the classical play operator built on the branches::

    theta_new = min(max(theta_old, theta_bend(T_s)), theta_release(T_s))

which holds the angle inside the dead band, follows the bending branch when ``T_s`` rises past
it and the releasing branch when it falls past it. Conventions: ``docs/conventions.md``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Protocol

import numpy as np

from bendmap.errors import DataError, InfeasibleError
from bendmap.hysteresis._halving import HALVINGS
from bendmap.hysteresis.points import BranchPoints, points_for
from bendmap.hysteresis.surface import SurfaceFit, surface_from_points
from bendmap.naming import check_direction, check_n_units, check_unit, unit_names
from bendmap.statics.levels import blend_levels, check_levels, interp_levels
from bendmap.sweeps.branches import BranchSettings
from bendmap.sweeps.table import Sweeps

__all__ = ["BranchModel", "UnitBranches", "HysteresisMap", "hysteresis_map_from_sweeps",
           "RANGE_FIELDS"]

#: The per-level angle ranges of a :class:`UnitBranches` [deg], one value per T_l level.
RANGE_FIELDS = ("bend_theta_onset_deg", "bend_theta_max_deg", "release_theta_onset_deg",
                "release_theta_max_deg")
#: Their keys in hysteresis-map files written before the rename (still read).
_OLD_RANGE_KEYS = dict(zip(RANGE_FIELDS, ("bend_lo_deg", "bend_hi_deg", "release_lo_deg",
                                          "release_hi_deg"), strict=True))

class BranchModel(Protocol):
    """``T_s(theta, T_l)`` on one branch: a :class:`~bendmap.hysteresis.surface.SurfaceFit`, or the
    paper's per-level curves (:class:`bendmap.hysteresis.selection.LevelsBranch`)."""

    @property
    def cv_rms_g(self) -> float:
        ...

    def ts_g(self, theta_deg: Any, tl_g: Any) -> np.ndarray:
        ...

    def theta_from_ts(self, tl_g: Any, ts_g: Any, lo_deg: Any, hi_deg: Any, *,
                      halvings: int = HALVINGS) -> np.ndarray:
        ...

    def to_dict(self) -> dict[str, Any]:
        ...


@dataclass(frozen=True)
class UnitBranches:
    """Both branches of one unit of an n-unit robot.

    Attributes
    ----------
    n_units : int
    unit : str
    bend, release : BranchModel
        ``T_s(theta, T_l)`` on each branch [gf] (a SurfaceFit unless
        :func:`bendmap.hysteresis.selection.select_branch_models` chose the per-level curves).
    levels_g : ndarray, shape (k,)
        The calibrated T_l levels [gf], ascending.
    bend_theta_onset_deg, bend_theta_max_deg : ndarray, shape (k,)
        Calibrated angle range of the bending branch per level [deg] (from the angle after
        the onset jump up to the largest angle before the stop).
    release_theta_onset_deg, release_theta_max_deg : ndarray, shape (k,)
        Calibrated angle range of the releasing branch per level [deg]
        (``release_theta_onset_deg`` is the angle left when T_s is back at T_l).
    """

    n_units: int
    unit: str
    bend: BranchModel
    release: BranchModel
    levels_g: np.ndarray
    bend_theta_onset_deg: np.ndarray
    bend_theta_max_deg: np.ndarray
    release_theta_onset_deg: np.ndarray
    release_theta_max_deg: np.ndarray

    def __post_init__(self) -> None:
        for name in ("levels_g", *RANGE_FIELDS):
            a = np.array(getattr(self, name), dtype=float)
            if a.shape != np.shape(self.levels_g):
                raise DataError(f"UnitBranches.{name}: shape {a.shape} does not match levels")
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def theta_range_deg(self, tl_g: np.ndarray | float, direction: str, *,
                        extrapolate: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """Calibrated ``(lo, hi)`` angle of a branch at ``tl_g`` [deg] (linear over T_l).

        Outside the calibrated levels raises :class:`~bendmap.errors.InfeasibleError`
        (``reason="tl_range"``) unless ``extrapolate``
        (:func:`bendmap.statics.levels.interp_levels`).
        """
        bend = check_direction(direction) == "bend"
        if isinstance(tl_g, float | int) and not isinstance(tl_g, bool):
            got = self._range_scalar(float(tl_g), bend, extrapolate)
            if got is not None:
                return got
        if bend:
            lo, hi = self.bend_theta_onset_deg, self.bend_theta_max_deg
        else:
            lo, hi = self.release_theta_onset_deg, self.release_theta_max_deg
        where = f"n_units={self.n_units}, unit={self.unit}, direction={direction}"
        return (interp_levels(tl_g, self.levels_g, lo, extrapolate=extrapolate, where=where),
                interp_levels(tl_g, self.levels_g, hi, extrapolate=True))

    @cached_property
    def _range_lists(self) -> tuple[list[float], list[float], dict[bool, tuple[list[float], ...]]]:
        """The levels, ``1 / diff(levels)`` and the ranges as Python floats (scalar path)."""
        lv = check_levels(self.levels_g)  # the array path's DataError on bad levels
        return (lv.tolist(), (1.0 / np.diff(lv)).tolist(),
                {True: (self.bend_theta_onset_deg.tolist(), self.bend_theta_max_deg.tolist()),
                 False: (self.release_theta_onset_deg.tolist(),
                         self.release_theta_max_deg.tolist())})

    def _range_scalar(self, tl: float, bend: bool, extrapolate: bool
                      ) -> tuple[np.ndarray, np.ndarray] | None:
        """:meth:`theta_range_deg` of one T_l with the float operations of
        :func:`~bendmap.statics.levels.interp_levels` (same bits); None when it must raise."""
        lv, inv, ranges = self._range_lists
        if not extrapolate and (tl < lv[0] or tl > lv[-1]):
            return None  # the array path raises its error
        j = 0
        for t in lv[1:-1]:
            j += tl >= t
        w = (tl - lv[j]) * inv[j]
        lo, hi = ranges[bend]
        return (np.array(blend_levels(j, w, lo)), np.array(blend_levels(j, w, hi)))

    def _surface(self, direction: str) -> BranchModel:
        return self.bend if check_direction(direction) == "bend" else self.release

    def check_tl(self, tl_g: float) -> float:
        """Raise InfeasibleError unless ``tl_g`` lies within the calibrated levels."""
        lo, hi = float(self.levels_g[0]), float(self.levels_g[-1])
        if not lo <= tl_g <= hi:
            raise InfeasibleError(
                f"T_l = {tl_g:g} gf is outside the calibrated levels {lo:g}..{hi:g} gf "
                f"(n_units={self.n_units}, unit={self.unit})", reason="tl_range",
                closest={"tl_g": min(max(tl_g, lo), hi)})
        return float(tl_g)

    def ts_from_theta(self, theta_deg: float, tl_g: float, direction: str = "bend", *,
                      extrapolate: bool = False) -> float:
        """T_s [gf] that reaches ``theta_deg`` on the given branch at ``tl_g``.

        Raises InfeasibleError outside the branch's calibrated range unless ``extrapolate``.
        """
        if not extrapolate:
            self.check_tl(tl_g)
            lo, hi = (float(v) for v in self.theta_range_deg(tl_g, direction))
            if not lo <= theta_deg <= hi:
                reason = "below_range" if theta_deg < lo else "above_max"
                raise InfeasibleError(
                    f"theta = {theta_deg:g} deg is outside the calibrated {direction} range "
                    f"{lo:.2f}..{hi:.2f} deg at T_l = {tl_g:g} gf (n_units={self.n_units}, "
                    f"unit={self.unit})", reason=reason,
                    closest={"theta_deg": min(max(theta_deg, lo), hi)})
        return float(self._surface(direction).ts_g(theta_deg, tl_g))

    def theta_on_branch(self, tl_g: np.ndarray | float, ts_g: np.ndarray | float,
                        direction: str, *, halvings: int = HALVINGS) -> np.ndarray:
        """Angle on a branch at ``(tl_g, ts_g)`` [deg], saturating at the branch's range.

        Below the bending branch's first calibrated T_s the unit has not broken away: 0.
        T_l outside the calibrated levels raises (:meth:`theta_range_deg`). ``halvings``:
        of the surface's bisection (:meth:`~bendmap.hysteresis.surface.SurfaceFit.theta_from_ts`).
        """
        lo, hi = self.theta_range_deg(tl_g, direction)
        surf = self._surface(direction)
        th = surf.theta_from_ts(tl_g, ts_g, lo, hi, halvings=halvings)
        if check_direction(direction) == "bend":
            th = np.where(np.asarray(ts_g) < surf.ts_g(lo, tl_g), 0.0, th)
        return th

    def dead_band_g(self, theta_deg: np.ndarray | float,
                    tl_g: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """``(ts_release, ts_bend)`` [gf]: the tensions between which the joint holds."""
        return self.release.ts_g(theta_deg, tl_g), self.bend.ts_g(theta_deg, tl_g)

    def theta_after(self, theta_deg: np.ndarray | float, tl_g: np.ndarray | float,
                    ts_g: np.ndarray | float) -> np.ndarray:
        """Angle after moving T_s slowly to ``ts_g`` from a state at ``theta_deg`` [deg]."""
        up = self.theta_on_branch(tl_g, ts_g, "bend")
        down = self.theta_on_branch(tl_g, ts_g, "release")
        return np.minimum(np.maximum(np.asarray(theta_deg, float), up),
                          np.maximum(down, up))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {"n_units": self.n_units, "unit": self.unit, "bend": self.bend.to_dict(),
                "release": self.release.to_dict(), "levels_g": self.levels_g.tolist(),
                **{k: getattr(self, k).tolist() for k in RANGE_FIELDS}}

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> UnitBranches:
        """Rebuild from :meth:`to_dict` output (the ranges' old keys, ``bend_lo_deg`` ...
        ``release_hi_deg``, are read too)."""
        try:
            n = check_n_units(d["n_units"])
            ranges = {k: np.asarray(d[k] if k in d else d[_OLD_RANGE_KEYS[k]], dtype=float)
                      for k in RANGE_FIELDS}
            return cls(n_units=n, unit=check_unit(n, d["unit"]),
                       bend=SurfaceFit.from_dict(d["bend"]),
                       release=SurfaceFit.from_dict(d["release"]),
                       levels_g=np.asarray(d["levels_g"], dtype=float), **ranges)
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, DataError):
                raise
            raise DataError(f"hysteresis map: malformed unit record ({exc!r})") from None


@dataclass(frozen=True)
class HysteresisMap:
    """Direction-aware statics: :class:`UnitBranches` per (n_units, unit)."""

    units: Mapping[tuple[int, str], UnitBranches]
    settings: BranchSettings = field(default_factory=BranchSettings)

    def branches(self, n_units: int, unit: str) -> UnitBranches:
        """The branches of one unit (DataError naming what exists when absent)."""
        key = (check_n_units(n_units), unit)
        if key not in self.units:
            have = ", ".join(f"{n}:{u}" for n, u in sorted(self.units))
            raise DataError(f"hysteresis map has no unit {unit!r} for n_units={n_units}; "
                            f"present: {have or 'none'}")
        return self.units[key]

    def sizes(self) -> tuple[int, ...]:
        """Robot sizes present, ascending."""
        return tuple(sorted({n for n, _ in self.units}))

    def __repr__(self) -> str:
        return f"HysteresisMap(sizes={self.sizes()}, units={len(self.units)})"


def _fit_unit(sweeps: Sweeps, n: int, unit: str, points: BranchPoints) -> UnitBranches:
    fits: dict[str, SurfaceFit] = {}
    ranges: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    levels = sweeps.levels(n, "bend")
    for direction in ("bend", "release"):
        th, tl, ts = points(n, unit, direction)
        lv = np.unique(tl)
        if not np.array_equal(levels, lv):
            raise DataError(f"{sweeps.source}: n_units={n}: bend levels {levels.tolist()} and "
                            f"release levels {lv.tolist()} differ")
        fits[direction] = surface_from_points(th, tl, ts, orders=points.settings.orders)
        ranges[direction] = (np.asarray([th[tl == v].min() for v in lv]),
                             np.asarray([th[tl == v].max() for v in lv]))
    return UnitBranches(n_units=n, unit=unit, bend=fits["bend"], release=fits["release"],
                        levels_g=levels, bend_theta_onset_deg=ranges["bend"][0],
                        bend_theta_max_deg=ranges["bend"][1],
                        release_theta_onset_deg=ranges["release"][0],
                        release_theta_max_deg=ranges["release"][1])


def hysteresis_map_from_sweeps(sweeps: Sweeps, settings: BranchSettings | None = None, *,
                               points: BranchPoints | None = None) -> HysteresisMap:
    """Fit bending and releasing branches of every unit present in ``sweeps``.

    Every size present needs both ``bend`` and ``release`` sweeps at the same T_l levels
    (at least two); DataError names what is missing. ``points``: the branch samples of
    ``sweeps`` already cut (:class:`~bendmap.hysteresis.points.BranchPoints`, shared with
    :func:`~bendmap.hysteresis.selection.select_branch_models`).
    """
    settings = settings or BranchSettings()
    pts = points_for(points, sweeps, settings)
    units: dict[tuple[int, str], UnitBranches] = {}
    for n in sweeps.sizes():
        for direction in ("bend", "release"):
            if not sweeps.mask(n_units=n, direction=direction).any():
                raise DataError(f"{sweeps.source}: n_units={n} has no {direction} sweeps; "
                                "the hysteresis map needs both bend and release sweeps")
        for unit in unit_names(n):
            units[(n, unit)] = _fit_unit(sweeps, n, unit, pts)
    return HysteresisMap(units=units, settings=settings)
