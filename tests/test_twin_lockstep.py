"""Protocols in lock step (bendmap.twin.lockstep): their twins' moves stepped together, the
results bit-identical to every protocol run alone on a TwinRobot. Every test runs on both
twin kernels: numpy (cooperative threads) and numba (the jobs one after the other)."""

import threading

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.lockstep import LockstepRobot, joint_set_from_sets, run_in_lockstep
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.params import shipped_twin_params
from bendmap.twin.robot import TwinRobot

P = shipped_twin_params()
pytestmark = pytest.mark.usefixtures("kernel")  # conftest: both kernels


def _walk(robot, moves):
    """A protocol that decides each move from what it measured (as the validation does)."""
    seen = []
    for tl, ts in moves:
        robot.relax()
        robot.apply(tl, tl)
        robot.apply(tl, ts)
        got = robot.measure_theta_deg(5)
        seen.append(dict(got))
        back = ts - 40.0 * (sum(got.values()) > 20.0)  # a branch on the measurement
        robot.apply(tl, max(back, tl))
        seen.append(robot.true_theta_deg())
    return seen


CASES = [(1, 3, [(150.0, 600.0), (400.0, 1500.0)]),
         (3, 5, [(800.0, 2600.0), (150.0, 900.0), (400.0, 1200.0)]),
         (2, 8, [(400.0, 1900.0)])]


def test_lockstep_protocols_match_each_run_alone_bit_for_bit():
    # the third robot has another tendon arm: its moves are stepped in a group of their own
    params = [P, P.with_values(friction_scale=tuple(1.2 * f for f in P.friction_scale)),
              P.with_values(arm_mm=P.arm_mm + 0.5)]
    alone = [_walk(TwinRobot(n, p, noise=DEFAULT_NOISE, seed=s), moves)
             for (n, s, moves), p in zip(CASES, params, strict=True)]

    def job(n, p, s, moves):
        return lambda ls: _walk(LockstepRobot(ls, n, p, noise=DEFAULT_NOISE, seed=s), moves)

    out = run_in_lockstep([job(n, p, s, m) for (n, s, m), p in zip(CASES, params, strict=True)])
    assert [o.get() for o in out] == alone
    assert all(o.error is None for o in out)


def test_a_failing_protocol_is_reported_and_the_others_finish():
    def bad(ls):
        robot = LockstepRobot(ls, 2, P, seed=1)
        robot.apply(100.0, 500.0)
        robot.apply(100.0, -5.0)

    good = lambda ls: _walk(LockstepRobot(ls, 1, P, seed=2), [(150.0, 600.0)])  # noqa: E731
    out = run_in_lockstep([bad, good])
    with pytest.raises(DataError, match=r"ts_g=-5.0 is outside"):
        out[0].get()
    assert out[1].get() == _walk(TwinRobot(1, P, seed=2), [(150.0, 600.0)])


def test_joint_sets_are_joined_in_order_and_must_share_their_scalars():
    a = joint_set_from_params(P, [2])
    b = joint_set_from_params(P, [1], friction_mult=np.array([1.5]))
    ab = joint_set_from_sets([a, b])
    assert len(ab) == 3 and ab.fric_mm[2] == b.fric_mm[0] and ab.fric_mm[0] == a.fric_mm[0]
    assert not ab.fric_mm.flags.writeable
    other = joint_set_from_params(P.with_values(arm_mm=P.arm_mm + 1.0), [1])
    with pytest.raises(DataError, match=r"joint sets differ in arm_mm"):
        joint_set_from_sets([a, other])


def test_a_lockstep_robot_outside_its_job_refuses_to_move():
    robots = []
    run_in_lockstep([lambda ls: robots.append(LockstepRobot(ls, 1, P, seed=0))])
    with pytest.raises(DataError, match=r"a LockstepRobot moves only inside the job"):
        robots[0].apply(100.0, 300.0)


def test_the_jobs_run_in_threads_on_numpy_and_in_the_caller_on_the_compiled_twin(kernel):
    where = []

    def job(ls):
        where.append(threading.get_ident())
        robot = LockstepRobot(ls, 2, P, seed=1)
        robot.apply(300.0, 1500.0)
        return ls.alone

    out = run_in_lockstep([job, job])
    assert [o.get() for o in out] == [kernel == "numba"] * 2
    assert (set(where) == {threading.get_ident()}) == (kernel == "numba")
