"""The sweeps stepped event by event (bendmap.twin.sweep_stepping, behind
bendmap.twin.generate.sweeps_from_twin): bit-identical to stepping every increment, the
loop sweeps_from_twin ran before (kept here as the reference)."""


import numpy as np
import pytest

from bendmap.naming import unit_names
from bendmap.sweeps.columns import sweeps_from_columns
from bendmap.twin.chain import step_joints
from bendmap.twin.generate import sweeps_from_twin
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.noise import (
    DEFAULT_NOISE,
    NOISE_FREE,
    NoiseModel,
    force_readings_g,
    scatter_from_noise,
    theta_readings_deg,
)
from bendmap.twin.params import shipped_twin_params

P = shipped_twin_params()
# both sweep paths (conftest): the numpy windows and the compiled increment loop
pytestmark = pytest.mark.usefixtures("kernel")


def _stepwise(p, *, sizes, tl_levels_g, noise=DEFAULT_NOISE, seed=0, record_every_g=6.0,
              step_g=1.0, ramp_rate_g_per_s=10.0, frame_rate_hz=40.0, max_ts_g=8000.0,
              overtravel_g=30.0):
    """sweeps_from_twin as it was: every increment stepped by step_joints."""
    rng = np.random.default_rng(seed)
    sims = [(n, float(tl)) for n in sizes for tl in tl_levels_g]
    chains = [n for n, _ in sims]
    n_sim, n_joint = len(sims), sum(chains)
    owner = np.repeat(np.arange(n_sim), chains)
    starts = np.concatenate(([0], np.cumsum(chains)[:-1]))
    names = np.concatenate([unit_names(n) for n in chains])
    sc = scatter_from_noise(noise, rng, n_joint)
    js = joint_set_from_params(p, chains, friction_mult=sc.friction, rod_mult=sc.rod,
                               clearance_mult=sc.clearance)
    tl_sim = np.array([tl for _, tl in sims])
    ts = tl_sim.copy()
    theta = step_joints(js, np.zeros(n_joint), tl_sim[owner], ts[owner]).theta_deg
    phase = np.zeros(n_sim, int)  # 0 rising, 1 falling, 2 done
    every = max(1, int(round(record_every_g / step_g)))
    sample = np.zeros(n_sim, int)
    travel = np.zeros(n_sim)
    past_stop = np.full(n_sim, -1.0)  # T_s travel since every unit reached the stop [gf]
    rows: list[tuple[np.ndarray, ...]] = []

    def record(mask: np.ndarray, direction: str) -> None:
        sims_idx = np.flatnonzero(mask)
        if not sims_idx.size:
            return
        ts_read = force_readings_g(noise, rng, ts[sims_idx])
        j = np.flatnonzero(mask[owner])
        th_read = theta_readings_deg(noise, rng, theta[j])
        rep = np.asarray(chains)[sims_idx]
        t_s = travel[sims_idx] / ramp_rate_g_per_s
        rows.append((owner[j], names[j], np.full(len(j), direction), np.repeat(ts_read, rep),
                     th_read, np.repeat(sample[sims_idx], rep), np.repeat(t_s, rep)))
        sample[sims_idx] += 1

    record(phase == 0, "bend")
    step = 0
    while (phase < 2).any():
        step += 1
        up, down = phase == 0, phase == 1
        ts = np.where(up, ts + step_g, np.where(down, np.maximum(ts - step_g, tl_sim), ts))
        travel += np.where(phase < 2, step_g, 0.0)
        res = step_joints(js, theta, tl_sim[owner], ts[owner], up[owner])
        theta = res.theta_deg
        all_stop = np.minimum.reduceat(np.abs(theta), starts) >= js.max_deg - 1e-9
        past_stop = np.where(up & all_stop, np.maximum(past_stop, 0.0) + step_g, past_stop)
        turn = up & ((past_stop > overtravel_g) | (ts >= max_ts_g))
        finish = down & (ts <= tl_sim)
        tick = step % every == 0
        record(up & (tick | turn), "bend")
        record(down & (tick | finish), "release")
        phase = np.where(turn, 1, np.where(finish, 2, phase))
    cols = [np.concatenate(c) for c in zip(*rows, strict=True)]
    sim, unit, direction, ts_col, th_col, samp, t_col = cols
    order = np.lexsort((samp, sim))
    n_units = np.array([n for n, _ in sims])[sim]
    frame = np.floor(t_col * frame_rate_hz).astype(np.int64) + 1000
    return sweeps_from_columns({
        "n_units": n_units[order], "unit": unit[order], "direction": direction[order],
        "tl_g": tl_sim[sim][order], "ts_g": ts_col[order], "theta_deg": th_col[order],
        "sweep_id": sim[order], "sample": samp[order], "host_time_s": t_col[order],
        "device_frame": frame[order]}, source="twin")




CASES = {
    "paper protocol": dict(seed=3, sizes=(1, 2, 3), tl_levels_g=(100.0, 500.0, 1000.0)),
    "fine steps, no force noise": dict(seed=7, sizes=(2,), tl_levels_g=(150.0, 700.0),
                                       step_g=0.3, record_every_g=0.9,
                                       noise=NoiseModel(force_sd_g=0.0)),
    "noise free": dict(seed=5, sizes=(1, 3), tl_levels_g=(300.0,), noise=NOISE_FREE),
    "turn at max_ts, no overtravel": dict(seed=9, sizes=(3,), tl_levels_g=(200.0, 900.0),
                                          max_ts_g=1200.0, overtravel_g=0.0),
}
PARAMS = {"shipped": P, "tension loss": P.with_values(tension_loss_per_unit=0.04),
          "overshoot": P.with_values(overshoot=0.7),
          "rod seating": P.with_values(seat_ratio=0.8, seat_g=150.0,
                                       seat_scale=(1.0, 0.5, -0.9, -0.5, 1.5, 2.0)),
          "break-loose": P.with_values(breakaway_ratio=1.6, kinetic_ratio=0.85)}


_REFERENCE: dict = {}


@pytest.mark.parametrize("case", CASES)
@pytest.mark.parametrize("params", PARAMS)
def test_event_stepped_sweeps_equal_the_increment_loop_bit_for_bit(case, params, kernel):
    """The numpy windows give the loop's bits. The compiled loop gives them too where numpy's
    transcendental functions are the C library's; on a CPU where numpy dispatches its own SIMD
    ``power``/``exp`` (AVX-512), the tension-loss factor ``(1 - loss) ** depth`` can differ in
    the last bit, so there it is held to 1e-9 deg (a flipped slip would move an angle by
    degrees)."""
    kw = CASES[case]
    if (case, params) not in _REFERENCE:  # the slow loop once for both kernels
        _REFERENCE[case, params] = _stepwise(PARAMS[params], **kw).columns()
    want = _REFERENCE[case, params]
    got = sweeps_from_twin(PARAMS[params], **kw).columns()
    assert list(got) == list(want)
    for name in want:
        g, w = np.asarray(got[name]), np.asarray(want[name])
        if kernel == "numba" and w.dtype.kind == "f":
            np.testing.assert_allclose(g, w, rtol=0, atol=1e-9, err_msg=name)
        else:
            assert np.array_equal(g, w), name
    assert len(want["theta_deg"]) > 100
