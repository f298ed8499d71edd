"""The joint physics of the twin: Eq. 1 (friction regimes) and Eq. 2 (equilibrium), vectorised.

One ball-socket joint carries the tendon moment ``M_t = a (T_s - T_l)`` and the normal force
``N = T_s + T_l``. Its equilibrium (Eq. 2) is ``M_t = M_d(theta) + M_f`` with the rod moment
``M_d`` (zero inside the rod-hole clearance, engaging gradually after it) and the friction
moment ``M_f``. The joint sticks while ``|M_t - M_d| <= M_f,max = mu_s rho N + m_0`` (Eq. 1,
static); when the limit is exceeded it slides (dynamic) with kinetic friction ``k M_f,max``
and lands where the kinetic equilibrium (plus an optional dynamic overshoot) puts it; at
``|theta| = theta_max`` the mechanical stop takes the excess. Past ``wedge_phi`` the rods
wedge in their holes: a rod-hole friction moment ``M_w(theta)`` adds to the limit against
bending further (outward), not against turning back. With rod seating, the whole rod moment
(rods and wedging) is ``(1 + s exp(-T_a / T_seat))`` times its seated value, where ``T_a`` is
the antagonist (lower) tendon tension at the joint (:func:`seat_factor`). With break-loose
friction, a joint still at rest where the trial put it (``theta = 0`` exactly: every slip
lands it at ``|theta| >= theta_c > 0``) sticks up to ``b M_f,max`` (:func:`breakaway_limit_nmm`).

Every function works on arrays of joints (shape ``(J,)``) held in a
:class:`~bendmap.twin.joints.JointSet` (:mod:`bendmap.twin.joints`), so many joints of many
simultaneous simulations are advanced together. Moments [N mm], forces
[N], angles [deg], tensions [gf].
"""

from __future__ import annotations

import numpy as np

from bendmap.naming import N_PER_G
from bendmap.twin.joints import JointSet

__all__ = ["REGIMES", "rod_moment_nmm", "rod_energy_nmm",
           "wedge_moment_nmm", "theta_from_rod_moment", "joint_loads", "friction_limits_nmm",
           "breakaway_limit_nmm", "static_limit_nmm", "seat_factor", "seat_factor_from_antagonist",
           "settle", "regimes_from_state"]

#: Friction regime names (Eq. 1), plus the mechanical stop.
REGIMES: tuple[str, ...] = ("static", "quasi-static", "sliding", "stop")
_TOL = 1e-9


def seat_factor_from_antagonist(js: JointSet, t_a_n: np.ndarray) -> np.ndarray | None:
    """Rod-moment factor ``1 + s exp(-T_a / T_seat)`` for an antagonist tension ``T_a`` [N]
    (None when no joint has seating: factor 1)."""
    if not js.seating:
        return None
    return 1.0 + js.seat_ratio * np.exp(-np.maximum(t_a_n, 0.0) / js.seat_n)


def seat_factor(js: JointSet, m_t: np.ndarray, normal_n: np.ndarray) -> np.ndarray | None:
    """:func:`seat_factor_from_antagonist` at the joint loads: ``T_a = (N - |M_t| / a) / 2``,
    the lower of the two tendon tensions [N] (it presses the joint home)."""
    if not js.seating:
        return None
    return seat_factor_from_antagonist(js, 0.5 * (normal_n - np.abs(m_t) / js.arm_mm))


def _scaled(m: np.ndarray, factor: np.ndarray | None) -> np.ndarray:
    return m if factor is None else factor * m


def rod_moment_nmm(js: JointSet, theta_deg: np.ndarray,
                   factor: np.ndarray | None = None) -> np.ndarray:
    """Rod moment ``M_d`` [N mm] at joint angles ``theta_deg`` (odd in theta), times the
    seating ``factor`` (:func:`seat_factor`; None: seated)."""
    th = np.asarray(theta_deg, float)
    phi = np.maximum(np.abs(th) - js.clear_deg, 0.0)
    w = js.engage_deg
    ws = np.where(w > 0, w, 1.0)
    m = np.where(phi < w, js.rod_k * phi**2 / (2 * ws), js.rod_k * (phi - w / 2))
    return _scaled(np.sign(th) * m, factor)


def wedge_moment_nmm(js: JointSet, theta_deg: np.ndarray,
                     factor: np.ndarray | None = None) -> np.ndarray:
    """Rod-hole friction moment ``M_w >= 0`` resisting further bending [N mm] (times the
    seating ``factor``)."""
    phi = np.maximum(np.abs(np.asarray(theta_deg, float)) - js.clear_deg, 0.0)
    return _scaled(js.wedge_k * np.maximum(phi - js.wedge_phi, 0.0), factor)


def rod_energy_nmm(js: JointSet, theta_deg: np.ndarray, wedge: np.ndarray | bool = False,
                   factor: np.ndarray | None = None) -> np.ndarray:
    """Integral of ``M_d`` (plus ``M_w`` where ``wedge``) from 0 to theta [N mm deg]."""
    phi = np.maximum(np.abs(np.asarray(theta_deg, float)) - js.clear_deg, 0.0)
    w = js.engage_deg
    ws = np.where(w > 0, w, 1.0)
    inner = js.rod_k * phi**3 / (6 * ws)
    outer = js.rod_k * (w**2 / 6 + ((phi - w / 2) ** 2 - w**2 / 4) / 2)
    second = np.where(wedge, js.wedge_k * np.maximum(phi - js.wedge_phi, 0.0) ** 2 / 2, 0.0)
    return _scaled(np.where(phi < w, inner, outer) + second, factor)


def theta_from_rod_moment(js: JointSet, m_nmm: np.ndarray, theta_deg: np.ndarray,
                          wedge: np.ndarray | bool = False,
                          factor: np.ndarray | None = None) -> np.ndarray:
    """The angle [deg] where ``M_d`` (plus ``M_w`` where ``wedge``), times the seating
    ``factor``, equals ``m_nmm``.

    Where ``m = 0`` any angle inside the clearance band balances; the joint stays at
    ``theta_deg`` clipped into the band.
    """
    m = np.asarray(m_nmm, float)
    m = m if factor is None else m / factor
    am = np.abs(m)
    w = js.engage_deg
    knee = js.rod_k * w / 2
    phi = np.where(am < knee, np.sqrt(2 * w * am / js.rod_k), am / js.rod_k + w / 2)
    m2 = js.rod_k * (js.wedge_phi - w / 2)
    past = np.asarray(wedge) & (am > m2)
    phi = np.where(past, js.wedge_phi + (am - m2) / (js.rod_k + js.wedge_k), phi)
    inside = np.clip(theta_deg, -js.clear_deg, js.clear_deg)
    return np.where(m != 0, np.sign(m) * (js.clear_deg + phi), inside)


def joint_loads(js: JointSet, tl_g: np.ndarray, ts_g: np.ndarray,
                ts_rising: np.ndarray | bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Tendon moment ``M_t`` [N mm] and normal force ``N`` [N] at every joint.

    With tension loss, the pulled tendon loses a fraction per unit towards the distal end
    and the held tendon gains it (the tendons slide), reversed when T_s falls.
    """
    tl = np.asarray(tl_g, float)
    ts = np.asarray(ts_g, float)
    if js.loss > 0:
        f = (1.0 - js.loss) ** js.depth
        f = np.where(ts_rising, f, 1.0 / f)
        ts, tl = ts * f, tl / f
    return js.arm_mm * (ts - tl) * N_PER_G, (ts + tl) * N_PER_G


def friction_limits_nmm(js: JointSet, normal_n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Static limit ``M_f,max`` and kinetic friction moment [N mm] for a normal force [N]."""
    mfs = js.fric_mm * normal_n + js.preload_nmm
    return mfs, js.kinetic * mfs


def _land(js: JointSet, theta: np.ndarray, m_t: np.ndarray, mfk: np.ndarray,
          s: np.ndarray, factor: np.ndarray | None = None) -> np.ndarray:
    """Where a joint sliding from ``theta`` in direction ``s`` comes to rest [deg].

    Bending further (outward) the rods wedge; turning back they do not, unless the joint
    crosses straight and bends the other way.
    """
    out = s * theta >= 0
    eq = theta_from_rod_moment(js, m_t - s * mfk, theta, out, factor)
    crossed = ~out & (eq * theta < 0)
    eq = np.where(crossed, theta_from_rod_moment(js, m_t - s * mfk, theta, True, factor), eq)
    out = out | crossed
    if js.overshoot > 0:
        drive = m_t - s * mfk
        e0 = rod_energy_nmm(js, theta, out, factor)
        lo, hi = eq.copy(), eq + s * 4 * js.max_deg
        for _ in range(40):
            mid = 0.5 * (lo + hi)
            work = drive * (mid - theta) - (rod_energy_nmm(js, mid, out, factor) - e0)
            ahead = work > 0  # kinetic energy left: the joint runs on past mid
            lo = np.where(ahead, mid, lo)
            hi = np.where(ahead, hi, mid)
        eq = eq + js.overshoot * (lo - eq)
    return np.clip(eq, -js.max_deg, js.max_deg)


def breakaway_limit_nmm(js: JointSet, theta_deg: np.ndarray, mfs: np.ndarray) -> np.ndarray:
    """The static friction limit [N mm]: ``b M_f,max`` for a joint still at rest where the
    trial started it, ``M_f,max`` (``mfs``, returned as it is when ``b = 1``) once it slipped.

    A trial starts every joint straight (``theta = 0``) and every slip lands a joint at
    ``|theta| >= theta_c > 0``, so ``theta == 0`` marks the joints that have not slipped yet.
    """
    if not js.breaks_loose:
        return mfs
    return np.where(np.asarray(theta_deg) == 0, js.breakaway * mfs, mfs)


def static_limit_nmm(js: JointSet, theta_deg: np.ndarray, mfs: np.ndarray,
                     direction: np.ndarray, factor: np.ndarray | None = None) -> np.ndarray:
    """The static limit against motion in ``direction`` (+1/-1): ``M_f,max`` (times the
    break-loose ratio before a joint's first slip, :func:`breakaway_limit_nmm`), plus the
    wedging moment (times the seating ``factor``) when that motion bends the joint further
    [N mm]."""
    outward = np.asarray(direction) * np.asarray(theta_deg) > 0
    base = breakaway_limit_nmm(js, theta_deg, mfs)
    return base + np.where(outward, wedge_moment_nmm(js, theta_deg, factor), 0.0)


def settle(js: JointSet, theta_deg: np.ndarray, m_t: np.ndarray, normal_n: np.ndarray,
           *, max_iter: int = 60) -> tuple[np.ndarray, np.ndarray]:
    """Resolve every slip under fixed loads; return ``(theta_deg, slipped)``.

    A joint whose out-of-balance moment ``M_t - M_d`` exceeds the static limit (and is not
    held by the stop) slides and lands (:func:`_land`); repeated until every joint sticks.
    """
    theta = np.array(theta_deg, float)
    slipped = np.zeros(len(theta), bool)
    mfs, mfk = friction_limits_nmm(js, normal_n)
    f = seat_factor(js, m_t, normal_n)
    for _ in range(max_iter):
        d = m_t - rod_moment_nmm(js, theta, f)
        s = np.sign(d)
        at_stop = (np.abs(theta) >= js.max_deg - _TOL) & (s * theta > 0)
        limit = static_limit_nmm(js, theta, mfs, s, f)
        move = (np.abs(d) > limit * (1 + _TOL) + _TOL) & ~at_stop
        if not move.any():
            break
        new = _land(js, theta, m_t, mfk, s, f)
        theta = np.where(move, new, theta)
        slipped |= move
    return theta, slipped


def regimes_from_state(js: JointSet, theta_deg: np.ndarray, m_t: np.ndarray,
                       normal_n: np.ndarray, slipped: np.ndarray) -> list[str]:
    """Eq. 1 regime of each joint: ``stop``, ``sliding`` (slid in the last increment),
    ``quasi-static`` (friction at its limit band, kinetic..static) or ``static``."""
    theta = np.asarray(theta_deg, float)
    f = seat_factor(js, m_t, normal_n)
    d = m_t - rod_moment_nmm(js, theta, f)
    mfs, mfk = friction_limits_nmm(js, normal_n)
    fk_dir = static_limit_nmm(js, theta, mfs, np.sign(d), f) - (mfs - mfk)
    out = []
    for th, di, fk, sl in zip(theta, d, fk_dir, slipped, strict=True):
        if abs(th) >= js.max_deg - 1e-6 and di * th > 0:
            out.append("stop")
        elif sl:
            out.append("sliding")
        elif abs(di) >= fk * (1 - 1e-6) and abs(di) > 0:
            out.append("quasi-static")
        else:
            out.append("static")
    return out
