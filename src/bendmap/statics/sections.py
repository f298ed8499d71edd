"""Composed data-driven statics of a multi-section robot (``docs/multisection.md``).

Each section keeps the paper's map, built from its own sweeps (:func:`map_from_sweeps` of its
``experiment = section`` rows). The sections are composed through the loads (Eq. 2): a joint of
section ``j`` carries the moment ``M = sum_i a_i (T_s,i - T_l,i)`` and the normal force
``N = sum_i (T_s,i + T_l,i)`` of its own pair and of every pair distal to it (``i <= j``). A pair
at the arm ``a_j`` with the same ``(M, N)`` is ``T_s,eq = (N + M / a_j) / 2``,
``T_l,eq = (N - M / a_j) / 2``; the joint's angle is its unit map at that pair (the larger of
the two decides the side, by the unit's symmetry). Tensions reach a joint through the capstan
law ``T exp(-h mu W)`` (``h`` = +1 for a tendon hauled in, -1 paid out, as it moves on the
ramp from ``T_s = T_l``: :func:`~bendmap.statics.section_chain.ramp_directions`), every
pair crossing a section taken at the section's entry (``W`` the wrap [rad] of the joints
between the entry and the base): the losses inside the section are already in its map, which
was calibrated with its own pair given at the entry, the larger tendon hauled in. Inside the
section a pair whose direction differs from that pattern (an S-bend: a proximal section's
bend hauls in a distal section's smaller tendon) is scaled to its own direction by
``exp(-mu (h - c) w)`` (``c`` the side of the section's pair, ``w`` the wrap inside the
section proximal of the joint; :mod:`~bendmap.statics.section_pass`). ``mu`` is the one
parameter fitted from the coupling sweeps (:func:`sections_map_from_sweeps`). A unit past its
observed onset T_s but below its fitted curve's start has slipped onto its first stair
(:func:`~bendmap.statics.section_pass.first_stair`, the onset rule).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from bendmap.errors import DataError, InfeasibleError
from bendmap.naming import section_unit_names, unit_names
from bendmap.statics.map import StaticsMap, map_from_sweeps
from bendmap.statics.section_chain import SectionChain, theta_from_chain
from bendmap.statics.section_chain_scalar import start_ts_scalar
from bendmap.statics.section_newton import newton_scalar, ts_from_bends_batched
from bendmap.statics.section_search import best_seen, isolated_starts, search_ts
from bendmap.sweeps.sections import coupling_samples, section_sweeps, units_per_section_of
from bendmap.sweeps.table import Sweeps

__all__ = ["SectionsMap", "SectionsForward", "sections_map_from_sweeps"]

_MU_RANGE = (0.0, 0.6)


@dataclass(frozen=True)
class SectionsForward:
    """Angles of every unit ``theta_deg`` (..., J) and bends ``section_bend_deg`` (..., S)."""

    theta_deg: np.ndarray
    section_bend_deg: np.ndarray


@dataclass(frozen=True, eq=False)
class SectionsMap:
    """Per-section statics maps composed with the tension propagation.

    Attributes
    ----------
    section_maps : tuple of StaticsMap
        Each section's map (``n_units`` = its units), distal first.
    arm_mm : tuple of float
        In-plane tendon arm of each section's pair [mm].
    mu : float
        Fitted capstan coefficient [-] (0: no propagation losses).
    fit_rms_deg : float
        RMS angle residual of the coupling fit [deg] (NaN when not fitted).
    calibration_wrap : bool
        Take every joint's pair at its section's calibration wrap
        (:mod:`bendmap.statics.section_wrap`; forward only, the inverse refuses it). Off: the
        in-section wrap is taken as the calibration's, as before.
    """

    section_maps: tuple[StaticsMap, ...]
    arm_mm: tuple[float, ...]
    mu: float = 0.0
    fit_rms_deg: float = float("nan")
    calibration_wrap: bool = False
    chain: SectionChain = field(init=False, repr=False)

    def __repr__(self) -> str:
        units = tuple(max(m.sizes()) for m in self.section_maps)
        wrap = ", calibration_wrap=True" if self.calibration_wrap else ""
        return (f"SectionsMap(sections={len(self.section_maps)}, units_per_section={units}, "
                f"arm_mm={self.arm_mm}, mu={self.mu:.4g}{wrap})")

    def __post_init__(self) -> None:
        if len(self.section_maps) != len(self.arm_mm) or not self.section_maps:
            raise DataError("SectionsMap: one map and one arm per section are needed")
        if not _MU_RANGE[0] <= self.mu <= _MU_RANGE[1]:
            raise DataError(f"SectionsMap: mu={self.mu!r} is outside {_MU_RANGE[0]}..{_MU_RANGE[1]}")
        units = []
        for j, m in enumerate(self.section_maps):
            if len(m.sizes()) != 1:
                raise DataError(f"SectionsMap: section s{j + 1} map must hold one robot size")
            k = m.sizes()[0]
            units.append([m.unit_map(k, u, "bend") for u in unit_names(k)])
        object.__setattr__(self, "_units", tuple(tuple(u) for u in units))
        object.__setattr__(self, "chain", SectionChain(self._units, tuple(  # type: ignore[attr-defined]
            float(a) for a in self.arm_mm), float(self.mu), bool(self.calibration_wrap)))

    @property
    def n_sections(self) -> int:
        return len(self.section_maps)

    @property
    def units_per_section(self) -> tuple[int, ...]:
        return tuple(len(u) for u in self._units)  # type: ignore[attr-defined]

    @property
    def unit_names(self) -> tuple[str, ...]:
        return section_unit_names(self.units_per_section)

    def _check(self, values: ArrayLike, name: str) -> np.ndarray:
        v = np.atleast_1d(np.asarray(values, float))
        if v.shape[-1] not in (1, self.n_sections):
            n = v.shape[-1]
            raise DataError(f"{name}: {n} values given for a map of {self.n_sections} sections "
                            "(give one per section, distal first, or one for all)")
        return np.broadcast_to(v, v.shape[:-1] + (self.n_sections,))

    def forward(self, tl_g: ArrayLike, ts_g: ArrayLike, *, errors: str = "raise"
                ) -> SectionsForward:
        """Every unit's angle at the tensions ``tl_g``, ``ts_g`` (..., S) [gf].

        Raises :class:`InfeasibleError` (``tl_range``) where a joint's equivalent pair falls
        outside its section's calibrated levels, unless ``errors="nan"``. A section's T_s above
        what its sweeps reached (:meth:`ts_calibrated_max_g`) is not refused: the angles there
        rest on the units' saturation, not on measurements (``bendmap forward`` warns).
        """
        tl, ts = np.broadcast_arrays(self._check(tl_g, "tl_g"), self._check(ts_g, "ts_g"))
        shape = tl.shape[:-1]
        tl, ts = tl.reshape(-1, self.n_sections), ts.reshape(-1, self.n_sections)
        if (tl < 0).any() or (ts < 0).any():
            raise DataError(f"tensions must be >= 0 g, got tl_g={tl.min():g}, ts_g={ts.min():g}")
        theta = theta_from_chain(self.chain, tl, ts)
        if errors == "raise" and np.isnan(theta).any():
            q, m = np.argwhere(np.isnan(theta))[0]
            raise InfeasibleError(
                f"tensions tl_g={tl[q].tolist()}, ts_g={ts[q].tolist()} load unit "
                f"{self.unit_names[m]} outside its section's calibrated T_l levels", reason="tl_range")
        bends = np.add.reduceat(theta, np.asarray(self.chain.starts), axis=1)
        return SectionsForward(theta.reshape(shape + theta.shape[-1:]),
                               bends.reshape(shape + (self.n_sections,)))

    def ts_calibrated_max_g(self, tl_g: ArrayLike) -> np.ndarray:
        """The largest T_s [gf] (S,) each section's own sweeps reached at its ``tl_g`` (S, or
        one for all) [gf] (:meth:`StaticsMap.ts_calibrated_max_g`); NaN outside its levels.
        Those sweeps give the pair at the section's entry; the composition's capstan losses
        change what its joints see, so this bounds the sweeps' coverage, not each joint's."""
        tl = self._check(tl_g, "tl_g").astype(float)
        if tl.ndim != 1:
            raise DataError("ts_calibrated_max_g takes one T_l per section (S,)")
        out = []
        for m, k, t in zip(self.section_maps, self.units_per_section, tl.tolist(), strict=True):
            try:
                out.append(m.ts_calibrated_max_g(t, n_units=k) if math.isfinite(t) else math.nan)
            except InfeasibleError:
                out.append(math.nan)
        return np.asarray(out, float)

    def ts_from_section_bend(self, section_bend_deg: ArrayLike, tl_g: ArrayLike, *,
                             tol_deg: float = 1e-5, ts_start_g: ArrayLike | None = None
                             ) -> np.ndarray:
        """T_s of every section [gf] that bends the sections to ``section_bend_deg`` (S,) [deg]
        at ``tl_g`` (S, or one for all) [gf], solved together.

        Newton's method on the exact Jacobian (:func:`forward_jacobian_scalar`) with a
        backtracking line search, from ``ts_start_g`` (S,) [gf] when given (e.g. the previous
        step of a path) or else from each section's isolated solution. Raises
        :class:`InfeasibleError` where no such T_s exists on the calibrated branches
        (``closest``: ``ts_g``, the best T_s Newton or the searches stood at, by Newton's
        objective, the sum of squared section-bend residuals; ``tl_g``).
        """
        target = self._check(section_bend_deg, "section_bend_deg").astype(float)
        tl = self._check(tl_g, "tl_g").astype(float)
        if target.ndim != 1 or tl.ndim != 1:
            raise DataError("ts_from_section_bend takes one query: (S,) bends and T_l")
        if not (np.isfinite(target).all() and np.isfinite(tl).all() and (tl >= 0).all()):
            raise DataError(f"section bends {target.tolist()} deg and tl_g={tl.tolist()} g "
                            "must be finite (T_l >= 0)")
        if ts_start_g is None:
            ts0 = [start_ts_scalar(self.chain, j, float(target[j]), float(tl[j]))
                   for j in range(self.n_sections)]
        else:
            ts0 = self._check(ts_start_g, "ts_start_g").astype(float).tolist()
        ts, bends = newton_scalar(self.chain, target.tolist(), tl.tolist(), ts0, tol_deg)
        if bends is not None:
            return np.asarray(ts)
        seen = [np.asarray(ts, float)]  # Newton's last iterate: its best (its norm never rises)
        for start in (np.asarray(ts0, float), isolated_starts(self, target, tl)):
            found = search_ts(self, target, tl, start, tol_deg, seen)
            if found is not None:
                return found
        best = best_seen(self, target, tl, seen)
        raise InfeasibleError(f"section bends {target.tolist()} deg at tl_g={tl.tolist()} g: no "
                              "T_s of the sections reaches them on the calibrated branches",
                              reason="infeasible", closest={"ts_g": best, "tl_g": tl.tolist()})

    def ts_from_section_bends(self, section_bend_deg: ArrayLike, tl_g: ArrayLike, *,
                              tol_deg: float = 1e-5, errors: str = "raise") -> np.ndarray:
        """:meth:`ts_from_section_bend` of many queries at once: bends (Q, S) [deg], ``tl_g``
        (Q, S), (S,) or one for all [gf] -> T_s (Q, S) [gf].

        One batched Newton for all queries (:func:`ts_from_bends_batched`); the few it leaves
        take the one-query path. Infeasible queries raise, or give NaN rows with
        ``errors="nan"``.
        """
        if errors not in ("raise", "nan"):
            raise DataError(f"errors must be 'raise' or 'nan', got {errors!r}")
        target = np.atleast_2d(self._check(section_bend_deg, "section_bend_deg")).astype(float)
        tl = np.array(np.broadcast_to(self._check(tl_g, "tl_g"), target.shape), float)
        if target.ndim != 2 or not (np.isfinite(target).all() and np.isfinite(tl).all()
                                    and (tl >= 0).all()):
            raise DataError("ts_from_section_bends takes (Q, S) finite bends and T_l >= 0")
        ts0 = np.array([[start_ts_scalar(self.chain, j, float(b[j]), float(t[j]))
                         for j in range(self.n_sections)] for b, t in zip(target, tl, strict=True)])
        ts, ok = ts_from_bends_batched(self.chain, target, tl, ts0.reshape(target.shape),
                                       tol_deg, min_batch=max(4, len(target) // 50))
        for q in np.flatnonzero(~ok):
            try:
                ts[q] = self.ts_from_section_bend(target[q], tl[q], tol_deg=tol_deg,
                                                  ts_start_g=ts[q])
            except InfeasibleError:
                if errors == "raise":
                    raise
                ts[q] = np.nan
        return ts


def sections_map_from_sweeps(sweeps: Sweeps, arm_mm: tuple[float, ...], *,
                             fit_mu: bool = True) -> SectionsMap:
    """Build each section's map from its own sweeps and fit ``mu`` to the coupling sweeps."""
    k = units_per_section_of(sweeps)
    if len(arm_mm) != len(k):
        raise DataError(f"{sweeps.source}: {len(k)} sections in the sweeps, {len(arm_mm)} arms given")
    maps = tuple(map_from_sweeps(section_sweeps(sweeps, j), directions=("bend",))
                 for j in range(len(k)))
    base = SectionsMap(maps, tuple(float(a) for a in arm_mm))
    if not fit_mu or len(k) == 1:
        return base
    c = coupling_samples(sweeps)
    bend = c.direction == "bend"
    tl, ts, th = c.tl_g[bend], c.ts_g[bend], c.theta_deg[bend]

    def loss(mu: float) -> float:
        pred = SectionsMap(maps, base.arm_mm, mu).forward(tl, ts, errors="nan").theta_deg
        ok = np.isfinite(pred)
        return float(np.mean((pred[ok] - th[ok]) ** 2)) if ok.any() else np.inf

    res = minimize_scalar(loss, bounds=_MU_RANGE, method="bounded", options={"xatol": 1e-3})
    return SectionsMap(maps, base.arm_mm, float(res.x), float(np.sqrt(res.fun)))
