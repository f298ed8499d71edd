"""The paper's experiment on the twin: bending-releasing sweeps of every T_l level.

For every robot size and T_l level, T_s starts at T_l (straight, relaxed), rises slowly
until every unit is at the mechanical stop, then falls back to T_l. All sweeps run at once
(one vector of joints). Samples are taken every ``record_every_g`` of T_s travel, as a
bench streaming the F/T sensor and the EM tracker would take them: T_s through the force
sensor model, every angle through the tracker model (:mod:`bendmap.twin.noise`).
"""

from __future__ import annotations

import logging

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import check_n_units, unit_names
from bendmap.sweeps.columns import sweeps_from_generated_columns
from bendmap.sweeps.io import sweeps_to_csv_text
from bendmap.sweeps.table import Sweeps
from bendmap.twin.chain import step_joints
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.noise import (
    DEFAULT_NOISE,
    NoiseModel,
    assembly_clearance_mult,
    force_readings_g,
    scatter_from_noise,
    theta_readings_deg,
)
from bendmap.twin.params import TwinParams, shipped_twin_params
from bendmap.twin.sweep_stepping import SweepSamples, sweep_samples

log = logging.getLogger(__name__)

__all__ = ["PAPER_TL_LEVELS_G", "REFERENCE_SEED", "sweeps_from_twin", "reference_sweeps_text"]

#: The T_l levels of the paper's sweeps [gf].
PAPER_TL_LEVELS_G: tuple[float, ...] = (100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0)
#: Seed of the shipped reference dataset.
REFERENCE_SEED = 20250630


def sweeps_from_twin(params: TwinParams | None = None, *, sizes: tuple[int, ...] = (1, 2, 3),
                     tl_levels_g: tuple[float, ...] = PAPER_TL_LEVELS_G,
                     noise: NoiseModel = DEFAULT_NOISE, seed: int = REFERENCE_SEED,
                     record_every_g: float = 6.0, step_g: float = 1.0,
                     ramp_rate_g_per_s: float = 10.0, frame_rate_hz: float = 40.0,
                     max_ts_g: float = 8000.0, overtravel_g: float = 30.0) -> Sweeps:
    """Simulate bending-releasing sweeps and return them as a sweep table.

    Parameters
    ----------
    params : TwinParams, optional
        Default: the shipped calibration.
    sizes : tuple of int
        Robot sizes (number of units) to sweep.
    tl_levels_g : tuple of float
        T_l levels [gf].
    noise : NoiseModel
        Trial scatter (drawn once per sweep and joint), assembly scatter (once per size: all
        of a size's sweeps are one assembled chain) and sensor noise.
    seed : int
        Seed of ``numpy.random.default_rng``; the same seed gives the same table.
    record_every_g : float
        T_s travel between samples [gf] (a multiple of ``step_g``).
    step_g : float
        Simulation increment of T_s [gf].
    ramp_rate_g_per_s, frame_rate_hz : float
        Speed of the T_s ramp [gf/s] and tracker frame rate [Hz]: ``host_time_s`` and
        ``device_frame`` of each sample.
    max_ts_g : float
        T_s at which a sweep turns back even if a unit has not reached the stop [gf].
    overtravel_g : float
        T_s travel past the moment every unit reached the stop before the ramp turns back
        [gf], as an operator keeps pulling a little to be sure: the sweep then holds several
        samples at the stop, so the stop is seen through sensor noise (a running median), not
        a single sample.
    """
    p = shipped_twin_params() if params is None else params
    sizes = tuple(check_n_units(n) for n in sizes)
    if not sizes or not tl_levels_g:
        raise DataError("sweeps_from_twin: need at least one size and one T_l level")
    if overtravel_g < 0:
        raise DataError(f"overtravel_g must be >= 0 g, got {overtravel_g!r}")
    if step_g <= 0 or record_every_g < step_g:
        raise DataError(f"need 0 < step_g <= record_every_g, got {step_g!r}, {record_every_g!r}")
    rng = np.random.default_rng(seed)
    sims = [(n, float(tl)) for n in sizes for tl in tl_levels_g]
    chains = np.array([n for n, _ in sims])
    n_joint = int(chains.sum())
    owner = np.repeat(np.arange(len(sims)), chains)
    sc = scatter_from_noise(noise, rng, n_joint)
    built = {n: assembly_clearance_mult(noise, rng, n, p.clearance_deg) for n in sizes}
    asm = np.concatenate([built[n] for n, _ in sims])  # one assembled chain per size
    js = joint_set_from_params(p, list(chains), friction_mult=sc.friction, rod_mult=sc.rod,
                               clearance_mult=sc.clearance * asm)
    tl_sim = np.array([tl for _, tl in sims])
    theta = step_joints(js, np.zeros(n_joint), tl_sim[owner], tl_sim[owner]).theta_deg
    log.info("simulating %d sweeps on the twin (sizes %s)", len(sims), ",".join(map(str, sizes)))
    got = sweep_samples(js, chains, tl_sim, theta, step_g=step_g,
                        every=max(1, int(round(record_every_g / step_g))),
                        overtravel_g=overtravel_g, max_ts_g=max_ts_g)
    ends = np.sort(got.finish_step)
    for at in np.unique(ends):  # the progress the increment loop reported, in its order
        done = int(np.searchsorted(ends, at, side="right"))
        log.debug("simulate: %d of %d sweeps done", done, len(sims),
                  extra={"progress": (done, len(sims))})
    sim, ts_col, th_col, samp, t_col, falling = _readings(got, chains, noise, rng)
    sim_j = np.repeat(sim, chains[sim])
    unit = np.concatenate([unit_names(n) for n in chains])[_joint_index(sim, chains)]
    order = np.lexsort((np.repeat(samp, chains[sim]), sim_j))
    rep = chains[sim]
    cols = {"n_units": chains[sim_j], "unit": unit,
            "direction": np.where(np.repeat(falling, rep), "release", "bend"),
            "tl_g": tl_sim[sim_j], "ts_g": np.repeat(ts_col, rep), "theta_deg": th_col,
            "sweep_id": sim_j, "sample": np.repeat(samp, rep),
            "host_time_s": np.repeat(t_col / ramp_rate_g_per_s, rep)}
    cols["device_frame"] = np.floor(cols["host_time_s"] * frame_rate_hz).astype(np.int64) + 1000
    return sweeps_from_generated_columns({k: v[order] for k, v in cols.items()}, source="twin")


def _joint_index(sim: np.ndarray, chains: np.ndarray) -> np.ndarray:
    """The joint (in the flattened joint set) of every (sample, joint) row, sample by sample."""
    starts = np.concatenate(([0], np.cumsum(chains)[:-1]))
    rep = chains[sim]
    within = np.arange(rep.sum()) - np.repeat(np.cumsum(rep) - rep, rep)
    return np.repeat(starts[sim], rep) + within


class _Drawn:
    """Hands out normal draws made in advance, in the order they are asked for (so the sensor
    models of :mod:`bendmap.twin.noise` see what a generator would have given them)."""

    def __init__(self, z: np.ndarray) -> None:
        self._z, self._at = z, 0

    def standard_normal(self, shape: int | tuple[int, ...]) -> np.ndarray:
        n = int(np.prod(shape))
        out = self._z[self._at:self._at + n].reshape(shape)
        self._at += n
        return out


def _readings(got: SweepSamples, chains: np.ndarray, noise: NoiseModel,
              rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    """Sensor readings of every sample, the noise drawn in the order of the increment loop
    (increment by increment; in each, the rising sweeps' samples, then the falling ones',
    each as T_s of every sweep then the angles of their joints). Returns, per sample in that
    order: sweep, T_s reading, angle readings (per joint, flattened), sample number, travel,
    falling."""
    order = np.lexsort((got.sim, got.falling, got.step))
    step, falling, sim = got.step[order], got.falling[order], got.sim[order]
    rep = chains[sim]
    new_group = np.r_[True, (step[1:] != step[:-1]) | (falling[1:] != falling[:-1])]
    group = np.cumsum(new_group) - 1
    n_f, n_t = float(noise.force_sd_g > 0), float(noise.theta_sd_deg > 0)
    m_g = np.bincount(group)
    j_g = np.bincount(group, weights=rep).astype(np.int64)
    size_g = (m_g * n_f + j_g * n_t).astype(np.int64)
    base = np.cumsum(size_g) - size_g
    head = np.flatnonzero(new_group)
    rank = np.arange(sim.size) - head[group]
    joints_before = np.cumsum(rep) - rep - (np.cumsum(rep) - rep)[head][group]
    z = rng.standard_normal(int(size_g.sum()))
    zf = z[base[group] + rank] if n_f else np.zeros(0)
    t0 = base[group] + (m_g[group] if n_t and n_f else 0) + joints_before
    zt = z[np.repeat(t0, rep) + (np.arange(rep.sum()) - np.repeat(np.cumsum(rep) - rep, rep))] \
        if n_t else np.zeros(0)
    ts_read = force_readings_g(noise, _Drawn(zf), got.ts_g[order])  # type: ignore[arg-type]
    theta = got.theta_deg[order][np.arange(chains.max())[None, :] < rep[:, None]]
    th_read = theta_readings_deg(noise, _Drawn(zt), theta)  # type: ignore[arg-type]
    by_sim = np.lexsort((step, sim))
    samp = np.empty(sim.size, np.int64)
    first_of = np.r_[0, np.flatnonzero(np.diff(sim[by_sim])) + 1]
    counts = np.diff(np.r_[first_of, sim.size])
    samp[by_sim] = np.arange(sim.size) - np.repeat(first_of, counts)
    return sim, ts_read, th_read, samp, got.travel_g[order], falling


def reference_sweeps_text(params: TwinParams | None = None) -> str:
    """The shipped reference dataset as CSV text (shipped parameters, fixed seed, default
    noise); ``scripts/make_reference_dataset.py`` writes it to
    ``bendmap/data/reference_sweeps.csv``."""
    sw = sweeps_from_twin(params, seed=REFERENCE_SEED)
    return sweeps_to_csv_text(sw, comments=(
        "bendmap reference sweeps: digital twin (bendmap.twin), shipped twin_params.json,",
        f"default noise, seed {REFERENCE_SEED}; regenerate: python3 scripts/make_reference_dataset.py",
    ))
