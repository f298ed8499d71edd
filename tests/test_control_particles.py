import copy

import numpy as np
import pytest

from bendmap.control.particles import ParticleChain, effective_fraction, tempered
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.robot import TwinRobot


def _events(robot, tl, ts_values):
    out, prev = [], robot.true_theta_deg()["unit"]
    for ts in ts_values:
        robot.apply(tl, ts)
        th = robot.true_theta_deg()["unit"]
        if th - prev > 1e-6:
            out.append(th - prev)
        prev = th
    return np.array(out)


def test_stick_slip_steps_are_physics_not_the_ramp_increment():
    coarse = _events(TwinRobot(1, step_g=1.0), 150.0, np.arange(150.0, 900.0, 2.0))
    fine = _events(TwinRobot(1, step_g=0.1), 150.0, np.arange(150.0, 900.0, 2.0))
    assert len(coarse) == len(fine) >= 8
    # the same steps, 0.5..1.1 deg (the last one is cut short by the end of the ramp)
    assert np.allclose(coarse[1:-1], fine[1:-1], atol=0.02)
    assert coarse[1:-1].min() > 0.4


def test_a_t_l_dip_at_fixed_t_s_lands_off_the_t_s_lattice():
    robot = TwinRobot(1)
    robot.apply(150.0, 900.0)
    before = robot.true_theta_deg()["unit"]
    ramp = copy.deepcopy(robot)
    step = _events(ramp, 150.0, np.arange(902.0, 1100.0, 2.0))[0]  # the next T_s step
    robot.apply(60.0, 900.0)      # lower T_l: breakaway at a lower normal force
    robot.apply(150.0, 900.0)     # back: the joint stays where it landed
    dip = robot.true_theta_deg()["unit"] - before
    assert 0.3 < dip < step - 0.05


def test_particles_weighted_by_readings_predict_the_twins_landings():
    robot = TwinRobot(1, noise=DEFAULT_NOISE, seed=3)
    pc = ParticleChain(1, n_particles=160, seed=1)
    robot.apply(400.0, 400.0)
    pc.reset(400.0)
    for ts in (1100.0, 1180.0):
        robot.apply(400.0, ts)
        pc.advance(400.0, ts)
        pc.weigh(np.array([robot.measure_theta_deg(20)["unit"]]), 0.1 / np.sqrt(20))
    paths = [((300.0, 1180.0), (400.0, 1180.0)), ((200.0, 1180.0), (400.0, 1180.0)),
             ((400.0, 1260.0),)]
    now = pc.theta_deg @ pc.weights
    assert now == pytest.approx(robot.true_theta_deg()["unit"], abs=0.1)
    pred = pc.predict(paths)[:, :, 0] @ pc.weights
    miss = []
    for p, want in zip(paths, pred, strict=True):
        twin = TwinRobot(1, noise=DEFAULT_NOISE, seed=3)
        twin.apply(400.0, 400.0)
        for point in ((400.0, 1100.0), (400.0, 1180.0), *p):
            twin.apply(*point)
        miss.append(abs(twin.true_theta_deg()["unit"] - want))
    # each path moves the joint 1.5-2.6 deg; after two readings of one stuck state the
    # particles place the landing to a fifth of that (further readings narrow it: the loop)
    assert max(miss) < 0.4
    assert pc.weights.sum() == pytest.approx(1.0)


def test_a_sample_carries_all_the_weight_and_predictions_have_its_shape():
    pc = ParticleChain(2, n_particles=20, seed=0)
    pc.reset(150.0)
    idx, w = pc.sample(8)
    assert w.sum() == pytest.approx(1.0) and len(idx) == len(w) <= 8
    assert pc.predict([((150.0, 400.0),)], idx).shape == (1, len(idx), 2)


def test_tempered_weights_keep_the_floor_and_the_order():
    logw = np.array([0.0, -3.0, -40.0, -200.0, -900.0] + [-5000.0] * 15)
    plain = np.exp(logw - logw.max())
    plain /= plain.sum()
    assert effective_fraction(plain) < 0.1
    w = tempered(logw, 0.25)
    assert w.sum() == pytest.approx(1.0)
    assert effective_fraction(w) == pytest.approx(0.25, abs=1e-3)
    assert np.all(np.diff(w) <= 0)  # the same order as the plain weights
    # already spread: the plain weights, untouched
    flat = np.log(np.linspace(1.0, 2.0, 20))
    assert np.array_equal(tempered(flat, 0.25), np.exp(flat - flat.max()) / np.exp(flat - flat.max()).sum())


def _weighed(ess_floor):
    robot = TwinRobot(3, noise=DEFAULT_NOISE, seed=0)
    pc = ParticleChain(3, n_particles=96, seed=0, ess_floor=ess_floor)
    robot.apply(400.0, 400.0)
    pc.reset(400.0)
    fractions = []
    for ts in (1300.0, 1500.0):
        robot.apply(400.0, ts)
        pc.advance(400.0, ts)
        reading = robot.measure_theta_deg(20)
        pc.weigh(np.array([reading[u] for u in robot.unit_names]), 0.1 / np.sqrt(20))
        fractions.append(effective_fraction(pc.weights))
    return pc, fractions


def test_a_three_unit_cloud_collapses_unless_tempered():
    # three angles read to 0.02 deg against a cloud ~1 deg wide: one or two particles carry
    # the weight; with ess_floor the weights the loop uses keep a quarter of them effective
    _, plain = _weighed(0.0)
    pc, kept = _weighed(0.25)
    assert max(plain) < 0.1
    assert min(kept) >= 0.25 - 1e-3
    assert pc.weights.sum() == pytest.approx(1.0)
