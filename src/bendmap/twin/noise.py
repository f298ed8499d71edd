"""Trial-to-trial scatter and sensor noise of the twin, all drawn from a numpy Generator.

A real bench does not repeat itself: every time the robot is relaxed and loaded again the
ball-socket contact settles a little differently (friction), the rods seat differently in
their holes (clearance, stiffness), and the sensors add their own noise. :class:`NoiseModel`
holds the size of each effect; :data:`NOISE_FREE` switches all of them off.

How the defaults were chosen (to be tuned against the paper's validation errors, issue 3
item 4, once the validation protocol exists):

- friction scatter 5 % (lognormal sd): the onset T_s of the same T_l level differs by
  ~3-10 % between the units of Tables 2-3, which share the design;
- rod stiffness 3 % and clearance 8 %: machining tolerance of 1.2 mm holes and rod seating;
- EM tracker 0.1 deg per reading: the NDI Aurora's specified orientation RMS (6-DOF);
- force sensor 1.0 g sd and 0.5 g resolution: a small F/T sensor at ~1/300 N counts.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError

__all__ = ["NoiseModel", "NOISE_FREE", "DEFAULT_NOISE", "Scatter", "scatter_from_noise",
           "theta_readings_deg", "force_readings_g", "noise_from_name"]


@dataclass(frozen=True)
class NoiseModel:
    """Sizes of the trial scatter and of the sensor noise.

    Attributes
    ----------
    friction_sd, rod_sd, clearance_sd : float
        Lognormal sd of the per-trial, per-joint multipliers of the friction, the rod
        stiffness and the rod clearance [-].
    theta_sd_deg : float
        EM tracker angle noise per reading [deg] (Gaussian).
    force_sd_g : float
        Force sensor noise per reading [gf] (Gaussian).
    force_resolution_g : float
        Force sensor resolution [gf]; readings are rounded to it (0: not rounded).
    """

    friction_sd: float = 0.05
    rod_sd: float = 0.03
    clearance_sd: float = 0.08
    theta_sd_deg: float = 0.1
    force_sd_g: float = 1.0
    force_resolution_g: float = 0.5

    def __post_init__(self) -> None:
        for name, hi in (("friction_sd", 0.5), ("rod_sd", 0.5), ("clearance_sd", 0.5),
                         ("theta_sd_deg", 2.0), ("force_sd_g", 50.0),
                         ("force_resolution_g", 50.0)):
            v = getattr(self, name)
            if not 0.0 <= float(v) <= hi:
                raise DataError(f"noise parameter {name}={v!r} is outside 0..{hi:g}")

    def scaled(self, factor: float) -> NoiseModel:
        """Every scatter and noise level multiplied by ``factor`` (resolution unchanged)."""
        if not 0.0 <= factor <= 10.0:
            raise DataError(f"noise scale {factor!r} is outside 0..10")
        return NoiseModel(self.friction_sd * factor, self.rod_sd * factor,
                          self.clearance_sd * factor, self.theta_sd_deg * factor,
                          self.force_sd_g * factor, self.force_resolution_g)


NOISE_FREE = NoiseModel(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
DEFAULT_NOISE = NoiseModel()
_NAMED = {"none": NOISE_FREE, "default": DEFAULT_NOISE}


def noise_from_name(name: str, scale: float = 1.0) -> NoiseModel:
    """``none`` or ``default``, optionally scaled."""
    if name not in _NAMED:
        raise DataError(f"unknown noise model {name!r}; valid: {', '.join(_NAMED)}")
    return _NAMED[name].scaled(scale) if scale != 1.0 else _NAMED[name]


@dataclass(frozen=True)
class Scatter:
    """Per-joint multipliers of one trial (each shape ``(J,)``)."""

    friction: np.ndarray
    rod: np.ndarray
    clearance: np.ndarray


def scatter_from_noise(noise: NoiseModel, rng: np.random.Generator, n_joints: int) -> Scatter:
    """Draw the trial multipliers of ``n_joints`` joints (all ones when noise-free)."""
    def draw(sd: float) -> np.ndarray:
        z = rng.standard_normal(n_joints)
        return np.exp(sd * z - 0.5 * sd**2) if sd > 0 else np.ones(n_joints)

    return Scatter(draw(noise.friction_sd), draw(noise.rod_sd), draw(noise.clearance_sd))


def theta_readings_deg(noise: NoiseModel, rng: np.random.Generator, theta_deg: np.ndarray,
                       n_samples: int = 1) -> np.ndarray:
    """Tracker readings of true angles, averaged over ``n_samples`` readings [deg]."""
    th = np.asarray(theta_deg, float)
    if noise.theta_sd_deg == 0:
        return th.copy()
    z = rng.standard_normal((int(n_samples),) + th.shape).mean(axis=0)
    return th + noise.theta_sd_deg * z


def force_readings_g(noise: NoiseModel, rng: np.random.Generator,
                     force_g: np.ndarray) -> np.ndarray:
    """Force sensor readings of true tensions [gf]: noise, then rounding to the resolution."""
    f = np.asarray(force_g, float)
    if noise.force_sd_g > 0:
        f = f + noise.force_sd_g * rng.standard_normal(f.shape)
    if noise.force_resolution_g > 0:
        f = np.round(f / noise.force_resolution_g) * noise.force_resolution_g
    return np.maximum(f, 0.0)
