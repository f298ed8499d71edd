"""TwinRobot: the Robot protocol, hysteresis, noise and seeds."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.robot import Robot
from bendmap.twin.noise import DEFAULT_NOISE, NoiseModel
from bendmap.twin.robot import TwinRobot


def test_is_a_robot_and_names_units():
    r = TwinRobot(3)
    assert isinstance(r, Robot)
    assert r.unit_names == ("distal", "middle", "proximal")
    assert r.n_units == 3
    r.apply(300.0, 900.0)
    assert r.tensions_g == (300.0, 900.0)
    assert min(r.measure_theta_deg().values()) > 2.0
    r.relax()
    assert r.tensions_g == (300.0, 300.0)
    assert r.true_theta_deg() == {"distal": 0.0, "middle": 0.0, "proximal": 0.0}


def _loop(robot, tl, top, step=10.0):
    robot.apply(tl, tl)
    robot.relax()
    up = np.arange(tl, top + step, step)
    bend = []
    for ts in up:
        robot.apply(tl, ts)
        bend.append(robot.true_theta_deg()["unit"])
    release = []
    for ts in up[::-1]:
        robot.apply(tl, ts)
        release.append(robot.true_theta_deg()["unit"])
    return up, np.array(bend), up[::-1], np.array(release)


def test_bending_then_releasing_is_a_hysteresis_loop_with_a_linear_release_branch():
    r = TwinRobot(1)
    ts_b, th_b, ts_r, th_r = _loop(r, 200.0, 2600.0)
    assert th_b[-1] == pytest.approx(r.params.max_bend_deg)
    # at the same T_s the releasing branch lies above the bending branch (hysteresis)
    mid = (ts_b > 900) & (ts_b < 1700)
    rel_at = np.interp(ts_b[mid], ts_r[::-1], th_r[::-1])
    assert np.all(rel_at > th_b[mid] + 1.0)
    # the release first sticks at the stop (dead band), then falls near linearly
    stuck = th_r >= r.params.max_bend_deg - 1e-9
    assert stuck[:5].all()
    moving = ~stuck & (th_r > 3.0)
    x, y = ts_r[moving], th_r[moving]
    fit = np.polyval(np.polyfit(x, y, 1), x)
    r2 = 1 - np.sum((y - fit) ** 2) / np.sum((y - y.mean()) ** 2)
    assert r2 > 0.98
    assert moving.sum() > 50
    # the release ends bent: friction holds a residual angle at T_s = T_l
    assert 0.5 < th_r[-1] < 5.0


def test_same_seed_same_readings_and_new_trial_on_relax():
    a = TwinRobot(2, noise=DEFAULT_NOISE, seed=5)
    b = TwinRobot(2, noise=DEFAULT_NOISE, seed=5)
    a.apply(400.0, 1500.0)
    b.apply(400.0, 1500.0)
    assert a.measure_theta_deg(4) == b.measure_theta_deg(4)
    fa = a.joint_set.fric_mm.copy()
    a.relax()
    assert not np.array_equal(fa, a.joint_set.fric_mm)


def test_tracker_noise_averages_down():
    r = TwinRobot(1, noise=NoiseModel(0, 0, 0, 0.5, 0, 0), seed=1)
    r.apply(300.0, 1200.0)
    true = r.true_theta_deg()["unit"]
    one = np.array([r.measure_theta_deg(1)["unit"] for _ in range(200)])
    many = np.array([r.measure_theta_deg(25)["unit"] for _ in range(200)])
    assert 0.4 < one.std() < 0.6
    assert many.std() < 0.15
    assert abs(many.mean() - true) < 0.05


def test_bad_inputs():
    r = TwinRobot(1)
    with pytest.raises(DataError, match=r"ts_g=-5.0 is outside 0..20000 g"):
        r.apply(100.0, -5.0)
    with pytest.raises(DataError, match="n_samples must be >= 1"):
        r.measure_theta_deg(0)
    with pytest.raises(DataError, match="n_units must be an integer"):
        TwinRobot(0)
    with pytest.raises(DataError, match="noise parameter theta_sd_deg=-1"):
        NoiseModel(theta_sd_deg=-1)
