"""The slower, more forgiving searches of the composed inverse
(:meth:`~bendmap.statics.sections.SectionsMap.ts_from_section_bend`), used where Newton on the
exact Jacobian stalls: each section's isolated solution as a start, a finite-difference search
and the best point seen (the inverse's ``closest``)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np
from scipy.optimize import brentq

from bendmap.naming import unit_names
from bendmap.statics.section_newton import MAX_ITER
from bendmap.statics.unitmap import UnitMap

__all__ = ["best_seen", "isolated_starts", "search_ts"]


class SectionsMap(Protocol):
    """What the searches use of :class:`bendmap.statics.sections.SectionsMap` (named as a
    protocol: that module imports this one)."""

    @property
    def n_sections(self) -> int: ...

    @property
    def units_per_section(self) -> tuple[int, ...]: ...

    @property
    def section_maps(self) -> Sequence[Any]: ...

    def forward(self, tl_g: Any, ts_g: Any, *, errors: str = "raise") -> Any: ...


def best_seen(composed: SectionsMap, target: np.ndarray, tl: np.ndarray, seen: list[np.ndarray]
              ) -> list[float]:
    """The point of ``seen`` (T_s (S,) [gf] each) whose section bends are nearest
    ``target`` by Newton's objective, the sum of squared residuals [deg^2] (NaN: none);
    the first of equals (Newton's last iterate leads)."""
    pts = np.asarray(seen, float)
    b = composed.forward(np.broadcast_to(tl, pts.shape), pts, errors="nan").section_bend_deg
    norm = np.sum((b - target) ** 2, axis=1)
    return [float(v) for v in pts[int(np.argmin(np.where(np.isnan(norm), np.inf, norm)))]]


def isolated_starts(composed: SectionsMap, target: np.ndarray, tl: np.ndarray) -> np.ndarray:
    """Each section's T_s [gf] bending it alone to its target (coupling ignored; T_l where
    it cannot): a start on the right side of T_l for bends either way."""
    out = []
    for j, (smap, k) in enumerate(zip(composed.section_maps, composed.units_per_section,
                                      strict=True)):
        ums = [smap.unit_map(k, u) for u in unit_names(k)]
        bend, tl_j = float(target[j]), float(tl[j])

        def miss(x: float, ums: list[UnitMap] = ums, bend: float = bend,
                 tl_j: float = tl_j) -> float:
            lo, hi = min(tl_j, x), max(tl_j, x)
            v = float(np.sign(x - tl_j) * sum(um.theta_from_ts(lo, hi, errors="nan")
                                              for um in ums)) - bend
            return v if math.isfinite(v) else (1e3 if bend >= 0 else -1e3)

        lo, hi = (tl_j, 20000.0) if bend >= 0 else (float(ums[0].levels_g[0]), tl_j)
        ok = hi > lo and miss(lo) * miss(hi) <= 0
        out.append(brentq(miss, lo, hi, xtol=1e-6) if ok else tl_j)
    return np.asarray(out, float)

def search_ts(composed: SectionsMap, target: np.ndarray, tl: np.ndarray, ts: np.ndarray,
              tol_deg: float, seen: list[np.ndarray] | None = None) -> np.ndarray | None:
    """The slower, more forgiving solve where Newton on the exact Jacobian stalls: batched
    finite-difference Jacobians (0.5 g), sections in their dead band walked towards the
    target, and a backtracking line search that takes the longest halving of the step
    lowering the residual (the maps jump where a unit passes its onset, so full steps can
    2-cycle). None when it finds nothing within ``tol_deg``; every iterate is appended
    to ``seen`` (the inverse's ``closest`` is the best of them)."""
    eye = np.eye(composed.n_sections)
    for _ in range(MAX_ITER):
        if seen is not None:
            seen.append(ts)
        pts = np.vstack([ts, ts + 0.5 * eye])
        b = composed.forward(np.broadcast_to(tl, pts.shape), pts, errors="nan").section_bend_deg
        r = b[0] - target
        if np.isfinite(r).all() and np.max(np.abs(r)) < tol_deg:
            return ts
        jac = (b[1:] - b[0]).T / 0.5
        dead = np.isfinite(r) & (np.abs(r) > tol_deg) & ~(jac != 0).any(1)
        if dead.any():
            ts = np.maximum(ts - 100.0 * dead * np.sign(r), 0.0)
            continue
        if not np.isfinite(jac).all() or np.linalg.cond(jac) > 1e8:
            return None
        step = np.clip(np.linalg.solve(jac, -r), -200.0, 200.0)
        cand = np.maximum(ts + step * 0.5 ** np.arange(8)[:, None], 0.0)
        rc = np.abs(composed.forward(np.broadcast_to(tl, cand.shape), cand, errors="nan")
                    .section_bend_deg - target).max(1)
        better = np.isfinite(rc) & (rc < np.max(np.abs(r)))
        if not better.any():
            return None
        ts = cand[int(np.argmax(better))]
    if seen is not None:
        seen.append(ts)
    return None
