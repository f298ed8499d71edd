import copy

import numpy as np
import pytest

from bendmap.control.particles import ParticleChain, effective_fraction, tempered
from bendmap.twin.noise import DEFAULT_NOISE, REASSEMBLED_NOISE, assembly_clearance_mult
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
    """A 0.1 g ramp lands on the same stick-slip steps as a 1 g one.

    Measured at T_l = 800 g: on the break-loose twin (kinetic ratio 0.81) the treads at
    150 g are only 0.13-0.36 deg, a few grams of T_s apart, so there a 1 g increment can merge
    two slips (37 against 38 events over 150-900 g); at 800 g the treads are 0.58-0.96 deg
    and both ramps give the same 22 events, each within 5 % of the smallest tread (0.020 deg
    at most). The first slip is the break-loose one, several treads wide.
    """
    ts = np.arange(800.0, 2800.0, 2.0)
    coarse = _events(TwinRobot(1, step_g=1.0), 800.0, ts)
    fine = _events(TwinRobot(1, step_g=0.1), 800.0, ts)
    assert len(coarse) == len(fine) >= 8
    # the same steps (the last one is cut short by the end of the ramp)
    tread = coarse[1:-1].min()
    assert tread > 0.4
    assert np.allclose(coarse[1:-1], fine[1:-1], rtol=0.0, atol=0.05 * tread)
    assert coarse[0] > 3.0 * tread  # break-loose: the joint at rest needs b M_f,max


def test_a_t_l_dip_at_fixed_t_s_lands_off_the_t_s_lattice():
    """T_l dipped and back at a fixed T_s lands between the angles any T_s ramp reaches.

    On the break-loose twin a dip at 150 g lands within 0.05 deg of a T_s landing (treads of
    0.2-0.3 deg); at 400 g, T_s = 1200 g, the T_s lattice above is 0.36-0.39 deg wide and a
    dip to 0.6 T_l lands 1.30 deg on, 0.19 deg from either neighbour (measured).
    """
    robot = TwinRobot(1)
    robot.apply(400.0, 1200.0)
    before = robot.true_theta_deg()["unit"]
    ramp = copy.deepcopy(robot)
    lattice = [0.0]
    for ts in np.arange(1201.0, 1500.0, 1.0):  # every angle a T_s ramp from here lands on
        ramp.apply(400.0, ts)
        lattice.append(ramp.true_theta_deg()["unit"] - before)
    lattice_deg = np.unique(np.round(lattice, 9))
    treads = np.diff(lattice_deg)
    robot.apply(240.0, 1200.0)    # lower T_l: breakaway at a lower normal force
    robot.apply(400.0, 1200.0)    # back: the joint stays where it landed
    dip = robot.true_theta_deg()["unit"] - before
    assert lattice_deg[0] < dip < lattice_deg[-1]
    assert np.min(np.abs(lattice_deg - dip)) > 0.4 * treads[:6].max()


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


def _trials(pc, robot, tls):
    """Relax, reset, three T_s set-points weighed by readings, per T_l of ``tls``; the
    particles' weighted mean distal assembly multiplier at each trial's start and end."""
    est = []
    for tl in tls:
        robot.relax()
        robot.apply(tl, tl)
        pc.reset(tl)
        est.append(float(pc.assembly_mult[:, 0] @ pc.weights))
        for ts in (tl + 500.0, tl + 800.0, tl + 1100.0):
            robot.apply(tl, ts)
            pc.advance(tl, ts)
            pc.weigh(np.array(list(robot.measure_theta_deg(20).values())), 0.1 / np.sqrt(20))
        est.append(float(pc.assembly_mult[:, 0] @ pc.weights))
    return est


def test_an_assembly_prior_shifts_the_stacked_joints_clearance_only():
    pc = ParticleChain(3, prior=REASSEMBLED_NOISE, n_particles=400, seed=0)
    a = pc.assembly_mult
    assert a.shape == (400, 3) and np.all(a[:, 2] == 1.0)  # the proximal joint sits bolted
    clearance = pc.params.clearance_deg
    shift_deg = clearance * (a[:, :2] - 1.0)
    unfloored = a[:, :2] > 0  # shifts below -clearance are floored at no clearance
    assert np.std(shift_deg[unfloored]) == pytest.approx(1.2, rel=0.25)
    assert np.all(a >= 0.0)
    # without an assembly prior (or for one unit) every multiplier is 1
    assert np.all(ParticleChain(3, n_particles=20, seed=0).assembly_mult == 1.0)
    assert np.all(ParticleChain(1, prior=REASSEMBLED_NOISE, n_particles=20).assembly_mult == 1.0)


@pytest.mark.parametrize("seed", [0, 2])
def test_the_particles_learn_a_chains_assembly_and_carry_it_to_the_next_trial(seed):
    # seed 0: the distal joint's clearance is 2.25x the calibrated one, seed 2: 0.07x; the
    # prior's mean is about 1. One trial's readings pin the assembly down; with
    # carry_assembly the next trial starts from it, without it from the prior again
    out = {}
    for carry in (False, True):
        robot = TwinRobot(2, noise=REASSEMBLED_NOISE, seed=seed)
        # the robot's assembly: the first draw of its seeded generator (TwinRobot)
        true = float(assembly_clearance_mult(REASSEMBLED_NOISE, np.random.default_rng(seed), 2,
                                             robot.params.clearance_deg)[0])
        pc = ParticleChain(2, prior=REASSEMBLED_NOISE, n_particles=96, seed=0,
                           ess_floor=0.25, carry_assembly=carry)
        out[carry] = _trials(pc, robot, (150.0, 400.0))
        assert abs(out[carry][0] - 1.0) < 0.2  # the first trial starts from the prior
        assert abs(out[carry][1] - true) < 0.35 * abs(true - 1.0) + 0.1  # learned
    assert abs(out[True][2] - true) < 0.5 * abs(out[False][2] - true)  # carried
