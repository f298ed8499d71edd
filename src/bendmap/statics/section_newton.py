"""Batched inverse of the composed multi-section chain: many queries' Newton iterations at
once (``docs/multisection.md``, Speed).

:func:`ts_from_bends_batched` runs the damped Newton of
:meth:`bendmap.statics.sections.SectionsMap.ts_from_section_bend` (the same floored own slope,
step clip and backtracking) on every query together, with the exact Jacobian of
:func:`bendmap.statics.section_chain.theta_jacobian_from_chain`; a query leaves the batch when
it converges or stalls. Units: tensions [gf], bends [deg].
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from bendmap.statics.section_chain import SectionChain, theta_from_chain, theta_jacobian_from_chain
from bendmap.statics.section_chain_scalar import forward_jacobian_scalar

Floats = NDArray[np.float64]

__all__ = ["ts_from_bends_batched", "newton_scalar", "MAX_ITER", "MAX_STEP_G", "MIN_SLOPE"]

MAX_ITER = 40
MAX_STEP_G = 400.0
MIN_SLOPE = 2e-3  # [deg/gf] floor of a section's own slope in the Newton step
_HALVINGS = 12


def _residual(chain: SectionChain, target: Floats, tl: Floats, ts: Floats
              ) -> tuple[Floats, Floats, Floats]:
    """``(sum of squares (Q,) [deg^2], residuals (Q, S), Jacobian (Q, S, S))`` at ``ts``."""
    _, bends, jac = theta_jacobian_from_chain(chain, tl, ts)
    r = bends - target
    norm = np.sum(r * r, axis=1)
    return np.where(np.isnan(norm), np.inf, norm), r, jac


def _step(r: Floats, jac: Floats) -> Floats:
    """Newton steps (Q, S) [gf]: own slopes floored, singular systems by the diagonal alone."""
    a = jac.copy()
    d = np.arange(a.shape[1])
    a[:, d, d] = np.maximum(a[:, d, d], MIN_SLOPE)
    a = np.nan_to_num(a)
    ok = np.linalg.cond(a) < 1e12
    step = -r / a[:, d, d]
    if ok.any():
        step[ok] = np.linalg.solve(a[ok], -r[ok][..., None])[..., 0]
    return np.clip(np.nan_to_num(step), -MAX_STEP_G, MAX_STEP_G)


def _backtrack(chain: SectionChain, target: Floats, tl: Floats, ts: Floats, step: Floats,
               norm: Floats) -> tuple[Floats, NDArray[np.bool_]]:
    """The first of the halvings ``step / 2**k`` (k < 12) that does not raise the residual,
    tried for all queries together in a few batched forwards (k = 0; 1, 2; then 3..11).
    Returns the new T_s (Q, S) [gf] and ``found`` (Q,)."""
    out, found = ts.copy(), np.zeros(len(ts), bool)
    pend = np.arange(len(ts))
    for ks in (np.arange(1), np.arange(1, 3), np.arange(3, _HALVINGS)):
        frac = 0.5 ** ks
        trial = np.maximum(ts[pend, None] + step[pend, None] * frac[:, None], 0.0)
        flat = trial.reshape(-1, ts.shape[1])
        rep = np.repeat(pend, len(ks))
        bends = np.add.reduceat(theta_from_chain(chain, tl[rep], flat),
                                np.asarray(chain.starts), axis=1)
        t_norm = np.sum((bends - target[rep]) ** 2, axis=1).reshape(len(pend), len(ks))
        good = t_norm <= norm[pend, None]  # NaN compares False
        hit = good.any(1)
        first = np.argmax(good, axis=1)
        out[pend[hit]] = trial[hit, first[hit]]
        found[pend[hit]] = True
        pend = pend[~hit]
        if not pend.size:
            break
    return out, found


def ts_from_bends_batched(chain: SectionChain, target: Floats, tl: Floats, ts0: Floats,
                          tol_deg: float, min_batch: int = 1) -> tuple[Floats, NDArray[np.bool_]]:
    """T_s (Q, S) [gf] bending every query's sections to ``target`` (Q, S) [deg] at ``tl``
    (Q, S) [gf], from ``ts0`` (Q, S) [gf]; and ``converged`` (Q,): False where Newton stalled
    or was left when fewer than ``min_batch`` queries remained (a batch's cost hardly falls
    with its size; those rows hold the last iterate, a start for the one-query path)."""
    ts = np.array(ts0, float)
    done = np.zeros(len(ts), bool)
    act = np.arange(len(ts))
    norm, r, jac = _residual(chain, target, tl, ts)
    for _ in range(MAX_ITER):
        conv = np.max(np.abs(r), axis=1) < tol_deg
        done[act[conv]] = True
        act, norm, r, jac = act[~conv], norm[~conv], r[~conv], jac[~conv]
        if act.size < max(min_batch, 1):
            break
        new_ts, found = _backtrack(chain, target[act], tl[act], ts[act], _step(r, jac), norm)
        moved = found & (new_ts != ts[act]).any(1)
        act, new_ts = act[moved], new_ts[moved]
        ts[act] = new_ts
        norm, r, jac = _residual(chain, target[act], tl[act], new_ts)
    return ts, done


def _residual_scalar(chain: SectionChain, target: list[float], tl: list[float], ts: list[float],
              guess: list[float] | None
              ) -> tuple[float, list[float], list[float], list[list[float]]]:
    """``(sum of squares [deg^2], residuals, angles, Jacobian)`` at ``ts``."""
    theta, bends, jac = forward_jacobian_scalar(chain, tl, ts, guess)
    r = [b - t for b, t in zip(bends, target, strict=True)]
    norm = sum(v * v for v in r)
    return (norm if norm == norm else math.inf), r, theta, jac


def newton_scalar(chain: SectionChain, target: list[float], tl: list[float], ts: list[float],
            tol_deg: float) -> tuple[list[float], list[float] | None]:
    """Damped Newton on the section bends; ``(ts, bends)``, bends None when not converged.

    A section at rest or at its stops has a zero row (its bend does not move with T_s): its
    own slope is floored at ``MIN_SLOPE`` so the step still moves it the right way, and a
    step that leaves the residual unchanged is accepted (crossing the flat part).
    """
    norm, r, theta, jac = _residual_scalar(chain, target, tl, ts, None)
    n = len(ts)
    for _ in range(MAX_ITER):
        if max(abs(v) for v in r) < tol_deg:
            return ts, [a + b for a, b in zip(r, target, strict=True)]
        a = np.asarray(jac)
        for j in range(n):
            a[j, j] = max(a[j, j], MIN_SLOPE)
        try:
            step = np.linalg.solve(a, -np.asarray(r))
        except np.linalg.LinAlgError:
            step = -np.asarray(r) / np.diag(a)
        step_l = np.clip(np.nan_to_num(step), -MAX_STEP_G, MAX_STEP_G).tolist()
        for _ in range(12):  # backtracking: the first step that does not raise the residual
            trial = [max(t + d, 0.0) for t, d in zip(ts, step_l, strict=True)]
            t_norm, t_r, t_theta, t_jac = _residual_scalar(chain, target, tl, trial, theta)
            if t_norm <= norm:
                break
            step_l = [0.5 * d for d in step_l]
        else:
            return ts, None
        if trial == ts:
            return ts, None
        ts, norm, r, theta, jac = trial, t_norm, t_r, t_theta, t_jac
    return ts, None
