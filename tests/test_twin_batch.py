"""The batched twin (bendmap.twin.batch): bit-identical to stepping every chain increment by
increment (bendmap.twin.chain.theta_from_history), for many chains at once."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.twin.batch import increments_of_ramps, theta_from_ramps
from bendmap.twin.chain import step_joints, theta_from_history
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.noise import DEFAULT_NOISE, scatter_from_noise
from bendmap.twin.params import shipped_twin_params
from bendmap.twin.robot import TwinRobot

P = shipped_twin_params()


@pytest.fixture(autouse=True)
def _numpy_path(monkeypatch):
    monkeypatch.setenv("BENDMAP_KERNEL", "numpy")

#: The shipped calibration, and variants that switch on the other branches of the physics.
CASES = {"shipped": P,
         "tension loss": P.with_values(tension_loss_per_unit=0.04),
         "overshoot": P.with_values(overshoot=0.7),
         "equal friction": P.with_values(kinetic_ratio=1.0, preload_nmm=3.0),
         "rod seating": P.with_values(seat_ratio=0.8, seat_g=150.0,
                                      seat_scale=(1.0, 0.5, -0.9, -0.5, 1.5, 2.0)),
         "no seating": P.with_values(seat_ratio=0.0),
         "break-loose": P.with_values(breakaway_ratio=1.6, kinetic_ratio=0.85),
         "break-loose, seated": P.with_values(breakaway_ratio=1.3, seat_ratio=0.8, seat_g=150.0,
                                              tension_loss_per_unit=0.02)}


def _joints(p, chains, seed):
    sc = scatter_from_noise(DEFAULT_NOISE, np.random.default_rng(seed), sum(chains))
    per_chain = []
    start = 0
    for n in chains:
        cut = slice(start, start + n)
        per_chain.append(joint_set_from_params(p, [n], friction_mult=sc.friction[cut],
                                               rod_mult=sc.rod[cut],
                                               clearance_mult=sc.clearance[cut]))
        start += n
    return joint_set_from_params(p, chains, friction_mult=sc.friction, rod_mult=sc.rod,
                                 clearance_mult=sc.clearance), per_chain


def _ramps(rng, n_chain, n_ramps):
    """Bending ramps to the stop, releases, holds, T_l changes and a zero-length ramp."""
    tl = rng.uniform(100.0, 900.0, n_chain)
    points = [np.column_stack([tl, tl])]
    for r in range(n_ramps):
        ts = np.maximum(points[-1][:, 1] + rng.uniform(-1500.0, 3000.0, n_chain), tl)
        if r == n_ramps - 1:
            ts[0] = points[-1][0, 1]  # chain 0 holds still: one increment of size zero
        new_tl = tl + (rng.uniform(-40.0, 40.0, n_chain) if r == 1 else 0.0)
        points.append(np.column_stack([new_tl, ts + 0.37]))
        tl = new_tl
    return points


@pytest.mark.parametrize("case", list(CASES))
def test_many_chains_at_once_equal_each_chain_stepped_alone(case):
    chains = [1, 2, 3, 3, 2, 1, 3, 1]
    js, singles = _joints(CASES[case], chains, seed=7)
    owner = np.repeat(np.arange(len(chains)), chains)
    points = _ramps(np.random.default_rng(11), len(chains), 4)
    theta = step_joints(js, np.zeros(len(js)), points[0][owner, 0], points[0][owner, 1]).theta_deg
    for step_g in (1.0, 2.5):
        batched = theta.copy()
        alone = [batched[owner == c].copy() for c in range(len(chains))]
        for a, b in zip(points[:-1], points[1:], strict=True):
            res = theta_from_ramps(js, chains, batched, a, b, step_g=step_g)
            refs = [theta_from_history(singles[c], np.array([a[c], b[c]]),
                                       theta0_deg=alone[c], step_g=step_g)
                    for c in range(len(chains))]
            for field in ("theta_deg", "slipped", "m_t", "normal_n"):
                want = np.concatenate([getattr(r, field) for r in refs])
                assert np.array_equal(getattr(res, field), want), (case, step_g, field)
            batched, alone = res.theta_deg, [r.theta_deg for r in refs]
        assert np.abs(batched).max() > 5.0  # the ramps did bend the chains


def test_increments_are_cut_as_the_history_cuts_them():
    start = np.array([[100.0, 100.0], [300.0, 900.0], [200.0, 200.0]])
    end = np.array([[100.0, 110.5], [300.0, 300.0], [200.0, 200.0]])
    assert increments_of_ramps(start, end, 1.0).tolist() == [11, 600, 1]
    assert increments_of_ramps(start, end, 4.0).tolist() == [3, 150, 1]


def test_twin_robot_moves_exactly_as_the_increment_by_increment_path():
    robot = TwinRobot(3, noise=DEFAULT_NOISE, seed=3)
    js = robot.joint_set
    theta = np.zeros(3)
    now = np.array([0.0, 0.0])
    for tl, ts in [(400.0, 400.0), (400.0, 2600.0), (400.0, 1200.0), (400.0, 1900.0),
                   (150.0, 700.0)]:
        robot.apply(tl, ts)
        ref = theta_from_history(js, np.array([now, [tl, ts]]), theta0_deg=theta)
        assert np.array_equal(np.array(list(robot.true_theta_deg().values())), ref.theta_deg)
        theta, now = ref.theta_deg, np.array([tl, ts])
    assert max(robot.true_theta_deg().values()) > 5.0


def test_bad_ramps_are_refused():
    js, _ = _joints(P, [2, 1], seed=1)
    ok = np.array([[100.0, 100.0], [200.0, 200.0]])
    with pytest.raises(DataError, match=r"add up to the 3 joints"):
        theta_from_ramps(js, [2, 2], np.zeros(3), ok, ok)
    with pytest.raises(DataError, match=r"theta_deg must have shape \(3,\)"):
        theta_from_ramps(js, [2, 1], np.zeros(2), ok, ok)
    with pytest.raises(DataError, match=r"end_g must be a \(2, 2\) array"):
        theta_from_ramps(js, [2, 1], np.zeros(3), ok, ok[:1])
    with pytest.raises(DataError, match=r"start_g: tensions must be finite and >= 0 g"):
        theta_from_ramps(js, [2, 1], np.zeros(3), -ok, ok)
    with pytest.raises(DataError, match=r"step_g must be > 0"):
        theta_from_ramps(js, [2, 1], np.zeros(3), ok, ok, step_g=0.0)
