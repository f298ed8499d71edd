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


def test_assembly_scatter_is_drawn_once_per_assembled_chain():
    from dataclasses import replace

    base = TwinRobot(2).params.clearance_deg
    only = NoiseModel(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, assembly_clearance_sd_deg=1.0)
    r = TwinRobot(2, noise=only, seed=3)
    first = r.joint_set.clear_deg.copy()
    assert first[1] == base and abs(first[0] - base) > 0.05  # the stacked (distal) joint moved
    r.relax()
    r.relax()
    np.testing.assert_array_equal(r.joint_set.clear_deg, first)  # kept for every trial
    assert TwinRobot(2, noise=only, seed=4).joint_set.clear_deg[0] != first[0]  # per assembly
    # with the trial scatter on, the trial draws are the same bits as without the assembly's
    on = replace(DEFAULT_NOISE, assembly_clearance_sd_deg=1.0)
    a, b = TwinRobot(2, noise=on, seed=7), TwinRobot(2, noise=DEFAULT_NOISE, seed=7)
    for _ in range(3):
        a.relax()
        b.relax()
        ja, jb = a.joint_set, b.joint_set
        np.testing.assert_array_equal(ja.fric_mm, jb.fric_mm)
        np.testing.assert_array_equal(ja.clear_deg[1:], jb.clear_deg[1:])
        assert ja.clear_deg[0] != jb.clear_deg[0]
        assert a.measure_theta_deg() == b.measure_theta_deg()


def test_assembly_scatter_off_gives_the_same_bits():
    from dataclasses import replace

    off = replace(DEFAULT_NOISE, assembly_clearance_sd_deg=0.0)
    a, b = TwinRobot(3, noise=off, seed=2), TwinRobot(3, noise=DEFAULT_NOISE, seed=2)
    for r in (a, b):
        r.apply(400.0, 1100.0)
    assert a.measure_theta_deg(5) == b.measure_theta_deg(5)
