"""The twin's slow ramps compiled (numba), joint by joint and increment by increment.

:func:`bendmap.twin.batch.theta_from_ramps` steps many chains at once in numpy, paying the
Python overhead once per slip event of the batch. This module gives it a compiled path: the
same quasi-static physics (:mod:`bendmap.twin.model`: the loads, the stick test, the landing,
the rod seating and the tension loss) written as scalar float64 operations in the same order
as the numpy expressions, so the angles and slipped flags are **bit-identical** to the numpy
path (``tests/test_twin_kernel.py`` and ``tests/test_twin_batch.py`` check it on the shipped
calibration and its variants). One exception: the tension loss's ``(1 - loss) ** depth`` and
the seating's ``exp`` are the C library's here, while numpy on an AVX-512 CPU runs its own SIMD
``power`` and ``exp``, which can differ in the last bit (seen: 1.8e-15 deg on one sample of a
tension-loss sweep); ``tests/test_twin_sweep_stepping.py`` holds the compiled sweeps to 1e-9 deg
for that reason. The joints of a chain interact only through the tendon
tensions, so every joint follows its own ramp, increment by increment, with no windows.

numba is optional (``pip install 'bendmap[fast]'``) and imported lazily, on the first ramp;
its machine code is cached on disk (``cache=True``), so a Dask worker loads it instead of
compiling it. The dynamic overshoot (``JointSet.overshoot > 0``: an energy bisection) stays
on the numpy path. ``BENDMAP_KERNEL`` chooses (:func:`bendmap._compiled.backend`, re-exported
here): ``auto`` (default: numba when it imports), ``numba`` (required: a missing numba
raises with the install line) or ``numpy``.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import numpy as np

from bendmap._compiled import BACKENDS, backend
from bendmap.errors import DataError, require
from bendmap.twin.joints import JointSet

__all__ = ["BACKENDS", "backend", "compiled_ramps", "theta_from_ramps_compiled",
           "sweep_samples_compiled"]


@lru_cache(maxsize=1)
def compiled_ramps() -> Callable[..., None]:
    """The compiled ramp kernel (numba imported, the cached machine code loaded, once)."""
    require("numba", "fast")
    from bendmap.twin._numba_ramps import ramps

    return ramps  # type: ignore[no-any-return]


def _check_no_overshoot(js: JointSet) -> None:
    if js.overshoot != 0:
        raise DataError("the compiled twin kernel has no dynamic overshoot; use the numpy path")


def _joint_table(js: JointSet) -> np.ndarray:
    """The per-joint arrays of ``js`` as one (10, J) float64 table, in the kernel's order."""
    return np.ascontiguousarray(np.vstack([
        js.fric_mm, js.preload_nmm, js.kinetic, js.clear_deg, js.engage_deg, js.rod_k,
        js.wedge_phi, js.wedge_k, js.depth, js.seat_ratio]), dtype=np.float64)


def theta_from_ramps_compiled(js: JointSet, sizes: np.ndarray, theta_deg: np.ndarray,
                              start_g: np.ndarray, end_g: np.ndarray, k: np.ndarray
                              ) -> tuple[np.ndarray, np.ndarray]:
    """Angles [deg] and slipped flags (of each ramp's last increment) after every chain's
    ramp, shape (J,) each; the inputs as checked by :func:`~bendmap.twin.batch.theta_from_ramps`
    (``sizes``: joints per chain, ``k``: increments per ramp). ``js.overshoot`` must be 0."""
    _check_no_overshoot(js)
    theta = np.array(theta_deg, dtype=np.float64)
    slipped = np.zeros(len(theta), dtype=np.bool_)
    compiled_ramps()(_joint_table(js), float(js.arm_mm), float(js.max_deg), float(js.loss),
                     float(js.seat_n), bool(js.seating), float(js.breakaway),
                     np.ascontiguousarray(sizes, dtype=np.int64),
                     np.ascontiguousarray(start_g, dtype=np.float64),
                     np.ascontiguousarray(end_g, dtype=np.float64),
                     np.ascontiguousarray(k, dtype=np.int64), theta, slipped)
    return theta, slipped


def sweep_samples_compiled(js: JointSet, chains: np.ndarray, tl_g: np.ndarray,
                           theta_deg: np.ndarray, *, step_g: float, every: int,
                           overtravel_g: float, max_ts_g: float) -> tuple[np.ndarray, ...]:
    """:func:`bendmap.twin.sweep_stepping.sweep_samples` compiled: every sweep increment by
    increment, as the step loop ran them (the same samples, bit for bit; in sweep order).
    Returns the fields of a :class:`~bendmap.twin.sweep_stepping.SweepSamples`, in order."""
    from bendmap.twin._numba_ramps import sweeps

    _check_no_overshoot(js)
    compiled_ramps()
    sizes = np.ascontiguousarray(chains, dtype=np.int64)
    tl = np.ascontiguousarray(tl_g, dtype=np.float64)
    scalars = np.array([js.arm_mm, js.max_deg, js.loss, js.seat_n, step_g, overtravel_g,
                        max_ts_g, js.breakaway], dtype=np.float64)
    span = np.ceil(np.maximum(max_ts_g - tl, 0.0) / step_g) + np.ceil(overtravel_g / step_g)
    cap = int((2 * span + 8).sum() // every + 4 * sizes.size + 16)
    while True:
        theta = np.array(theta_deg, dtype=np.float64)
        out_i = np.zeros((cap, 3), dtype=np.int64)
        out_f = np.zeros((cap, 2), dtype=np.float64)
        out_th = np.full((cap, int(sizes.max())), np.nan)
        finish = np.zeros(sizes.size, dtype=np.int64)
        n = sweeps(_joint_table(js), scalars, bool(js.seating), sizes, tl, theta, int(every),
                   out_i, out_f, out_th, finish)
        if n >= 0:
            break
        cap *= 2  # pragma: no cover - the bound above holds for the sweeps' ramps
    return (out_i[:n, 0], out_i[:n, 1].astype(bool), out_i[:n, 2], out_f[:n, 0], out_f[:n, 1],
            out_th[:n], finish)
