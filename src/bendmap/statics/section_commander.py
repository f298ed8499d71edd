"""A history-aware commander for a multi-section robot: which T_s per section to apply next.

The composed inverse (:meth:`bendmap.statics.sections.SectionsMap.ts_from_section_bend`)
answers from rest: the bending branches only. Once the robot is bent, friction holds every
joint between its bending and its releasing branch (:mod:`bendmap.statics.section_release`),
so a new target below the present bend is reached on the releasing branch at another T_s,
and some targets cannot be reached from the present state at all without letting go first.
The commander, given the state (the tensions applied and the angles predicted or measured),
predicts every candidate along the straight ramp from the present tensions
(:func:`~bendmap.statics.section_release.theta_from_history`) and returns the best of:

- ``stay``: a T_s per section from the present state (coordinate search, batched: per
  section a scan of T_s with the others held, in sweeps of shrinking width);
- ``relax_first``: every section relaxed to ``T_s = T_l`` first, then the same search from
  the state that leaves (starting at the composed inverse's answer).

``stay`` is taken when it lands within ``tol_deg`` of every section's target or closer than
``relax_first``. A new T_l for a section is commanded like a new T_s (the ramp moves both).
Units: tensions [gf], angles [deg]; sections distal first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from bendmap.errors import DataError, InfeasibleError
from bendmap.statics.section_release import SectionsRelease, theta_after_ramp
from bendmap.statics.section_tendons import theta_after_ramp_tendons

Floats = NDArray[np.float64]

__all__ = ["SectionsState", "SectionsCommand", "command_from_state", "bends_from_theta"]

_SCAN = 41  # T_s values per section and sweep
#: Half-widths of the sweeps' scans, as fractions of the tension limit (the last: 0.5 % of
#: 6 kg = 30 g, scanned in 1.5 g steps).
_WIDTHS = (1.0, 0.5, 0.15, 0.05, 0.015, 0.005)


@dataclass(frozen=True)
class SectionsState:
    """Tensions applied per section (S,) [gf] and every joint's angle (J,) [deg]."""

    tl_g: tuple[float, ...]
    ts_g: tuple[float, ...]
    theta_deg: tuple[float, ...]

    def __post_init__(self) -> None:
        tl, ts, th = (np.asarray(v, float) for v in (self.tl_g, self.ts_g, self.theta_deg))
        if tl.shape != ts.shape or tl.ndim != 1 or th.ndim != 1:
            raise DataError(f"SectionsState: {tl.size} T_l and {ts.size} T_s values (one per "
                            f"section) and {th.size} angles (one per joint)")
        if not (np.isfinite(tl).all() and np.isfinite(ts).all() and np.isfinite(th).all()
                and (tl >= 0).all() and (ts >= 0).all()):
            raise DataError(f"SectionsState: tensions {tl.tolist()} / {ts.tolist()} g must be "
                            f"finite and >= 0, angles finite")
        for name, v in (("tl_g", tl), ("ts_g", ts), ("theta_deg", th)):
            object.__setattr__(self, name, tuple(float(x) for x in v))

    @classmethod
    def relaxed(cls, rel: SectionsRelease, tl_g: float = 200.0) -> SectionsState:
        """Every section at ``T_s = T_l = tl_g``, every joint straight."""
        s = rel.smap.n_sections
        return cls((tl_g,) * s, (tl_g,) * s, (0.0,) * rel.n_joints)


@dataclass(frozen=True)
class SectionsCommand:
    """The tensions to apply (S,) [gf], the route (``stay``: straight from the present
    tensions; ``relax_first``: every section to ``T_s = T_l`` first, then these), the angles
    the map predicts after it (J,) [deg] and the section bends they make (S,) [deg]."""

    tl_g: tuple[float, ...]
    ts_g: tuple[float, ...]
    route: str
    theta_deg: tuple[float, ...]
    section_bend_deg: tuple[float, ...]

    def state(self) -> SectionsState:
        """The state the map predicts after the command."""
        return SectionsState(self.tl_g, self.ts_g, self.theta_deg)


def bends_from_theta(rel: SectionsRelease, theta_deg: Floats) -> Floats:
    """Section bends (..., S) [deg]: the sums of each section's joint angles (..., J)."""
    return np.add.reduceat(np.asarray(theta_deg, float), list(rel.smap.chain.starts), axis=-1)


def _predict(rel: SectionsRelease, state: SectionsState, tl: Floats, ts: Floats,
             n_sub: int, stuck_tendons: bool = False) -> Floats:
    """Angles (Q, J) after ramping from ``state`` to ``tl`` (S, or Q, S) and each row of
    ``ts`` (Q, S); ``stuck_tendons``: with the tendons' stuck tensions
    (:func:`~bendmap.statics.section_tendons.theta_after_ramp_tendons`)."""
    after = theta_after_ramp_tendons if stuck_tendons else theta_after_ramp
    return after(rel, np.asarray(state.tl_g), np.asarray(state.ts_g),
                 np.asarray(state.theta_deg), np.broadcast_to(tl, ts.shape), ts, n_sub)


def _search(rel: SectionsRelease, state: SectionsState, target: Floats, tl: Floats,
            ts: Floats, ts_max_g: float, n_sub: int, stuck_tendons: bool = False
            ) -> tuple[Floats, Floats, float]:
    """Coordinate search of T_s (S,) from ``ts``: its angles and the largest section error."""
    s = len(ts)

    def cost(cands: Floats) -> tuple[Floats, Floats]:
        th = _predict(rel, state, tl, cands, n_sub, stuck_tendons)
        err = np.abs(bends_from_theta(rel, th) - target[None])
        return np.where(np.isfinite(err).all(1), err.max(1) + 1e-3 * err.sum(1), np.inf), th

    best = ts.copy()
    for frac in _WIDTHS:
        for j in range(s):
            grid = np.clip(best[j] + np.linspace(-1, 1, _SCAN) * frac * ts_max_g, 0.0, ts_max_g)
            cands = np.repeat(best[None], _SCAN + 1, 0)
            cands[1:, j] = grid  # row 0 keeps the best so far
            c, _ = cost(cands)
            best = cands[int(np.argmin(c))]
    c, th = cost(best[None])
    return best, th[0], float(np.abs(bends_from_theta(rel, th[0]) - target).max())


def command_from_state(rel: SectionsRelease, state: SectionsState, section_bend_deg: object,
                       tl_g: object, *, tol_deg: float = 0.1, allow_relax: bool = True,
                       ts_max_g: float = 6000.0, n_sub: int = 8,
                       stuck_tendons: bool = False) -> SectionsCommand:
    """The command (module docstring) that brings the sections from ``state`` to
    ``section_bend_deg`` (S,) [deg] at ``tl_g`` (S, or one for all) [gf], as the map with
    releasing branches predicts it (``stuck_tendons``: with the tendons' stuck tensions along
    the ramp, :mod:`bendmap.statics.section_tendons`; the state's tendons start at their
    actuators' tensions, clipped into their bands). Raises :class:`InfeasibleError` when no
    route lands within 1 deg of every target (``closest``: the best route's ``ts_g``, ``tl_g``,
    ``route`` and its predicted ``max_error_deg``)."""
    s = rel.smap.n_sections
    target = np.asarray(section_bend_deg, float).ravel()
    tl = np.broadcast_to(np.asarray(tl_g, float), (s,)).astype(float)
    if target.shape != (s,) or not np.isfinite(target).all():
        raise DataError(f"section_bend_deg {target.tolist()}: give {s} finite bends [deg]")
    if len(state.tl_g) != s or len(state.theta_deg) != rel.n_joints:
        raise DataError(f"state of {len(state.tl_g)} sections and {len(state.theta_deg)} "
                        f"joints; the map has {s} and {rel.n_joints}")
    if not (np.isfinite(tl).all() and (tl >= 0).all() and (tl <= ts_max_g).all()):
        raise DataError(f"tl_g {tl.tolist()} must be in 0..{ts_max_g:g} g")
    try:
        start = rel.smap.ts_from_section_bend(target, tl)
    except InfeasibleError as exc:
        ts_best = (exc.closest or {}).get("ts_g")
        start = np.asarray(ts_best, float) if ts_best is not None else tl.copy()
    routes = []
    ts, th, err = _search(rel, state, target, tl, np.asarray(state.ts_g, float), ts_max_g, n_sub,
                          stuck_tendons)
    routes.append(("stay", state, ts, th, err))
    if allow_relax and err > tol_deg:
        relaxed_theta = _predict(rel, state, tl[None], tl[None], n_sub, stuck_tendons)[0]
        rest = SectionsState(tuple(tl), tuple(tl), tuple(np.nan_to_num(relaxed_theta)))
        ts_r, th_r, err_r = _search(rel, rest, target, tl, np.asarray(start, float), ts_max_g,
                                    n_sub, stuck_tendons)
        routes.append(("relax_first", rest, ts_r, th_r, err_r))
    route, _, ts, th, err = min(routes, key=lambda r: r[4])
    if not err <= 1.0:
        raise InfeasibleError(f"no route lands within 1 deg of section bends {target.tolist()} "
                              f"deg at T_l {tl.tolist()} g (best {err:.2f} deg, {route})",
                              closest={"ts_g": [float(v) for v in ts], "tl_g": tl.tolist(),
                                       "route": route, "max_error_deg": float(err)})
    return SectionsCommand(tuple(tl), tuple(float(v) for v in ts), route,
                           tuple(float(v) for v in th),
                           tuple(float(v) for v in bends_from_theta(rel, th)))
