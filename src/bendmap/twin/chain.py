"""Chains of units under a loading history: quasi-static stepping of many joints at once.

The tendons run through every unit and are anchored in the distal one, so every joint of a
chain carries the same tendon pair: the tendon moment ``a (T_s - T_l)`` and the normal force
``T_s + T_l`` (up to the tension loss per unit passed, :func:`bendmap.twin.model.joint_loads`).
The joints therefore interact only through the tendon tensions; each one follows its own
stick-slip history. The loading history is followed in increments no larger than
``step_g``, each resolved by :func:`bendmap.twin.model.settle`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from bendmap.errors import DataError
from bendmap.twin.joints import JointSet
from bendmap.twin.model import joint_loads, settle

__all__ = ["StepResult", "step_joints", "theta_from_history", "step_load_theta_deg"]


@dataclass(frozen=True)
class StepResult:
    """State after one increment: angles [deg], slipped flags, tendon moment [N mm] and
    normal force [N] of every joint (shape ``(J,)`` each)."""

    theta_deg: np.ndarray
    slipped: np.ndarray
    m_t: np.ndarray
    normal_n: np.ndarray


def step_joints(js: JointSet, theta_deg: np.ndarray, tl_g: np.ndarray, ts_g: np.ndarray,
                ts_rising: np.ndarray | bool = True) -> StepResult:
    """Apply the tensions ``(tl_g, ts_g)`` (per joint) and let every joint settle."""
    m_t, normal = joint_loads(js, tl_g, ts_g, ts_rising)
    theta, slipped = settle(js, theta_deg, m_t, normal)
    return StepResult(theta, slipped, m_t, normal)


def theta_from_history(js: JointSet, history: np.ndarray, *, theta0_deg: np.ndarray | None = None,
                       step_g: float = 1.0) -> StepResult:
    """Follow a loading history ``[(tl_g, ts_g), ...]`` slowly from ``theta0`` (straight).

    Consecutive points are joined by straight segments cut into increments of at most
    ``step_g`` in both tensions. Every joint of ``js`` sees the same history.

    Parameters
    ----------
    js : JointSet
    history : array (K, 2)
        Tension points [gf]; the first is the start state.
    theta0_deg : array (J,), optional
        Joint angles at the first point (default: straight, relaxed).
    step_g : float
        Largest tension increment [gf].
    """
    h = np.asarray(history, float)
    if h.ndim != 2 or h.shape[1] != 2 or len(h) < 1:
        raise DataError(f"loading history must be a (K, 2) array of (tl_g, ts_g), got shape "
                        f"{h.shape}")
    if (h < 0).any() or not np.isfinite(h).all():
        raise DataError("loading history: tensions must be finite and >= 0 g")
    if step_g <= 0:
        raise DataError(f"step_g must be > 0, got {step_g!r}")
    if theta0_deg is None:  # relaxed start: settle at the first point
        res = step_joints(js, np.zeros(len(js)), np.full(len(js), h[0, 0]),
                          np.full(len(js), h[0, 1]))
    else:  # continue from a settled state
        m_t, normal = joint_loads(js, np.full(len(js), h[0, 0]), np.full(len(js), h[0, 1]))
        res = StepResult(np.asarray(theta0_deg, float), np.zeros(len(js), bool), m_t, normal)
    for (tl0, ts0), (tl1, ts1) in zip(h[:-1], h[1:], strict=True):
        k = max(1, int(np.ceil(max(abs(tl1 - tl0), abs(ts1 - ts0)) / step_g)))
        rising = ts1 >= ts0
        for f in np.arange(1, k + 1) / k:
            tl = np.full(len(js), tl0 + f * (tl1 - tl0))
            ts = np.full(len(js), ts0 + f * (ts1 - ts0))
            res = step_joints(js, res.theta_deg, tl, ts, rising)
    return res


def step_load_theta_deg(js: JointSet, tl_g: float, ts_g: float, *,
                        overshoot: float = 1.0) -> StepResult:
    """Joint angles after a step load, as in the paper's Ansys Motion runs (Section 3.2).

    The chain rests straight under ``T_s = T_l``; then ``T_s`` jumps to ``ts_g`` at once.
    A joint that breaks away slides with kinetic friction and, with no damping
    (``overshoot = 1``), runs on until the work of the net moment is spent (energy balance)
    before it sticks: it overshoots the quasi-static equilibrium.
    """
    dyn = replace(js, overshoot=float(overshoot))
    start = step_joints(dyn, np.zeros(len(js)), np.full(len(js), tl_g), np.full(len(js), tl_g))
    return step_joints(dyn, start.theta_deg, np.full(len(js), tl_g), np.full(len(js), ts_g))
