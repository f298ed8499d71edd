import pytest

from bendmap.errors import DataError
from bendmap.hardware.bench_robot import BenchRobot
from bendmap.hardware.safety import AcquisitionFault, RunSettings
from bendmap.hardware.sim_bench import sim_bench
from bendmap.robot import Robot
from bendmap.twin.robot import TwinRobot


def _robot(**kw):
    bench = sim_bench(TwinRobot(1, seed=0))
    return BenchRobot(bench, RunSettings(ramp_rate_g_per_s=20.0, realtime=False, **kw))


def test_bench_robot_is_a_robot_and_follows_commands():
    with _robot() as r:
        assert isinstance(r, Robot) and r.unit_names == ("unit",)
        r.apply(400.0, 400.0)
        r.apply(400.0, 1500.0)
        assert r.tensions_g == (400.0, 1500.0)
        assert r.measure_theta_deg(3)["unit"] > 5.0
        r.relax()
        assert r.tensions_g == (400.0, 400.0)


def test_tension_limit_refused_before_moving():
    with _robot(ts_max_g=1000.0) as r:
        r.apply(400.0, 400.0)
        with pytest.raises(DataError, match=r"ts_g = 1200.0 is outside \(0, 1000\] g"):
            r.apply(400.0, 1200.0)
        assert r.tensions_g == (400.0, 400.0)


def test_frozen_tracker_faults_and_releases():
    r = _robot()
    with r:
        r.apply(400.0, 1200.0)
        frame = r.bench.tracker.read_frame()
        r.bench.tracker.read_frame = lambda: frame
        with pytest.raises(AcquisitionFault, match=r"frozen reading.*T_s released"):
            r.measure_theta_deg(10)
        assert r.bench.actuator.status().position_mm == r.bench.safe_position_mm
