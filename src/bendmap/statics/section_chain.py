"""The numerical core of :class:`bendmap.statics.sections.SectionsMap`: the composed chain.

A :class:`SectionChain` holds, once, what every query needs (the unit maps in joint order, the
arms, the section of every joint, plain-Python copies of the per-level bounds). Two paths
evaluate the same composed model (``docs/multisection.md``):

- :func:`theta_from_chain`: batched forward, (Q, S) tensions -> (Q, J) angles, one pass at
  the tendons' motion directions on the in-use ramp from ``T_s = T_l``
  (:func:`ramp_directions`, from the tensions alone), every pair at its section's entry and,
  inside the section, scaled from the calibration's pattern to its direction
  (:mod:`bendmap.statics.section_pass`).
- :func:`~bendmap.statics.section_chain_scalar.forward_jacobian_scalar`
  (:mod:`bendmap.statics.section_chain_scalar`): one query in plain Python (no numpy call per
  joint), with the exact derivatives of every section's bend with respect to every section's
  T_s. The inverse's Newton iteration runs on it.

Joints are numbered distal first; the passes run from the base outward (a joint needs only
the angles proximal to it). Units: tensions [gf], angles [deg], wraps [rad].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from bendmap.errors import DataError
from bendmap.statics.section_pass import theta_from_pass
from bendmap.statics.section_wrap import pair_at_calibration_wrap
from bendmap.statics.unitmap import UnitMap

Floats = NDArray[np.float64]

__all__ = ["SectionChain", "ramp_directions", "theta_from_chain", "theta_jacobian_from_chain"]


@dataclass(frozen=True)
class _UnitTables:
    """Plain-Python per-level bounds of one unit map (the scalar path)."""

    levels: list[float]
    inv_dtl: list[float]
    ts_onset: list[float]
    onset: list[float]
    max: list[float]
    rest: list[float]


def _tables_of(um: UnitMap) -> _UnitTables:
    lv = um.levels_g.tolist()
    return _UnitTables(lv, (1.0 / np.diff(um.levels_g)).tolist(), um.ts_onset_g.tolist(),
                       um.theta_onset_deg.tolist(),
                       um.theta_max_deg.tolist(), um.theta_rest_deg.tolist())


@dataclass(frozen=True, eq=False)
class SectionChain:
    """Unit maps of every section (distal first), arms [mm] and the capstan ``mu`` [-].

    ``calibration_wrap``: take every joint's pair at its section's calibration wrap
    (:mod:`bendmap.statics.section_wrap`; the forward only); ``full_units``: every section's
    whole unit list when ``units`` holds only the distal units of some (a chain of the joints
    outside a channel), so that the calibration wrap counts the units inside too.
    ``onset_shift``: every joint's equivalent pair spread by ``(1 + s, 1 - s)`` (larger,
    smaller tension; after the calibration wrap): a joint slips earlier for ``s > 0``, later
    for ``s < 0``, as with less or more friction (a planner's perturbation; forward only).
    """

    units: tuple[tuple[UnitMap, ...], ...]
    arm_mm: tuple[float, ...]
    mu: float
    calibration_wrap: bool = False
    full_units: tuple[tuple[UnitMap, ...], ...] | None = None
    onset_shift: float = 0.0
    section_of_joint: tuple[int, ...] = field(init=False)
    starts: tuple[int, ...] = field(init=False)
    _tables: tuple[_UnitTables, ...] = field(init=False, repr=False)
    _proximal: tuple[tuple[UnitMap, ...], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        full = self.units if self.full_units is None else self.full_units
        if len(full) < len(self.units) or any(len(f) < len(u) for f, u in
                                              zip(full, self.units, strict=False)):
            raise DataError("SectionChain: full_units must hold every section's whole unit list")
        object.__setattr__(self, "_proximal", tuple(tuple(full[j][i + 1:]) for j, u in
                                                    enumerate(self.units) for i in range(len(u))))
        sec = tuple(j for j, u in enumerate(self.units) for _ in u)
        object.__setattr__(self, "section_of_joint", sec)
        object.__setattr__(self, "starts", tuple(np.cumsum((0,) + tuple(
            len(u) for u in self.units))[:-1].tolist()))
        object.__setattr__(self, "_tables", tuple(_tables_of(um) for u in self.units
                                                  for um in u))

    @property
    def n_sections(self) -> int:
        return len(self.units)

    @property
    def n_joints(self) -> int:
        return len(self.section_of_joint)

    def joint_maps(self) -> tuple[UnitMap, ...]:
        """The unit map of every joint, distal first."""
        return tuple(um for u in self.units for um in u)


# ----- batched ---------------------------------------------------------------------------
def ramp_directions(chain: SectionChain, tl: Floats, ts: Floats) -> Floats:
    """Direction ``h`` (Q, S) of every pair's T_s tendon (+1 hauled in, -1 paid out, 0 at
    rest; its T_l tendon the other way) on the in-use ramp from ``T_s = T_l`` to ``ts`` (Q, S)
    [gf]: the sign of the change of its path's bend, taken as the units' share of the moment
    change ``h_i = sign(sum_{k >= i} n_k D_k)``, ``D_k = sum_{i' <= k} a_i' (T_s,i' - T_l,i')``
    (every moment grows in proportion along the ramp). From the tensions alone: one pass."""
    arm = np.asarray(chain.arm_mm, float)
    n = np.array([len(u) for u in chain.units], float)
    d = np.cumsum(arm * (ts - tl), axis=1) * n
    return np.sign(np.cumsum(d[:, ::-1], axis=1)[:, ::-1])


def _passes(chain: SectionChain, tl: Floats, ts: Floats, jacobian: bool
            ) -> tuple[Floats, Floats]:
    """Angles (Q, J) and d theta / d T_s (Q, J, S, or (Q, J, 0) without ``jacobian``) at
    the ramp's tendon directions (:func:`ramp_directions`)."""
    args = (chain.joint_maps(), chain.section_of_joint, chain.arm_mm, chain.mu)
    hook = None
    if chain.calibration_wrap or chain.onset_shift:
        prox, mu, wrap, s = chain._proximal, chain.mu, chain.calibration_wrap, chain.onset_shift

        def hook(m: int, ts_eq: Floats, tl_eq: Floats, w: Floats) -> tuple[Floats, Floats]:
            if wrap:
                ts_eq, tl_eq = pair_at_calibration_wrap(prox[m], mu, ts_eq, tl_eq, w)
            if not s:
                return ts_eq, tl_eq
            pos = ts_eq >= tl_eq
            return (np.where(pos, ts_eq * (1 + s), ts_eq * (1 - s)),
                    np.where(pos, tl_eq * (1 - s), tl_eq * (1 + s)))

    return theta_from_pass(*args, tl, ts, ramp_directions(chain, tl, ts), jacobian, hook)


def theta_from_chain(chain: SectionChain, tl: Floats, ts: Floats) -> Floats:
    """Every joint's angle [deg] (Q, J) at tensions ``tl``, ``ts`` (Q, S) [gf]; NaN where a
    joint's equivalent pair is outside its section's calibrated levels."""
    return _passes(chain, tl, ts, False)[0]


def theta_jacobian_from_chain(chain: SectionChain, tl: Floats, ts: Floats
                              ) -> tuple[Floats, Floats, Floats]:
    """:func:`theta_from_chain` with the exact Jacobian: angles (Q, J) [deg], section bends
    (Q, S) [deg] and d bend / d T_s (Q, S, S) [deg/gf] (the scalar path's, batched)."""
    theta, dtheta = _passes(chain, tl, ts, True)
    starts = np.asarray(chain.starts)
    return theta, np.add.reduceat(theta, starts, axis=1), np.add.reduceat(dtheta, starts, axis=1)
