"""``MultiSectionTwin``: the multi-section twin behind :class:`bendmap.robot.MultiSectionRobot`."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bendmap.errors import DataError
from bendmap.robot import RobotDescription, default_robot
from bendmap.sweeps.table import TENSION_RANGE_G
from bendmap.twin.multisection import (
    SectionJoints,
    SectionState,
    check_locate_g,
    check_refine_g,
    joints_from_description,
    move_sections,
    relaxed_state,
)
from bendmap.twin.noise import NOISE_FREE, NoiseModel, theta_readings_deg
from bendmap.twin.params import TwinParams
from bendmap.twin.propagation import PropagationParams

__all__ = ["MultiSectionTwin", "check_section_tensions", "TWIN_STEP_G"]

#: The tension increment the twin moves its tendons in by default [gf].
TWIN_STEP_G = 2.0


def check_section_tensions(values: Sequence[float] | float, n_sections: int, name: str
                           ) -> np.ndarray:
    """One tension per section [gf] (a single value is used for every section)."""
    v = np.atleast_1d(np.asarray(values, float))
    if v.ndim != 1 or len(v) not in (1, n_sections):
        raise DataError(f"{name}: {len(v)} tensions given for a robot of {n_sections} sections "
                        f"(give one per section, distal first, or one for all)")
    lo, hi = TENSION_RANGE_G
    bad = ~np.isfinite(v) | (v < lo) | (v > hi)
    if bad.any():
        raise DataError(f"{name}={float(v[bad][0])!r} is outside {lo:g}..{hi:g} g")
    return np.broadcast_to(v, (n_sections,)).copy()


class MultiSectionTwin:
    """A multi-section robot of the twin, driven quasi-statically with history.

    Parameters
    ----------
    description : RobotDescription, optional
        Default: :func:`bendmap.robot.default_robot` (four sections of three units).
    params : TwinParams, optional
        The joint physics (default: the shipped calibration).
    propagation : PropagationParams, optional
        Tendon-hole friction (default: mu = 0.15 with 20 % scatter).
    noise : NoiseModel
        Trial scatter (drawn at every :meth:`relax`) and sensor noise.
    seed : int, optional
    step_g : float
        Largest tension increment of a slow move [gf].
    refine_g : float, optional
        Opt-in (default None: off): an increment in which a joint slips is redone in
        sub-increments of at most ``refine_g`` [gf]
        (:func:`bendmap.twin.multisection.move_sections`): the states converge as with fine
        increments, refined only where something slips (``docs/multisection.md``, "The twin's
        increments").
    locate_g : float, optional
        Opt-in (default None: off; not with ``refine_g``): each slip inside an increment is
        located by bisection to within ``locate_g`` [gf] of tension travel
        (:func:`bendmap.twin.multisection.move_sections`; ``docs/multisection.md``, "Locating
        the slips").
    """

    def __init__(self, description: RobotDescription | None = None,
                 params: TwinParams | None = None, *,
                 propagation: PropagationParams | None = None, noise: NoiseModel = NOISE_FREE,
                 seed: int | None = None, step_g: float = TWIN_STEP_G,
                 refine_g: float | None = None, locate_g: float | None = None) -> None:
        self._desc = default_robot() if description is None else description
        self._params = params
        self._prop = PropagationParams() if propagation is None else propagation
        self._noise = noise
        self._rng = np.random.default_rng(seed)
        if not 0 < step_g <= 50:
            raise DataError(f"step_g must be in (0, 50] g, got {step_g!r}")
        self._step_g = float(step_g)
        check_refine_g(refine_g, self._step_g)
        self._refine_g = None if refine_g is None else float(refine_g)
        check_locate_g(locate_g, self._step_g, refine_g)
        self._locate_g = None if locate_g is None else float(locate_g)
        self._act = np.zeros((self._desc.n_sections, 2))
        self._joints: SectionJoints
        self._state: SectionState
        self.relax()

    @property
    def description(self) -> RobotDescription:
        return self._desc

    @property
    def unit_names(self) -> tuple[str, ...]:
        return self._desc.unit_names

    @property
    def tensions_g(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The present ``(tl_g, ts_g)`` of every section [gf], distal first."""
        return tuple(self._act[:, 0].tolist()), tuple(self._act[:, 1].tolist())

    def relax(self) -> None:
        """Every section at ``T_s = T_l``, straight, and a new trial (fresh scatter)."""
        self._joints = joints_from_description(self._desc, self._params, propagation=self._prop,
                                               noise=self._noise, rng=self._rng)
        self._act[:, 1] = self._act[:, 0]
        self._state = relaxed_state(self._joints, self._act[None])

    def apply(self, tl_g: Sequence[float] | float, ts_g: Sequence[float] | float) -> None:
        """Move every section's tensions to ``(tl_g[j], ts_g[j])`` [gf] slowly, together."""
        n = self._desc.n_sections
        target = np.stack([check_section_tensions(tl_g, n, "tl_g"),
                           check_section_tensions(ts_g, n, "ts_g")], axis=1)
        self._state = move_sections(self._joints, self._state, target[None], step_g=self._step_g,
                                    refine_g=self._refine_g, locate_g=self._locate_g)
        self._act = target

    def true_theta_deg(self) -> dict[str, float]:
        """Every unit's angle without tracker noise [deg]."""
        return dict(zip(self.unit_names, self._state.theta_deg[0].tolist(), strict=True))

    def measure_theta_deg(self, n_samples: int = 1) -> dict[str, float]:
        """Tracker reading of every unit's angle [deg], averaged over ``n_samples``."""
        if int(n_samples) < 1:
            raise DataError(f"n_samples must be >= 1, got {n_samples!r}")
        th = theta_readings_deg(self._noise, self._rng, self._state.theta_deg[0], int(n_samples))
        return dict(zip(self.unit_names, th.tolist(), strict=True))

    def section_bend_deg(self) -> tuple[float, ...]:
        """Every section's bend (the sum of its units' true angles) [deg], distal first."""
        th = self._state.theta_deg[0]
        lay = self._joints.layout
        return tuple(float(th[lay.section_slice(j)].sum()) for j in range(lay.n_sections))
