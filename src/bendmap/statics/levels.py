"""Interpolation over the calibrated T_l levels: the one rule every map uses.

A map is calibrated at a few T_l levels ``levels_g`` [gf] (strictly ascending, at least two);
a per-level quantity (an onset angle, a largest angle, a curve's T_s) is known at those levels
only. Between two neighbouring levels it is interpolated linearly in T_l; at a level it is that
level's value exactly.

Outside ``[levels_g[0], levels_g[-1]]`` the map has no data. :func:`interp_levels` then raises
:class:`~bendmap.errors.InfeasibleError` (``reason="tl_range"``, ``closest`` the nearest
level end) by default; ``extrapolate=True`` is the explicit opt-in and continues the straight
line of the first or last interval (it never clamps). NaN T_l gives NaN.

The two building blocks, for the vectorised kernel that locates queries once and reuses the
interval for several quantities: :func:`interval_from_tl` (lower level index ``j`` and weight
``w`` of the upper one) and :func:`blend_levels` (``v[j] + w (v[j + 1] - v[j])``).
Conventions: ``docs/conventions.md``; method: ``docs/statics.md``.
"""

from __future__ import annotations

from typing import Any, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

from bendmap.errors import DataError, InfeasibleError

__all__ = ["interp_levels", "interval_from_tl", "blend_levels", "check_levels"]

_FEW_LEVELS = 16  # up to this many levels a few comparisons beat a binary search


def check_levels(levels_g: ArrayLike, *, where: str = "levels_g") -> NDArray[np.float64]:
    """``levels_g`` as a float array, shape (L,), L >= 2, strictly ascending (else DataError)."""
    lv = np.asarray(levels_g, dtype=float)
    if lv.ndim != 1 or lv.size < 2:
        raise DataError(f"{where}: need at least 2 T_l levels in a 1-D array, got shape "
                        f"{lv.shape}")
    if not np.all(np.diff(lv) > 0):
        raise DataError(f"{where}: T_l levels must be strictly ascending, got {lv.tolist()}")
    return lv


def interval_from_tl(tl_g: ArrayLike, levels_g: NDArray[np.float64]
                     ) -> tuple[NDArray[np.intp], NDArray[np.float64]]:
    """Lower neighbouring level ``j`` and weight ``w`` of the upper one, per query.

    Parameters
    ----------
    tl_g : array_like
        Query T_l [gf], any shape.
    levels_g : ndarray, shape (L,)
        Calibrated levels [gf], strictly ascending (not checked here: see :func:`check_levels`).

    Returns
    -------
    j : ndarray of intp, shape of ``tl_g``
        In ``0 .. L - 2``.
    w : ndarray of float, shape of ``tl_g``
        ``(tl - levels[j]) / (levels[j + 1] - levels[j])``: in [0, 1] inside the levels,
        < 0 below the first level and > 1 above the last (the end intervals continued).
    """
    tl = np.asarray(tl_g, dtype=float)
    n = levels_g.size
    if n <= _FEW_LEVELS:  # count the inner levels <= tl in int8 (no mixed-type adds), cast once
        acc = np.zeros(tl.shape, dtype=np.int8)
        for t in levels_g[1:-1].tolist():
            acc += np.greater_equal(tl, t).view(np.int8)
        j = acc.astype(np.intp)
    else:
        j = np.searchsorted(levels_g, tl, side="right") - 1
        np.clip(j, 0, n - 2, out=j)
    w = (tl - levels_g.take(j)) * (1.0 / np.diff(levels_g)).take(j)  # the kernel's arithmetic
    return j, w


@overload
def blend_levels(j: int, w: float, values: Any) -> float: ...
@overload
def blend_levels(j: NDArray[np.intp], w: NDArray[np.float64],
                 values: NDArray[np.float64]) -> NDArray[np.float64]: ...
def blend_levels(j: Any, w: Any, values: Any) -> Any:
    """``values[j] + w * (values[j + 1] - values[j])``: the linear rule over T_l.

    Works on arrays (``j``, ``w`` from :func:`interval_from_tl`, ``values`` shape (L,)) and on
    plain Python (``int``, ``float`` and a list: the kernel's scalar path).
    """
    v0 = values[j]
    return v0 + w * (values[j + 1] - v0)


def interp_levels(tl_g: ArrayLike, levels_g: ArrayLike, values: ArrayLike, *,
                  extrapolate: bool = False, where: str = "") -> NDArray[np.float64]:
    """A per-level quantity at ``tl_g``, linear over T_l between neighbouring levels.

    Parameters
    ----------
    tl_g : array_like
        Query T_l [gf], any shape (broadcast against nothing: the result has its shape).
    levels_g : array_like, shape (L,)
        Calibrated levels [gf], strictly ascending, L >= 2.
    values : array_like, shape (L,)
        The quantity at each level (its own unit).
    extrapolate : bool
        Outside the levels, continue the end intervals' lines instead of raising.
    where : str
        Prefix of error messages (e.g. which unit map).

    Returns
    -------
    ndarray, shape of ``tl_g`` (0-d for a scalar)

    Raises
    ------
    InfeasibleError
        ``reason="tl_range"`` when a finite query lies outside ``[levels_g[0], levels_g[-1]]``
        and ``extrapolate`` is False; ``closest`` holds the nearest level end as ``tl_g``.
    DataError
        When ``levels_g`` is not valid or ``values`` does not match it.
    """
    lv = check_levels(levels_g)
    v = np.asarray(values, dtype=float)
    if v.shape != lv.shape:
        raise DataError(f"{where or 'interp_levels'}: values have shape {v.shape}, levels "
                        f"{lv.shape}")
    tl = np.asarray(tl_g, dtype=float)
    if not extrapolate:
        out = (tl < lv[0]) | (tl > lv[-1])
        if np.any(out):
            bad = float(tl[out].flat[0]) if tl.ndim else float(tl)
            lo, hi = float(lv[0]), float(lv[-1])
            raise InfeasibleError(
                f"{where + ': ' if where else ''}T_l={bad:g} g is outside the calibrated "
                f"levels [{lo:g}, {hi:g}] g", reason="tl_range",
                closest={"tl_g": min(max(bad, lo), hi)})
    j, w = interval_from_tl(tl, lv)
    return np.asarray(blend_levels(j, w, v), dtype=float)
