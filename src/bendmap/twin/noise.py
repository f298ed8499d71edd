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

Assembly scatter (``assembly_clearance_sd_deg``, off in :data:`DEFAULT_NOISE`, 1.2 deg in
:data:`REASSEMBLED_NOISE`, the validation twins' noise) is drawn once per assembled
chain, not per trial: the bench's lower unit is bolted into the apparatus and the upper units
are only placed on each other, rods threaded through, so where the rods engage in a joint
between two upper units depends on how the stack was put together. Every joint but the
proximal one (which sits on the bolted unit, as the one-unit bench's only joint does) gets a
shift of its clearance, :func:`assembly_clearance_mult`.
"""

from __future__ import annotations

import numbers
import os
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError

__all__ = ["NoiseModel", "NOISE_FREE", "DEFAULT_NOISE", "REASSEMBLED_NOISE", "Scatter", "scatter_from_noise",
           "theta_readings_deg", "force_readings_g", "noise_from_name",
           "assembly_clearance_mult", "noise_from_dict", "load_noise", "NOISE_SCHEMA"]

#: Schema of a noise-model file (:func:`load_noise`).
NOISE_SCHEMA = "bendmap.twin_noise/1"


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
    assembly_clearance_sd_deg : float
        Sd of the per-assembly shift of the clearance of every stacked joint (each joint of
        a chain but the proximal one) [deg] (Gaussian; 0: off). Drawn once per assembled
        chain (a :class:`~bendmap.twin.robot.TwinRobot`, one size of generated sweeps), kept
        for all its trials (:func:`assembly_clearance_mult`).
    """

    friction_sd: float = 0.05
    rod_sd: float = 0.03
    clearance_sd: float = 0.08
    theta_sd_deg: float = 0.1
    force_sd_g: float = 1.0
    force_resolution_g: float = 0.5
    assembly_clearance_sd_deg: float = 0.0

    def __post_init__(self) -> None:
        for name, hi in (("friction_sd", 0.5), ("rod_sd", 0.5), ("clearance_sd", 0.5),
                         ("theta_sd_deg", 2.0), ("force_sd_g", 50.0),
                         ("force_resolution_g", 50.0), ("assembly_clearance_sd_deg", 3.0)):
            v = getattr(self, name)
            ok = isinstance(v, numbers.Real) and not isinstance(v, bool)
            if not (ok and 0.0 <= float(v) <= hi):
                raise DataError(f"noise parameter {name}={v!r} is outside 0..{hi:g}")

    def scaled(self, factor: float) -> NoiseModel:
        """Every scatter and noise level multiplied by ``factor`` (resolution unchanged)."""
        if not 0.0 <= factor <= 10.0:
            raise DataError(f"noise scale {factor!r} is outside 0..10")
        return NoiseModel(self.friction_sd * factor, self.rod_sd * factor,
                          self.clearance_sd * factor, self.theta_sd_deg * factor,
                          self.force_sd_g * factor, self.force_resolution_g,
                          self.assembly_clearance_sd_deg * factor)


NOISE_FREE = NoiseModel(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
DEFAULT_NOISE = NoiseModel()
#: A chain put together again after its sweeps were taken: the default trial scatter and
#: sensor noise plus the assembly scatter, sd 1.2 deg, calibrated against the paper's 2- and
#: 3-unit validation errors (docs/twin.md, "Assembly scatter"). The validation twins
#: (``bendmap validate --robot twin``) are drawn with it; the reference sweeps are the
#: calibrated assembly itself and carry no shift.
REASSEMBLED_NOISE = NoiseModel(assembly_clearance_sd_deg=1.2)
_NAMED = {"none": NOISE_FREE, "default": DEFAULT_NOISE, "reassembled": REASSEMBLED_NOISE}


def noise_from_name(name: str, scale: float = 1.0) -> NoiseModel:
    """``none`` or ``default``, optionally scaled."""
    if name not in _NAMED:
        raise DataError(f"unknown noise model {name!r}; valid: {', '.join(_NAMED)}")
    return _NAMED[name].scaled(scale) if scale != 1.0 else _NAMED[name]


def noise_from_dict(d: object, source: str = "noise") -> NoiseModel:
    """A noise model from a JSON object of :class:`NoiseModel` fields (missing fields keep
    their defaults); ``source`` names it in the errors."""
    if not isinstance(d, dict):
        raise DataError(f"{source}: expected a JSON object of noise fields, got {type(d).__name__}")
    known = tuple(NoiseModel.__dataclass_fields__)
    for k in d:
        if k not in known:
            raise DataError(f"{source}: unknown noise field {k!r}; valid: {', '.join(known)}")
    try:
        return NoiseModel(**d)
    except DataError as exc:
        raise DataError(f"{source}: {exc}") from None


def load_noise(path: str | os.PathLike[str]) -> NoiseModel:
    """A noise model from a JSON file ``{"schema": NOISE_SCHEMA, "noise": {field: value}}``
    (other top-level keys, e.g. a ``note``, are ignored)."""
    from bendmap.fileio import json_from_file

    doc, source = json_from_file(path, "noise model"), str(path)
    if not isinstance(doc, dict) or doc.get("schema") != NOISE_SCHEMA:
        raise DataError(f"{source}: not a noise-model file (expected schema {NOISE_SCHEMA!r})")
    return noise_from_dict(doc.get("noise"), source)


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


def assembly_clearance_mult(noise: NoiseModel, rng: np.random.Generator, n_units: int,
                            clearance_deg: float) -> np.ndarray:
    """Clearance multipliers of one assembled chain of ``n_units`` joints, distal first [-].

    Each stacked joint (all but the proximal, last one) gets its clearance shifted by
    ``assembly_clearance_sd_deg * z`` (``z`` standard normal), floored at no clearance; the
    multiplier is the shifted clearance over ``clearance_deg``. The shifts come from a
    generator spawned from ``rng`` (``Generator.spawn``), which leaves ``rng``'s own stream
    where it was: the trial scatter and sensor noise drawn from it are the same bits with the
    assembly scatter on or off. Off (sd 0): all ones, nothing spawned.
    """
    out = np.ones(int(n_units))
    sd = noise.assembly_clearance_sd_deg
    if sd == 0 or n_units < 2:
        return out
    if not clearance_deg > 0:
        raise DataError(f"assembly scatter needs clearance_deg > 0, got {clearance_deg!r}")
    shift = sd * rng.spawn(1)[0].standard_normal(int(n_units) - 1)
    out[:-1] = np.maximum(clearance_deg + shift, 0.0) / clearance_deg
    return out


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
