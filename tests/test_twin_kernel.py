"""The compiled twin kernel (bendmap.twin.kernel): the same angles and flags, bit for bit, as
the numpy path of bendmap.twin.batch.theta_from_ramps (itself checked against the
increment-by-increment reference in test_twin_batch.py), and the backend switch."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.twin import kernel
from bendmap.twin.batch import theta_from_ramps
from bendmap.twin.chain import step_joints, theta_from_history
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.robot import TwinRobot
from test_twin_batch import CASES, _joints, _ramps

pytest.importorskip("numba")
COMPILED = [c for c in CASES if CASES[c].overshoot == 0]


def _run(monkeypatch, name, js, chains, theta, points, step_g):
    monkeypatch.setenv("BENDMAP_KERNEL", name)
    out = []
    for a, b in zip(points[:-1], points[1:], strict=True):
        res = theta_from_ramps(js, chains, theta, a, b, step_g=step_g)
        out.append(res)
        theta = res.theta_deg
    return out


@pytest.mark.parametrize("case", COMPILED)
@pytest.mark.parametrize("step_g", [1.0, 2.5])
def test_compiled_ramps_equal_the_numpy_path_bit_for_bit(monkeypatch, case, step_g):
    chains = [1, 2, 3, 3, 2, 1, 3, 1, 3, 3]
    js, _ = _joints(CASES[case], chains, seed=5)
    owner = np.repeat(np.arange(len(chains)), chains)
    points = _ramps(np.random.default_rng(23), len(chains), 6)
    theta = step_joints(js, np.zeros(len(js)), points[0][owner, 0],
                        points[0][owner, 1]).theta_deg
    fast = _run(monkeypatch, "numba", js, chains, theta, points, step_g)
    slow = _run(monkeypatch, "numpy", js, chains, theta, points, step_g)
    for f, s in zip(fast, slow, strict=True):
        for field in ("theta_deg", "slipped", "m_t", "normal_n"):
            assert np.array_equal(getattr(f, field), getattr(s, field)), (case, field)
    assert len({tuple(f.theta_deg) for f in fast}) > 3  # the chains moved ramp after ramp
    assert np.abs(fast[-1].theta_deg).max() > 5.0


def test_compiled_ramp_equals_the_increment_by_increment_reference(monkeypatch):
    monkeypatch.setenv("BENDMAP_KERNEL", "numba")
    js, _ = _joints(CASES["shipped"], [3], seed=2)
    theta = np.zeros(3)
    now = np.array([300.0, 300.0])
    for nxt in ([300.0, 2500.0], [300.0, 900.0], [250.0, 1700.0]):
        res = theta_from_ramps(js, [3], theta, now[None, :], np.array([nxt]))
        ref = theta_from_history(js, np.array([now, nxt]), theta0_deg=theta)
        assert np.array_equal(res.theta_deg, ref.theta_deg)
        assert np.array_equal(res.slipped, ref.slipped)
        theta, now = res.theta_deg, np.array(nxt)


def test_a_validation_robot_reads_the_same_angles_on_both_paths(monkeypatch):
    got = {}
    for name in ("numba", "numpy"):
        monkeypatch.setenv("BENDMAP_KERNEL", name)
        robot = TwinRobot(3, noise=DEFAULT_NOISE, seed=4)
        got[name] = []
        for tl, ts in [(150.0, 150.0), (150.0, 900.0), (400.0, 2200.0), (400.0, 600.0),
                       (800.0, 3000.0)]:
            robot.apply(tl, ts)
            got[name].append(list(robot.measure_theta_deg().values()))
    assert got["numba"] == got["numpy"]
    assert max(abs(v) for v in got["numba"][-1]) > 5.0


def test_the_backend_switch_is_the_shared_one():
    from bendmap import _compiled

    assert kernel.backend is _compiled.backend and kernel.BACKENDS == _compiled.BACKENDS


def test_the_compiled_kernel_refuses_the_dynamic_overshoot():
    js, _ = _joints(CASES["overshoot"], [2], seed=1)
    ramp = np.array([[100.0, 100.0]])
    with pytest.raises(DataError, match="no dynamic overshoot"):
        kernel.theta_from_ramps_compiled(js, np.array([2]), np.zeros(2), ramp, ramp + 50,
                                         np.array([50]))
