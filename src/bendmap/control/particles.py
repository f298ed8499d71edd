"""A model of this trial's stick-slip lattice: the twin's physics over a cloud of particles.

On the twin (and, as far as the twin is faithful, on the bench) both branches move in
stick-slip steps: a joint stuck at ``theta0`` breaks away when ``|M_t - M_d|`` reaches the static
friction ``mu_s rho N`` and lands ``(1 - k) mu_s rho N / K`` further on, ``k`` the kinetic ratio and
``K`` the rod stiffness. The step is set by the normal force ``N = T_s + T_l`` *at the breakaway*,
not by the T_s increment (a 0.1 g ramp lands on the same angles as a 1 g one). With T_s alone at
a fixed T_l the breakaway points, and so the landings, form a lattice; moving T_l as well picks
the ``N`` of the breakaway, hence the step, continuously (the paper's two independent variables).

Where exactly the lattice lies depends on this trial's scatter (friction, rod stiffness,
clearance of every joint), which no map knows. :class:`ParticleChain` keeps ``M`` candidate
scatter draws of the chain (the prior: the robot's :class:`~bendmap.twin.noise.NoiseModel`),
replays every applied command on all of them at once (:func:`bendmap.twin.batch.theta_from_ramps`),
weights them by the measured angles, and predicts where a candidate tension path would land
each particle. The controller picks the path most likely to land within the tolerance.

The readings are precise (0.02 deg averaged) against the particles' spread (about 1 deg), so
the weights collapse onto one or two of the particles, and the loop is confident of
predictions that miss. ``ess_floor`` keeps the cloud from collapsing (0, off, in a bare
:class:`ParticleChain`; the validation loop's
:class:`~bendmap.control.settings.ControlSettings` turns it on, 0.25; measured in
docs/control.md): the weights the loop uses are tempered, a power ``beta <= 1`` on the
readings' likelihood, the largest that leaves ``ess_floor`` of the particles effective.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from bendmap.twin.batch import theta_from_ramps
from bendmap.twin.joints import JointSet, joint_set_from_params
from bendmap.twin.noise import (
    DEFAULT_NOISE,
    NoiseModel,
    assembly_clearance_mult,
    scatter_from_noise,
)
from bendmap.twin.params import TwinParams, shipped_twin_params

__all__ = ["ParticleChain", "tempered", "effective_fraction"]

Path = Sequence[tuple[float, float]]


def effective_fraction(weights: np.ndarray) -> float:
    """The effective sample size of normalised ``weights``, as a fraction of their number."""
    w = np.asarray(weights, float)
    return float(1.0 / np.sum(w * w) / len(w))


def tempered(logw: np.ndarray, ess_floor: float, iterations: int = 40) -> np.ndarray:
    """Normalised weights ``exp(beta logw)`` with the largest ``beta`` in (0, 1] whose
    effective sample size is at least ``ess_floor`` of the particles (bisection; ``beta = 1``,
    the plain weights, where they already have it)."""
    x = np.asarray(logw, float) - np.max(logw)

    def norm(beta: float) -> np.ndarray:
        w = np.exp(beta * x)
        return np.asarray(w / w.sum())

    if effective_fraction(w := norm(1.0)) >= ess_floor:
        return w
    lo, hi = 0.0, 1.0
    for _ in range(iterations):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if effective_fraction(norm(mid)) >= ess_floor else (lo, mid)
    return norm(lo)


@dataclass
class ParticleChain:
    """``n_particles`` candidate twins of an ``n_units`` chain, weighted by the measurements.

    Parameters
    ----------
    n_units : int
    params : TwinParams
        The physics (default: the shipped calibration).
    prior : NoiseModel
        The trial scatter the particles are drawn from.
    n_particles : int
    model_sd_deg : float
        Model error added to the reading's noise in the weights [deg].
    seed : int
        Seed of the particles' own generator.
    ess_floor : float
        Fraction of the particles that must stay effective (0..1; 0: the untempered weights):
        where the readings leave fewer, their likelihood is raised to the largest power
        ``beta <= 1`` that leaves this many (:func:`tempered`; resampling still follows the
        untempered effective size, and resamples by the tempered weights).
    carry_assembly : bool
        Where ``prior`` has an assembly scatter (``assembly_clearance_sd_deg > 0``, chains of
        2+ units): every particle also carries a clearance shift of each stacked joint, drawn
        by the twin's own rule (:func:`~bendmap.twin.noise.assembly_clearance_mult`). The
        assembly is one for all trials of a chain, so with ``carry_assembly`` a new trial
        (:meth:`reset`) keeps the shifts the last trial's readings weighted (resampled by the
        loop's weights, jittered by a fifth of the prior's sd) and draws only the trial
        scatter afresh; without it every trial draws the shifts from the prior again.
    """

    n_units: int
    params: TwinParams = field(default_factory=shipped_twin_params)
    prior: NoiseModel = DEFAULT_NOISE
    n_particles: int = 160
    model_sd_deg: float = 0.03
    seed: int = 0
    ess_floor: float = 0.0
    carry_assembly: bool = False

    def __post_init__(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self._mult = np.ones((4, 0))
        self.reset(0.0)

    @property
    def _assembled(self) -> bool:
        """True when the particles carry an assembly shift (an assembly prior, 2+ units)."""
        return self.prior.assembly_clearance_sd_deg > 0 and self.n_units >= 2

    @property
    def assembly_mult(self) -> np.ndarray:
        """Every particle's assembly clearance multipliers, shape (M, n), distal first (ones
        without an assembly prior)."""
        return self._mult[3].reshape(self.n_particles, self.n_units)

    def _assembly(self) -> np.ndarray:
        """Clearance multipliers of every particle's assembly (M n,): ones without an
        assembly prior; carried from the last trial (``carry_assembly``) or drawn afresh."""
        m, n = self.n_particles, self.n_units
        if not self._assembled:
            return np.ones(m * n)
        if self.carry_assembly and self._mult.shape[1] == m * n:
            u = (self._rng.random() + np.arange(m)) / m
            idx = np.minimum(np.searchsorted(np.cumsum(self.weights), u), m - 1)
            joints = (idx[:, None] * n + np.arange(n)[None, :]).ravel()
            return self._jittered_assembly(self._mult[3, joints])
        c = self.params.clearance_deg
        return np.concatenate([assembly_clearance_mult(self.prior, self._rng, n, c)
                               for _ in range(m)])

    def _jittered_assembly(self, mult: np.ndarray) -> np.ndarray:
        """Assembly multipliers ``mult`` (M n,) with each stacked joint's shift jittered by a
        fifth of the prior's sd [deg] (floored at no clearance; the proximal joint keeps 1)."""
        c, n = self.params.clearance_deg, self.n_units
        stacked = np.tile(np.arange(n) < n - 1, len(mult) // n)
        z = self._rng.standard_normal(len(mult))
        shifted = np.maximum(c * mult + 0.2 * self.prior.assembly_clearance_sd_deg * z, 0.0) / c
        return np.where(stacked, shifted, 1.0)

    def reset(self, tl_g: float) -> None:
        """A fresh trial: new scatter draws, every joint straight at ``T_s = T_l = tl_g``."""
        m, n = self.n_particles, self.n_units
        sc = scatter_from_noise(self.prior, self._rng, m * n)
        assembly = self._assembly()
        self._mult = np.stack([sc.friction, sc.rod, sc.clearance, assembly])  # (4, M n)
        self._js = self._joints(self._mult)
        self.theta_deg = np.zeros(m * n)
        self.tensions_g = (float(tl_g), float(tl_g))
        self.weights = np.full(m, 1.0 / m)
        self._raw = self.weights
        self._logw = np.zeros(m)
        self._history: list[tuple[float, float]] = [self.tensions_g]
        self._readings: list[tuple[int, np.ndarray, float]] = []

    def _joints(self, mult: np.ndarray) -> JointSet:
        chains = [self.n_units] * (mult.shape[1] // self.n_units)
        return joint_set_from_params(self.params, chains, friction_mult=mult[0],
                                     rod_mult=mult[1], clearance_mult=mult[2] * mult[3])

    def advance(self, tl_g: float, ts_g: float) -> None:
        """Replay one applied command on every particle."""
        m = self.n_particles
        start = np.tile(self.tensions_g, (m, 1))
        end = np.tile((float(tl_g), float(ts_g)), (m, 1))
        self.theta_deg = theta_from_ramps(self._js, [self.n_units] * m, self.theta_deg, start,
                                          end).theta_deg
        self.tensions_g = (float(tl_g), float(ts_g))
        self._history.append(self.tensions_g)

    def weigh(self, measured_deg: np.ndarray, reading_sd_deg: float) -> float:
        """Weight the particles by a reading of every unit (distal first); resample when few
        carry the weight. Returns the effective number of particles before resampling."""
        sd = float(np.hypot(reading_sd_deg, self.model_sd_deg))
        meas = np.asarray(measured_deg, float)
        self._readings.append((len(self._history), meas, sd))
        loglik = self._loglik(self.theta_deg, meas, sd)
        self._set_weights(np.log(np.maximum(self._raw, 1e-300)) + loglik, self._logw + loglik)
        ess = float(1.0 / np.sum(self._raw ** 2))
        if ess < 0.5 * self.n_particles:
            self._resample()
        return ess

    def _set_weights(self, logw: np.ndarray, loglik: np.ndarray) -> None:
        """The untempered weights from their logarithms (``logw``), and the ones the loop uses:
        the same, or tempered from the trial's summed log-likelihood ``loglik`` (not floored)."""
        w = np.exp(logw - logw.max())
        self._raw = w / w.sum()
        self._logw = loglik - loglik.max()
        self.weights = tempered(self._logw, self.ess_floor) if self.ess_floor > 0 else self._raw

    def _loglik(self, theta: np.ndarray, meas: np.ndarray, sd: float) -> np.ndarray:
        z = (theta.reshape(-1, self.n_units) - meas[None, :]) / sd
        return -0.5 * np.sum(z * z, axis=1)

    def _resample(self) -> None:
        """Systematic resampling; the copies' scatter is jittered (a fifth of the prior's) and
        the trial's history replayed on them, weighted by every reading of the trial again."""
        m, n = self.n_particles, self.n_units
        u = (self._rng.random() + np.arange(m)) / m
        idx = np.minimum(np.searchsorted(np.cumsum(self.weights), u), m - 1)
        joints = (idx[:, None] * n + np.arange(n)[None, :]).ravel()
        sd = 0.2 * np.array([self.prior.friction_sd, self.prior.rod_sd, self.prior.clearance_sd])
        jitter = np.exp(sd[:, None] * self._rng.standard_normal((3, m * n)))
        mult = self._mult[:, joints]
        mult[:3] *= jitter
        if self._assembled:
            mult[3] = self._jittered_assembly(mult[3])
        self._mult = mult
        self._js = self._joints(self._mult)
        theta = np.zeros(m * n)
        logw = np.zeros(m)
        reads = iter(self._readings)
        nxt = next(reads, None)
        for i in range(1, len(self._history)):
            start = np.tile(self._history[i - 1], (m, 1))
            end = np.tile(self._history[i], (m, 1))
            theta = theta_from_ramps(self._js, [n] * m, theta, start, end).theta_deg
            while nxt is not None and nxt[0] == i + 1:
                logw += self._loglik(theta, nxt[1], nxt[2])
                nxt = next(reads, None)
        self.theta_deg = theta
        self._set_weights(logw, logw)

    def sample(self, n_sample: int) -> tuple[np.ndarray, np.ndarray]:
        """``n_sample`` particles drawn by weight (systematic): their distinct indices and the
        weight each carries (adding up to 1)."""
        m = self.n_particles
        u = (self._rng.random() + np.arange(n_sample)) / n_sample
        idx = np.minimum(np.searchsorted(np.cumsum(self.weights), u), m - 1)
        uniq, count = np.unique(idx, return_counts=True)
        return uniq, count / count.sum()

    def predict(self, paths: Sequence[Path], particles: np.ndarray | None = None
                ) -> np.ndarray:
        """Angles the particles would end at after each tension path, shape (K, M, n) [deg].

        A path is one or two ``(tl_g, ts_g)`` set-points, applied in turn from the present state.
        ``particles``: indices of the particles to follow (default: all M).
        """
        n, k = self.n_units, len(paths)
        sel = np.arange(self.n_particles) if particles is None else np.asarray(particles)
        m = len(sel)
        joints = (sel[:, None] * n + np.arange(n)[None, :]).ravel()
        pts = np.array([[p[0], p[-1]] for p in paths], float)  # (K, 2 points, 2)
        mult = np.tile(self._mult[:, joints], (1, k))
        js = self._joints(mult)
        chains = [n] * (m * k)
        theta = np.tile(self.theta_deg[joints], k)
        start = np.tile(self.tensions_g, (m * k, 1))
        for i in range(2):
            end = np.repeat(pts[:, i, :], m, axis=0)
            theta = theta_from_ramps(js, chains, theta, start, end).theta_deg
            start = end
        return theta.reshape(k, m, n)
