"""``TwinRobot``: the digital twin behind the :class:`bendmap.robot.Robot` protocol."""

from __future__ import annotations

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import check_n_units, unit_names
from bendmap.sweeps.table import TENSION_RANGE_G
from bendmap.twin.batch import theta_from_ramps
from bendmap.twin.chain import StepResult, step_joints
from bendmap.twin.joints import JointSet, joint_set_from_params
from bendmap.twin.model import regimes_from_state
from bendmap.twin.noise import (
    NOISE_FREE,
    NoiseModel,
    assembly_clearance_mult,
    scatter_from_noise,
    theta_readings_deg,
)
from bendmap.twin.params import TwinParams, shipped_twin_params

__all__ = ["TwinRobot"]


class TwinRobot:
    """An ``n_units`` chain of the twin, driven quasi-statically like the paper's bench.

    Parameters
    ----------
    n_units : int
        Number of serial units (1 .. 12).
    params : TwinParams, optional
        Physical parameters (default: the shipped calibration).
    noise : NoiseModel
        Trial scatter and sensor noise (default: none). Each :meth:`relax` starts a new
        trial with freshly drawn scatter; angles are read through the tracker noise. The
        robot is one assembled chain: its assembly scatter
        (``noise.assembly_clearance_sd_deg``) is drawn once, here, and kept for every trial.
    seed : int, optional
        Seed of the robot's random generator (``numpy.random.default_rng``).
    step_g : float
        Largest tension increment of a slow move [gf].
    """

    def __init__(self, n_units: int, params: TwinParams | None = None, *,
                 noise: NoiseModel = NOISE_FREE, seed: int | None = None,
                 step_g: float = 1.0) -> None:
        self._n = check_n_units(n_units)
        self._params = shipped_twin_params() if params is None else params
        self._noise = noise
        self._rng = np.random.default_rng(seed)
        if not 0 < step_g <= 50:
            raise DataError(f"step_g must be in (0, 50] g, got {step_g!r}")
        self._step_g = float(step_g)
        self._assembly = assembly_clearance_mult(noise, self._rng, self._n,
                                                 self._params.clearance_deg)
        self._tl = 0.0
        self._ts = 0.0
        self._js: JointSet = joint_set_from_params(self._params, [self._n])
        self._state = StepResult(np.zeros(self._n), np.zeros(self._n, bool),
                                 np.zeros(self._n), np.zeros(self._n))
        self.relax()

    @property
    def n_units(self) -> int:
        """Number of serial units."""
        return self._n

    @property
    def unit_names(self) -> tuple[str, ...]:
        """Unit names, distal first."""
        return unit_names(self._n)

    @property
    def params(self) -> TwinParams:
        """The physical parameters."""
        return self._params

    @property
    def tensions_g(self) -> tuple[float, float]:
        """The present ``(tl_g, ts_g)`` [gf]."""
        return (self._tl, self._ts)

    @property
    def joint_set(self) -> JointSet:
        """The joints of the present trial (parameters including the drawn scatter)."""
        return self._js

    def relax(self) -> None:
        """Straighten every unit at ``T_s = T_l`` (present T_l) and start a new trial."""
        sc = scatter_from_noise(self._noise, self._rng, self._n)
        self._js = joint_set_from_params(self._params, [self._n], friction_mult=sc.friction,
                                         rod_mult=sc.rod,
                                         clearance_mult=sc.clearance * self._assembly)
        self._ts = self._tl
        self._state = step_joints(self._js, np.zeros(self._n), np.full(self._n, self._tl),
                                  np.full(self._n, self._tl))

    def apply(self, tl_g: float, ts_g: float) -> None:
        """Move both tensions from their present values to ``(tl_g, ts_g)`` [gf] slowly."""
        lo, hi = TENSION_RANGE_G
        for name, v in (("tl_g", tl_g), ("ts_g", ts_g)):
            if not (np.isfinite(v) and lo <= v <= hi):
                raise DataError(f"{name}={v!r} is outside {lo:g}..{hi:g} g")
        self._state = self._ramp(np.array([[self._tl, self._ts]]),
                                 np.array([[tl_g, ts_g]], float))
        self._tl, self._ts = float(tl_g), float(ts_g)

    def _ramp(self, start: np.ndarray, end: np.ndarray) -> StepResult:
        """The state after the slow ramp ``start`` -> ``end`` (arrays (1, 2) of
        ``(tl_g, ts_g)``); :class:`bendmap.twin.lockstep.LockstepRobot` batches it."""
        return theta_from_ramps(self._js, (self._n,), self._state.theta_deg, start, end,
                                step_g=self._step_g)

    def true_theta_deg(self) -> dict[str, float]:
        """The model's joint angles without tracker noise [deg]."""
        return {u: float(t) for u, t in zip(self.unit_names, self._state.theta_deg, strict=True)}

    def measure_theta_deg(self, n_samples: int = 1) -> dict[str, float]:
        """Tracker reading of every unit's angle [deg], averaged over ``n_samples``."""
        if int(n_samples) < 1:
            raise DataError(f"n_samples must be >= 1, got {n_samples!r}")
        th = theta_readings_deg(self._noise, self._rng, self._state.theta_deg, int(n_samples))
        return {u: float(t) for u, t in zip(self.unit_names, th, strict=True)}

    def regimes(self) -> dict[str, str]:
        """Eq. 1 regime of every joint in the present state (see
        :func:`bendmap.twin.model.regimes_from_state`)."""
        s = self._state
        reg = regimes_from_state(self._js, s.theta_deg, s.m_t, s.normal_n, s.slipped)
        return dict(zip(self.unit_names, reg, strict=True))
