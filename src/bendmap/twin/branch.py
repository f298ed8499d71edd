"""The bending branch of a slow T_s ramp from the relaxed state, computed event by event.

Under a monotone ramp of T_s at fixed T_l every joint of the twin sticks until its static
limit is reached, then slips and lands (:func:`bendmap.twin.model.settle`): the branch is a
staircase. Instead of stepping T_s, this module jumps from one slip event to the next (the
T_s of the next breakaway is the root of a linear equation), which is exact and fast, and
is what the calibration evaluates.

Definitions used by the calibration and the reports:

- *onset* T_s: the T_s of the first slip (the "actual bending" of Tables 1-3);
- *theta after bending*: where that first slip lands;
- *T_s at theta* on the bending branch: the mid-line of the staircase, i.e. linear
  interpolation through the tread midpoints ``((T_s,k + T_s,k+1)/2, theta_k+1)``; this is
  what a polynomial fitted to the staircase (the paper's map) returns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.errors import InfeasibleError
from bendmap.naming import N_PER_G
from bendmap.twin.joints import JointSet
from bendmap.twin.model import (
    _land,
    friction_limits_nmm,
    joint_loads,
    rod_moment_nmm,
    seat_factor,
    seat_factor_from_antagonist,
    wedge_moment_nmm,
)

__all__ = ["BendEvents", "bend_events", "ts_at_theta_from_events"]


@dataclass(frozen=True)
class BendEvents:
    """Slip events of each joint: ``ts_g[j, k]`` [gf] and landing ``theta_deg[j, k]`` [deg].

    Unused slots (after the joint reached the stop or ``theta_max_deg``) are NaN.
    """

    ts_g: np.ndarray
    theta_deg: np.ndarray
    tl_g: np.ndarray

    @property
    def onset_ts_g(self) -> np.ndarray:
        """T_s of the first slip of every joint [gf], shape (J,)."""
        return self.ts_g[:, 0]

    @property
    def theta_after_deg(self) -> np.ndarray:
        """Landing angle of the first slip [deg], shape (J,)."""
        return self.theta_deg[:, 0]


def _breakaway_ts(js: JointSet, theta: np.ndarray, tl: np.ndarray) -> np.ndarray:
    """T_s [gf] at which a joint stuck at ``theta`` reaches its static limit (ramp up;
    ``b M_f,max`` before its first slip, :func:`~bendmap.twin.model.breakaway_limit_nmm`)."""
    f = (1.0 - js.loss) ** js.depth
    seat = seat_factor_from_antagonist(js, N_PER_G * tl / f)  # T_a = T_l at the joint
    md = rod_moment_nmm(js, theta, seat) + wedge_moment_nmm(js, theta, seat)
    fric, pre = js.fric_mm, js.preload_nmm
    if js.breaks_loose:
        b = np.where(theta == 0, js.breakaway, 1.0)
        fric, pre = b * fric, b * pre
    num = md + pre + N_PER_G * tl / f * (js.arm_mm + fric)
    return num / (N_PER_G * f * (js.arm_mm - fric))


def bend_events(js: JointSet, tl_g: np.ndarray, *, theta_max_deg: float | None = None,
                min_step_g: float = 1.0, max_events: int = 4000) -> BendEvents:
    """Slip events of a slow T_s ramp from ``T_s = T_l`` (relaxed, straight) per joint.

    Parameters
    ----------
    js : JointSet
        The joints (J,).
    tl_g : array (J,)
        T_l of each joint's ramp [gf].
    theta_max_deg : float, optional
        Stop following a joint once it lands at or beyond this angle (default: the stop).
    min_step_g : float
        Smallest T_s advance between events [gf], the resolution of a real ramp; it keeps
        the event count finite when kinetic and static friction are equal.
    """
    tl = np.broadcast_to(np.asarray(tl_g, float), (len(js),)).copy()
    top = js.max_deg if theta_max_deg is None else min(theta_max_deg, js.max_deg)
    theta = np.zeros(len(js))
    last = tl.copy()
    ts_out: list[np.ndarray] = []
    th_out: list[np.ndarray] = []
    active = np.ones(len(js), bool)
    for _ in range(max_events):
        ts = np.maximum(_breakaway_ts(js, theta, tl), last + (min_step_g if ts_out else 1e-6))
        m_t, normal = joint_loads(js, tl, ts)
        _, mfk = friction_limits_nmm(js, normal)
        new = _land(js, theta, m_t, mfk, np.ones(len(js)), seat_factor(js, m_t, normal))
        new = np.maximum(new, theta)
        ts_out.append(np.where(active, ts, np.nan))
        th_out.append(np.where(active, new, np.nan))
        theta, last = new, ts
        active &= (new < top - 1e-9)
        if not active.any():
            break
    return BendEvents(np.column_stack(ts_out), np.column_stack(th_out), tl)


def ts_at_theta_from_events(ev: BendEvents, theta_deg: np.ndarray, *,
                            extrapolate: bool = False) -> np.ndarray:
    """T_s [gf] at which each joint's bending branch (staircase mid-line) reaches theta.

    Raises :class:`InfeasibleError` for an angle below the first landing (the joint jumps
    over it) unless ``extrapolate`` (then NaN is returned there).
    """
    target = np.broadcast_to(np.asarray(theta_deg, float), (ev.ts_g.shape[0],))
    out = np.empty(len(target))
    for j, th_t in enumerate(target):
        ts = ev.ts_g[j][np.isfinite(ev.ts_g[j])]
        th = ev.theta_deg[j][: len(ts)]
        mid_ts = np.append(0.5 * (ts[:-1] + ts[1:]), ts[-1])
        if th_t < th[0] or th_t > th[-1]:
            if not extrapolate:
                raise InfeasibleError(
                    f"theta {th_t:g} deg is outside the bending branch {th[0]:.2f}.."
                    f"{th[-1]:.2f} deg at T_l {ev.tl_g[j]:g} g", reason="theta_range")
            out[j] = np.nan
            continue
        out[j] = np.interp(th_t, th, mid_ts)
    return out
