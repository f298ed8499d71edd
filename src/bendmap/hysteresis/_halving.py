"""One exact halving of the surface bisections, shared by the numpy path
(:func:`bendmap.hysteresis.surface._bisect_surface`) and the compiled one
(:func:`bendmap.hysteresis._numba_surface.bisect_arrays`), which hands it the halvings its
Horner bound cannot decide: both make every decision by the same float64 operations."""

from __future__ import annotations

import numpy as np

__all__ = ["HALVINGS", "design_buffer", "exact_halving"]

#: Halvings of every bisection on a branch (resolution ~1e-13 deg on a 20 deg range).
HALVINGS = 48


def design_buffer(vp: list[np.ndarray], p: int, q: int, shape: tuple[int, ...]) -> np.ndarray:
    """The design matrix's buffer for :func:`exact_halving`, its ``u ** 0`` columns (the T_l
    powers ``vp``, which do not change from one halving to the next) written once."""
    out = np.empty((*shape, (p + 1) * (q + 1)))
    ones = np.ones(shape)  # u ** 0, whatever u
    for j in range(q + 1):
        np.multiply(ones, vp[j], out=out[..., j * (p + 1)])
    return out


def exact_halving(out: np.ndarray, coef: np.ndarray, vp: list[np.ndarray], p: int, q: int,
                  ts: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                  u_scale: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """One halving of every row, decided by ``design(mid, tl) @ coef < ts`` written into
    ``out`` (:func:`design_buffer`); ``u_scale``: the centre and half-width of ``u`` [deg]."""
    u_mid, u_half = u_scale
    mid = 0.5 * (lo + hi)
    u = (mid - u_mid) / u_half
    for i in range(1, p + 1):
        ui = u ** i
        for j in range(q + 1):
            np.multiply(ui, vp[j], out=out[..., j * (p + 1) + i])
    up = out @ coef < ts
    return np.where(up, mid, lo), np.where(up, hi, mid)
