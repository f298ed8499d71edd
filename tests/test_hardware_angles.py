import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import bendmap.hardware.angle_calibration as angle_calibration
import bendmap.hardware.angles as angles
from _tracker_poses import UNITS, Bench, calibrate, wxyz
from bendmap.hardware.angles import theta_from_frame
from bendmap.hardware.quaternions import quat_mean, swing_deg_from_quat, twist_deg_from_quat


@pytest.mark.parametrize("base", [True, False])
def test_joint_angles_recovered_with_askew_sensors(base):
    bench = Bench(seed=3, base=base)
    cal = calibrate(bench)
    rng = np.random.default_rng(1)
    for _ in range(20):
        theta = rng.uniform(-5, 19.1, size=3)
        r = theta_from_frame(bench.frame_at(theta), cal)
        assert r.complete
        np.testing.assert_allclose([r.theta_deg[u] for u in UNITS], theta, atol=1e-9)
    assert cal.units["proximal"].below == ("base" if base else None)
    assert cal.units["distal"].below == "middle"


def test_out_of_plane_wobble_barely_changes_the_planar_angle():
    bench = Bench(seed=5)
    cal = calibrate(bench)
    r = theta_from_frame(bench.frame_at([12, 3, 4], extra=2.0), cal)
    assert abs(r.theta_deg["distal"] - 12.0) < 0.05  # second order in the 2 deg wobble
    assert abs(r.theta_deg["middle"] - 3.0) < 1e-9


def test_missing_and_rejected_are_reported_not_filled():
    bench = Bench(seed=6)
    cal = calibrate(bench)
    r = theta_from_frame(bench.frame_at([5, 5, 5], missing=("middle",)), cal)
    # the middle sensor is both a unit and the reference of the distal unit
    assert set(r.missing) == {"middle", "distal"} and list(r.theta_deg) == ["proximal"]
    assert not r.complete
    r = theta_from_frame(bench.frame_at([5, 5, 5], quality=0.9), cal, max_quality=0.5)
    assert r.rejected == UNITS and r.theta_deg == {}


def test_quaternion_helpers():
    q = np.array(wxyz(Rotation.from_rotvec([0, 0, np.deg2rad(30)])))
    assert twist_deg_from_quat(q, [0, 0, 1]) == pytest.approx(30)
    assert twist_deg_from_quat(-q, [0, 0, 1]) == pytest.approx(30)  # q and -q: same rotation
    assert swing_deg_from_quat(q, [0, 0, 1]) == pytest.approx(0, abs=1e-9)
    assert swing_deg_from_quat(q, [1, 0, 0]) == pytest.approx(30)
    m = quat_mean(np.array([q, -q, q]))
    np.testing.assert_allclose(m, q, atol=1e-12)


def test_the_calibration_is_still_importable_from_angles():
    for name in ("AngleCalibration", "UnitCalibration", "calibration_from_frames",
                 "load_calibration", "save_calibration", "chain_below", "BASE_SENSOR",
                 "SCALE_RANGE", "CALIBRATION_SCHEMA"):
        assert getattr(angles, name) is getattr(angle_calibration, name)
