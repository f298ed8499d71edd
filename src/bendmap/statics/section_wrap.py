"""The calibration-wrap correction of the composed multi-section map (``docs/multisection.md``).

A section's unit maps are functions of the pair at the section's *entry*, calibrated with the
section driven alone from rest: by the time a distal unit of the section slips, the units
proximal to it (inside the section) have bent, and the tendons' capstan losses over that wrap
lower the pair the unit itself carries (the larger tendon, hauled in, loses tension towards the
anchor; the smaller, paid out, gains). So a distal unit's observed onset, in entry tensions, sits
above the onset it would have with its in-section neighbours straight, and more so at high T_l
where they bend more before it (on the twin's four sections: the distal unit's onset ratio
``T_s / T_l`` at the entry climbs over the levels, 1.49-1.70 on s3; taken at the joint it is
flat, 1.42-1.50).

The composed map without this correction assumes the in-section wrap proximal of a joint is the
one of the calibration (``exp(-mu (h - c) w)`` only corrects a pair's direction). In a robot
being inserted the section's proximal joints are often still in the channel (straight), or held
by other sections' tendons, so the wrap differs and the map puts a joint in its dead band where
it slips. With ``calibration_wrap`` on, the pair at a joint is taken from the entry to the joint
with the wrap the map predicts *now* (``w``), and back to an entry pair with the wrap the
calibration had at that pair (``w_cal``: the sum of the section's proximal units' bending-map
angles at the pair, in rad):

    hi' = hi exp(mu (w_cal - w)),  lo' = lo exp(-mu (w_cal - w))

(``hi``, ``lo`` the larger and smaller tension of the equivalent pair at the entry), iterated
``N_ITER`` times from ``w_cal`` at ``(lo, hi)`` (the calibration wrap depends on the pair it
gives). Where the section bends as in its calibration, ``w_cal = w`` and nothing changes. The
only parameter is the map's fitted capstan ``mu``.

Units: tensions [gf], wraps [rad].
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from bendmap.statics.section_pass import unit_theta
from bendmap.statics.unitmap import UnitMap

Floats = NDArray[np.float64]

__all__ = ["N_ITER", "calibration_wrap_rad", "pair_at_calibration_wrap"]

#: Fixed-point iterations of the calibration wrap (it depends on the pair it corrects).
N_ITER = 2
_DEG = np.pi / 180.0


def calibration_wrap_rad(proximal: Sequence[UnitMap], lo: Floats, hi: Floats) -> Floats:
    """The in-section wrap [rad] (Q,) proximal of a joint in its section's calibration at the
    entry pair ``lo`` = the smaller, ``hi`` = the larger tension (Q,) [gf]: the sum of the
    bending-map angles of the section's units ``proximal`` of it (0 where a map has no answer)."""
    w = np.zeros(np.shape(lo))
    for um in proximal:
        w = w + np.abs(np.nan_to_num(unit_theta(um, lo, hi))) * _DEG
    return w


def pair_at_calibration_wrap(proximal: Sequence[UnitMap], mu: float, ts_eq: Floats,
                             tl_eq: Floats, w_rad: Floats, n_iter: int = N_ITER
                             ) -> tuple[Floats, Floats]:
    """The equivalent pair ``(ts_eq, tl_eq)`` (Q,) [gf] at a section's entry, moved from the
    in-section wrap ``w_rad`` (Q,) [rad] proximal of the joint to the calibration's
    (:func:`calibration_wrap_rad`; module docstring). The side (which tendon is larger) is
    kept; a joint with no section unit proximal of it (the section's entry) is unchanged."""
    if not proximal:
        return ts_eq, tl_eq
    pos = ts_eq >= tl_eq
    hi0, lo0 = np.maximum(ts_eq, tl_eq), np.minimum(ts_eq, tl_eq)
    hi, lo = hi0, lo0
    for _ in range(n_iter):  # one factor, exactly 1 where w_cal = w
        f = np.exp(mu * (calibration_wrap_rad(proximal, lo, hi) - w_rad))
        hi, lo = hi0 * f, lo0 / f
    return np.where(pos, hi, lo), np.where(pos, lo, hi)
