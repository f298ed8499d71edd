"""The joints of the twin's simulated chains as flat parameter arrays (:class:`JointSet`),
built from the twin's parameters (:func:`joint_set_from_params`): per joint its friction arm
and preload, the rod clearance, engagement, stiffness and wedging, its depth in the chain and
its seating; the scatter multipliers of :mod:`bendmap.twin.noise` applied.

The physics that works on them (Eq. 1 and Eq. 2) is in :mod:`bendmap.twin.model`. Moments
[N mm], forces [N], angles [deg].
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.naming import N_PER_G
from bendmap.twin.params import POSITIONS, TwinParams

__all__ = ["JointSet", "joint_set_from_params", "positions_of_chain"]


@dataclass(frozen=True)
class JointSet:
    """Per-joint parameter arrays (each shape ``(J,)``, read-only).

    ``fric_mm`` is the static friction arm ``mu_s * rho`` [mm], ``preload_nmm`` the static
    preload moment [N mm], ``kinetic`` the kinetic/static ratio, ``clear_deg``/``engage_deg``
    the rod clearance and engagement width [deg], ``rod_k`` the rod stiffness [N mm/deg],
    ``wedge_phi`` the angle past the clearance where the rods start to wedge [deg] and
    ``wedge_k`` the growth of the wedging moment [N mm/deg],
    ``depth`` the number of units between the joint and the proximal end (0 = proximal),
    ``seat_ratio`` the extra rod stiffness of an unseated joint [-] (0: no seating).
    Scalars: ``arm_mm``, ``max_deg``, ``loss`` (per unit), ``overshoot``, ``seat_n`` the
    antagonist tension over which the joint seats [N], ``breakaway`` the break-loose ratio
    ``b >= 1`` of a joint before its first slip [-] (1: off).
    """

    fric_mm: np.ndarray
    preload_nmm: np.ndarray
    kinetic: np.ndarray
    clear_deg: np.ndarray
    engage_deg: np.ndarray
    rod_k: np.ndarray
    wedge_phi: np.ndarray
    wedge_k: np.ndarray
    depth: np.ndarray
    arm_mm: float
    max_deg: float
    loss: float
    overshoot: float
    seat_ratio: np.ndarray | float = 0.0
    seat_n: float = 1.0
    breakaway: float = 1.0

    def __post_init__(self) -> None:
        n = len(self.fric_mm)
        for name in ("fric_mm", "preload_nmm", "kinetic", "clear_deg", "engage_deg", "rod_k",
                     "wedge_phi", "wedge_k", "depth", "seat_ratio"):
            a = np.array(np.broadcast_to(np.asarray(getattr(self, name), float), (n,)))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def __len__(self) -> int:
        return len(self.fric_mm)

    @property
    def seating(self) -> bool:
        """Whether any joint has rod seating (``seat_ratio != 0``)."""
        return bool(np.any(self.seat_ratio != 0))

    @property
    def breaks_loose(self) -> bool:
        """Whether a joint at rest breaks loose above ``M_f,max`` (``breakaway != 1``)."""
        return self.breakaway != 1.0


def positions_of_chain(n_units: int) -> list[str]:
    """The :data:`~bendmap.twin.params.POSITIONS` key of each joint, distal first."""
    if n_units == 1:
        return ["unit"]
    if n_units == 2:
        return ["distal_2", "proximal_2"]
    return ["distal_3", *(["middle_3"] * (n_units - 2)), "proximal_3"]


def joint_set_from_params(p: TwinParams, chains: list[int], *,
                          friction_mult: np.ndarray | None = None,
                          rod_mult: np.ndarray | None = None,
                          clearance_mult: np.ndarray | None = None) -> JointSet:
    """The joints of several chains, flattened chain by chain, distal first.

    Parameters
    ----------
    p : TwinParams
    chains : list of int
        Number of units of each simulated chain.
    friction_mult, rod_mult, clearance_mult : array (J,), optional
        Trial-to-trial scatter multipliers per joint (:mod:`bendmap.twin.noise`).
    """
    pos: list[int] = []
    depth: list[int] = []
    for n in chains:
        pos += [POSITIONS.index(name) for name in positions_of_chain(n)]
        depth += list(range(n - 1, -1, -1))
    idx = np.asarray(pos, dtype=int)
    fs = np.asarray(p.friction_scale)[idx]
    rs = np.asarray(p.rod_scale)[idx]
    ss = np.asarray(p.wedge_scale)[idx]
    seat = p.seat_ratio * np.asarray(p.seat_scale)[idx]
    one = np.ones(len(idx))
    fm = one if friction_mult is None else np.asarray(friction_mult, float)
    rm = one if rod_mult is None else np.asarray(rod_mult, float)
    cm = one if clearance_mult is None else np.asarray(clearance_mult, float)
    return JointSet(
        fric_mm=p.mu_static * p.friction_radius_mm * fs * fm,
        preload_nmm=p.preload_nmm * fs * fm,
        kinetic=p.kinetic_ratio * one,
        clear_deg=p.clearance_deg * cm,
        engage_deg=p.engage_deg * one,
        rod_k=p.rod_k_nmm_per_deg * rs * rm,
        wedge_phi=(p.engage_deg + p.wedge_deg) * one,
        wedge_k=p.wedge_k_nmm_per_deg * ss * rs * rm,
        depth=np.asarray(depth, float),
        arm_mm=p.arm_mm, max_deg=p.max_bend_deg, loss=p.tension_loss_per_unit,
        overshoot=p.overshoot, seat_ratio=seat, seat_n=p.seat_g * N_PER_G,
        breakaway=p.breakaway_ratio,
    )
