"""Many chains at once, each on its own slow tension ramp, stepped only where a joint slips.

:func:`bendmap.twin.chain.theta_from_history` follows a ramp increment by increment, and each
increment (:func:`bendmap.twin.chain.step_joints`) costs the Python overhead of some fifty
numpy calls, however few joints move. Under a slow ramp almost every increment is a no-op: on
the paper's validation protocol fewer than 2 % of the increments let any joint slip (the
rest stick; Eq. 1, static). :func:`theta_from_ramps` uses that, exactly:

- while no joint of a chain slips, its angles stay put, so the stick test of
  :func:`bendmap.twin.model.settle` (its first iteration) can be evaluated for a whole window
  of coming increments at once, as one ``(window, J)`` array over every joint of every chain;
- each chain jumps to its first increment where a joint breaks away (or to the end of the
  window), and only there the full :func:`~bendmap.twin.model.settle` runs, for every chain
  with such an event in one call.

Every number is computed by the same numpy operations on the same operands as the
increment-by-increment path (the increments ``f = i / k``, the tensions
``tl0 + f (tl1 - tl0)``, the loads, the test and the slips are elementwise), so the result is
bit-identical to looping :func:`~bendmap.twin.chain.theta_from_history` over the chains
(``tests/test_twin_batch.py`` checks it). The loop runs once per slip event or window, for
the whole batch, instead of once per increment and chain.

With numba installed (``bendmap[fast]``) the same ramps run compiled, joint by joint and
increment by increment (:mod:`bendmap.twin.kernel`), with the same numbers; the numpy path
above stays, for the dynamic overshoot and for ``BENDMAP_KERNEL=numpy``.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bendmap._compiled import compiled
from bendmap.errors import DataError
from bendmap.twin.chain import StepResult
from bendmap.twin.joints import JointSet
from bendmap.twin.kernel import theta_from_ramps_compiled
from bendmap.twin.model import (
    _TOL,
    friction_limits_nmm,
    joint_loads,
    rod_moment_nmm,
    seat_factor,
    settle,
    static_limit_nmm,
)

__all__ = ["increments_of_ramps", "theta_from_ramps"]

#: Largest number of (increment, joint) pairs tested at once per window, and the smallest
#: window [increments]; the window adapts to the gaps between slip events in between.
_WINDOW_CELLS = 4096
_MIN_WINDOW = 16


def increments_of_ramps(start_g: np.ndarray, end_g: np.ndarray, step_g: float) -> np.ndarray:
    """Number of increments ``k >= 1`` of each ramp (as ``theta_from_history`` cuts them).

    ``start_g``, ``end_g``: arrays (C, 2) of ``(tl_g, ts_g)`` [gf]; ``step_g`` [gf].
    """
    span = np.maximum(np.abs(end_g[:, 0] - start_g[:, 0]), np.abs(end_g[:, 1] - start_g[:, 1]))
    return np.maximum(1, np.ceil(span / step_g).astype(np.int64))


def _check_ramps(js: JointSet, chains: Sequence[int], theta_deg: np.ndarray,
                 start_g: np.ndarray, end_g: np.ndarray, step_g: float) -> None:
    n_chain = len(chains)
    if n_chain == 0 or min(chains) < 1 or sum(chains) != len(js):
        raise DataError(f"chains must be >= 1 joint each and add up to the {len(js)} joints of "
                        f"the joint set, got {list(chains)}")
    if theta_deg.shape != (len(js),):
        raise DataError(f"theta_deg must have shape ({len(js)},), got {theta_deg.shape}")
    for name, a in (("start_g", start_g), ("end_g", end_g)):
        if a.shape != (n_chain, 2):
            raise DataError(f"{name} must be a ({n_chain}, 2) array of (tl_g, ts_g), got "
                            f"shape {a.shape}")
        if (a < 0).any() or not np.isfinite(a).all():
            raise DataError(f"{name}: tensions must be finite and >= 0 g")
    if not step_g > 0:
        raise DataError(f"step_g must be > 0, got {step_g!r}")


def _tensions(start_g: np.ndarray, end_g: np.ndarray, i: np.ndarray, k: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """``(tl, ts)`` after increment ``i`` of ``k`` of each ramp, as ``theta_from_history``."""
    f = i / k
    tl = start_g[:, 0:1].T + f * (end_g[:, 0] - start_g[:, 0])
    ts = start_g[:, 1:2].T + f * (end_g[:, 1] - start_g[:, 1])
    return tl, ts


def _first_slips(js: JointSet, theta: np.ndarray, tl: np.ndarray, ts: np.ndarray,
                 rising: np.ndarray, valid: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Which joints break away at each increment of the window, angles held (``(W, J)``),
    and the loads ``(M_t, N)`` there: the first iteration of
    :func:`~bendmap.twin.model.settle`, for every row at once."""
    m_t, normal = joint_loads(js, tl, ts, rising)
    f = seat_factor(js, m_t, normal)
    d = m_t - rod_moment_nmm(js, theta, f)
    s = np.sign(d)
    at_stop = (np.abs(theta) >= js.max_deg - _TOL) & (s * theta > 0)
    mfs, _ = friction_limits_nmm(js, normal)
    limit = static_limit_nmm(js, theta, mfs, s, f)
    return (np.abs(d) > limit * (1 + _TOL) + _TOL) & ~at_stop & valid, m_t, normal


def theta_from_ramps(js: JointSet, chains: Sequence[int], theta_deg: np.ndarray,
                     start_g: np.ndarray, end_g: np.ndarray, *, step_g: float = 1.0
                     ) -> StepResult:
    """Follow one straight tension ramp per chain, slowly, from settled angles.

    The same result, bit for bit, as ``theta_from_history(js_c, [start_c, end_c],
    theta0_deg=theta_c, step_g=step_g)`` for every chain ``c`` on its own (module docstring).

    Parameters
    ----------
    js : JointSet
        The joints of every chain, chain by chain (as
        :func:`~bendmap.twin.joints.joint_set_from_params` flattens them), shape (J,).
    chains : sequence of int
        Number of joints of each chain (C chains, adding up to J).
    theta_deg : array (J,)
        Settled joint angles at the start of the ramps [deg].
    start_g, end_g : arrays (C, 2)
        ``(tl_g, ts_g)`` at the start and the end of each chain's ramp [gf].
    step_g : float
        Largest tension increment [gf].

    Returns
    -------
    StepResult
        The state after the last increment of every ramp: angles, slipped flags of that
        increment, tendon moment and normal force, shape (J,) each.
    """
    start = np.asarray(start_g, float)
    end = np.asarray(end_g, float)
    theta = np.array(theta_deg, float)
    _check_ramps(js, chains, theta, start, end, step_g)
    sizes = np.asarray(chains, dtype=np.int64)
    owner = np.repeat(np.arange(len(sizes)), sizes)
    first_joint = np.concatenate(([0], np.cumsum(sizes)[:-1]))
    k = increments_of_ramps(start, end, step_g)
    rising = (end[:, 1] >= start[:, 1])[owner]
    if js.overshoot == 0 and compiled():  # the same numbers, compiled
        theta, slipped = theta_from_ramps_compiled(js, sizes, theta, start, end, k)
        return _ends(js, theta, slipped, start, end, k, owner, rising)
    done = np.zeros(len(sizes), np.int64)
    slipped = np.zeros(len(js), bool)
    most = max(_MIN_WINDOW, _WINDOW_CELLS // len(js))
    width = _MIN_WINDOW
    while (done < k).any():
        rows = np.arange(1, width + 1)[:, None]
        i = np.minimum(done + rows, k)  # (W, C): the increments of the window, clipped
        valid = (done + rows <= k)[:, owner]
        tl, ts = _tensions(start, end, i, k)
        move, m_t, normal = _first_slips(js, theta, tl[:, owner], ts[:, owner], rising, valid)
        chain_move = (move.any(axis=1, keepdims=True) if len(sizes) == 1
                      else np.logical_or.reduceat(move, first_joint, axis=1))  # (W, C)
        event = np.any(chain_move, axis=0, keepdims=False).astype(bool)
        first = np.where(event, chain_move.argmax(axis=0), 0)
        # next window: twice the longest gap to an event just seen, or twice this one
        width = min(most, max(_MIN_WINDOW, 2 * (int(first.max()) + 1) if event.any()
                              else 2 * width))
        before = done
        done = np.where(event, done + first + 1, np.minimum(done + len(rows), k))
        finished_now: np.ndarray = (done == k) & (before < k)
        slipped &= ~finished_now[owner]
        if event.any():
            at = (first[owner], np.arange(len(js)))  # the increment settled per chain
            new, slip = settle(js, theta, m_t[at], normal[at])
            ev = event[owner]
            theta = np.where(ev, new, theta)
            slipped = np.where(ev & finished_now[owner], slip, slipped)
    return _ends(js, theta, slipped, start, end, k, owner, rising)


def _ends(js: JointSet, theta: np.ndarray, slipped: np.ndarray, start: np.ndarray,
          end: np.ndarray, k: np.ndarray, owner: np.ndarray, rising: np.ndarray) -> StepResult:
    """The state after the last increment: the loads there beside the angles and flags."""
    tl_end, ts_end = _tensions(start, end, k[None, :], k)
    m_t, normal = joint_loads(js, tl_end[0, owner], ts_end[0, owner], rising)
    return StepResult(theta, slipped, m_t, normal)
