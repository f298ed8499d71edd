"""Batched least squares over many insertion steps at once: the engine of ``sections-ftl``.

The composed forward statics (:meth:`SectionsMap.forward`) costs about the same for one query as
for a thousand (its cost is per joint and per pass, not per query), so the planner asks it few,
large questions. :class:`StepBatch` holds the per-step problems (which tensions are free, their
bounds, the counted points and the reference); :func:`residuals_from_tensions` scores any set of
``(step, tensions)`` queries with **one** forward call; :func:`batched_lm` runs a bounded
Levenberg-Marquardt iteration on every step together: per iteration one forward call for all
finite-difference Jacobians and one for all trial steps (several damping values per step).

Variables are the tensions of every section, ``x = (T_l, T_s)`` of shape ``(2 S,)`` [gf],
distal first; a step's inactive sections are fixed (``lo = hi``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.geometry import UnitGeometry
from bendmap.planning.insertion import counted_sample_xy
from bendmap.planning.sections_insertion import SectionsStep

__all__ = ["StepBatch", "residuals_from_tensions", "costs_from_tensions", "batched_lm"]

#: Residual [mm] of every counted point where the map has no answer (outside its levels).
INFEASIBLE_MM = 1e3
_FD_G = 1.0  # finite-difference step [gf]
_LAMBDAS = np.array([1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0])  # Marquardt damping per trial
_SCALE_G = 1000.0  # the normal equations are solved in kgf


@dataclass(frozen=True)
class StepBatch:
    """The problems of several insertion steps, solved together.

    Attributes
    ----------
    steps : tuple of SectionsStep
        The steps (each with at least one unit outside).
    lo_g, hi_g : ndarray, shape (K, 2 S)
        Bounds of ``(T_l, T_s)`` of every section at every step [gf]; ``lo = hi`` fixes one.
    unit : UnitGeometry
        The unit geometry of every section.
    """

    steps: tuple[SectionsStep, ...]
    lo_g: np.ndarray
    hi_g: np.ndarray
    unit: UnitGeometry

    def __post_init__(self) -> None:
        for a in (self.lo_g, self.hi_g):
            a.setflags(write=False)

    @property
    def n_sections(self) -> int:
        return self.lo_g.shape[1] // 2

    @property
    def free(self) -> np.ndarray:
        """(K, 2 S) bool: the variables a step may move."""
        return self.hi_g - self.lo_g > 1e-9

    def select(self, rows: np.ndarray) -> StepBatch:
        """The sub-batch of the steps ``rows`` (indices into :attr:`steps`)."""
        return StepBatch(tuple(self.steps[i] for i in rows), self.lo_g[rows].copy(),
                         self.hi_g[rows].copy(), self.unit)


def residuals_from_tensions(smap: object, batch: StepBatch, step_of: np.ndarray,
                            x_g: np.ndarray) -> np.ndarray:
    """Point residuals ``(Q, R)`` [mm] of queries ``x_g`` ``(Q, 2 S)`` at steps ``step_of`` ``(Q,)``.

    One forward call for every query. ``R = 2 P_max`` (``P`` counted points of a step, x then y
    per point, zero-padded); every counted point of a query the map cannot answer gets
    :data:`INFEASIBLE_MM`.
    """
    s = batch.n_sections
    theta = smap.forward(x_g[:, :s], x_g[:, s:], errors="nan").theta_deg  # type: ignore[attr-defined]
    n_pts = [len(st.insertion.reference_xy_mm) for st in batch.steps]
    out = np.zeros((len(x_g), 2 * max(n_pts)))
    for k in np.unique(step_of):
        st = batch.steps[k]
        rows = np.flatnonzero(step_of == k)
        th = np.where(st.outside, theta[rows], 0.0)
        bad = ~np.isfinite(th).all(axis=-1)
        pts = counted_sample_xy(np.nan_to_num(th), st.insertion, unit=batch.unit)
        r = (pts - st.insertion.reference_xy_mm).reshape(len(rows), -1)
        r[bad] = INFEASIBLE_MM
        out[rows, :r.shape[1]] = r
    return out


def costs_from_tensions(smap: object, batch: StepBatch, step_of: np.ndarray,
                        x_g: np.ndarray) -> np.ndarray:
    """``rss_mm ** 2`` ``(Q,)`` of the queries (:func:`residuals_from_tensions`)."""
    r = residuals_from_tensions(smap, batch, step_of, x_g)
    return np.sum(r * r, axis=1)


def _jacobians(smap: object, batch: StepBatch, x: np.ndarray, free: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
    """Residuals ``(K, R)`` at ``x`` and forward-difference Jacobians ``(K, R, 2 S)`` [mm/kgf]."""
    k_idx, v_idx = np.nonzero(free)
    h = np.where(x[k_idx, v_idx] + _FD_G <= batch.hi_g[k_idx, v_idx], _FD_G, -_FD_G)
    pert = x[k_idx].copy()
    pert[np.arange(len(k_idx)), v_idx] += h
    k = len(x)
    r = residuals_from_tensions(smap, batch, np.concatenate([np.arange(k), k_idx]),
                                np.vstack([x, pert]))
    r0 = r[:k]
    jac = np.zeros((k, r.shape[1], x.shape[1]))
    jac[k_idx, :, v_idx] = (r[k:] - r0[k_idx]) / h[:, None] * _SCALE_G
    return r0, jac


def batched_lm(smap: object, batch: StepBatch, x0_g: np.ndarray, *, iterations: int = 12,
               rtol: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Bounded Levenberg-Marquardt from ``x0_g`` ``(K, 2 S)`` on every step together.

    Per iteration: the Jacobians of the steps still improving (one forward call), then, for
    each, the projected Marquardt steps of every damping in ``_LAMBDAS`` (one forward call); a
    step takes its best trial when it lowers its cost and stops when the relative gain falls
    below ``rtol``. Variables at a bound whose gradient points outward are held. Returns the
    tensions ``(K, 2 S)`` [gf] and their costs ``rss_mm ** 2`` ``(K,)``; never worse than the
    start.
    """
    x = np.clip(np.array(x0_g, float), batch.lo_g, batch.hi_g)
    cost = np.full(len(x), np.inf)
    todo = np.arange(len(x))
    n_var, n_lam = x.shape[1], len(_LAMBDAS)
    for _ in range(iterations):
        if not len(todo):
            break
        sub = batch.select(todo)
        free = sub.free
        r0, jac = _jacobians(smap, sub, x[todo], free)
        cost[todo] = np.sum(r0 * r0, axis=1)
        grad = np.einsum("krv,kr->kv", jac, r0)
        held = ((x[todo] <= sub.lo_g + 1e-9) & (grad > 0)) | ((x[todo] >= sub.hi_g - 1e-9)
                                                               & (grad < 0))
        use = free & ~held
        jac = jac * use[:, None, :]
        jtj = np.einsum("krv,krw->kvw", jac, jac)
        diag = np.maximum(np.einsum("kvv->kv", jtj), 1e-12)
        eye = np.eye(n_var)
        a = (jtj[:, None] + _LAMBDAS[None, :, None, None] * diag[:, None, :, None] * eye
             + (~use)[:, None, :, None] * eye)  # (k, L, V, V)
        delta = -np.linalg.solve(a, np.broadcast_to((grad * use)[:, None, :, None],
                                                    a.shape[:3] + (1,)))[..., 0] * _SCALE_G
        trial = np.clip(x[todo][:, None] + delta, sub.lo_g[:, None], sub.hi_g[:, None])
        c = costs_from_tensions(smap, sub, np.repeat(np.arange(len(todo)), n_lam),
                                trial.reshape(-1, n_var)).reshape(len(todo), n_lam)
        best = np.argmin(c, axis=1)
        c_best = c[np.arange(len(todo)), best]
        better = c_best < cost[todo]
        gain = (cost[todo] - c_best) / np.maximum(cost[todo], 1e-12)
        x[todo[better]] = trial[np.flatnonzero(better), best[better]]
        cost[todo[better]] = c_best[better]
        todo = todo[better & (gain > rtol)]
    return x, cost
