import json

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bendmap.errors import DataError
from bendmap.hardware.angles import (
    AngleCalibration,
    calibration_from_frames,
    load_calibration,
    save_calibration,
    theta_from_frame,
)
from bendmap.hardware.quaternions import quat_mean, swing_deg_from_quat, twist_deg_from_quat
from bendmap.hardware.samples import SensorPose, TrackerFrame

UNITS = ("distal", "middle", "proximal")
PLANE_NORMAL = np.array([0.3, -0.2, 0.93])  # bending-plane normal in the tracker frame


def _wxyz(rot):
    x, y, z, w = rot.as_quat()
    return (w, x, y, z)


class Bench:
    """Independent pose model (scipy): units rotate about PLANE_NORMAL, sensors mounted askew."""

    def __init__(self, seed=0, gain=1.0, base=True):
        rng = np.random.default_rng(seed)
        self.base_rot = Rotation.from_rotvec(rng.normal(size=3) * 0.5)
        self.mount = {n: Rotation.from_rotvec(rng.normal(size=3) * 0.4) for n in UNITS + ("base",)}
        self.gain = gain
        self.base = base
        self.frame = 0

    def frame_at(self, theta, quality=0.05, missing=(), extra=None):
        """theta: joint angles distal first [deg]."""
        n = PLANE_NORMAL / np.linalg.norm(PLANE_NORMAL)
        poses = []
        heading = 0.0
        bodies = {}
        for name, th in zip(reversed(UNITS), reversed(theta), strict=True):
            heading += th * self.gain
            bodies[name] = Rotation.from_rotvec(np.deg2rad(heading) * n) * self.base_rot
        if extra is not None:  # out-of-plane wobble of the distal unit
            bodies["distal"] = Rotation.from_rotvec(np.deg2rad(extra) * np.cross(n, [1, 0, 0])
                                                    / np.linalg.norm(np.cross(n, [1, 0, 0]))) \
                * bodies["distal"]
        if self.base:
            bodies["base"] = self.base_rot
        for name, body in bodies.items():
            if name in missing:
                poses.append(SensorPose.missing_pose(name))
            else:
                poses.append(SensorPose(name, _wxyz(body * self.mount[name]), (0.0, 0.0, 0.0),
                                        quality))
        self.frame += 1
        return TrackerFrame(host_time_s=float(self.frame), frame_number=self.frame, poses=tuple(poses))


def _calibrate(bench, known=19.1):
    straight = [bench.frame_at([0, 0, 0]) for _ in range(3)]
    bent = [bench.frame_at([known] * 3) for _ in range(3)]  # every unit on its stop
    return calibration_from_frames(UNITS, straight, [(known, bent)])


@pytest.mark.parametrize("base", [True, False])
def test_joint_angles_recovered_with_askew_sensors(base):
    bench = Bench(seed=3, base=base)
    cal = _calibrate(bench)
    rng = np.random.default_rng(1)
    for _ in range(20):
        theta = rng.uniform(-5, 19.1, size=3)
        r = theta_from_frame(bench.frame_at(theta), cal)
        assert r.complete
        np.testing.assert_allclose([r.theta_deg[u] for u in UNITS], theta, atol=1e-9)
    assert cal.units["proximal"].below == ("base" if base else None)
    assert cal.units["distal"].below == "middle"


def test_scale_corrects_a_systematic_gain():
    bench = Bench(seed=4, gain=0.9)  # the tracker sees 90 % of the true rotation
    cal = _calibrate(bench)
    assert cal.units["middle"].scale == pytest.approx(1 / 0.9)
    r = theta_from_frame(bench.frame_at([10.0, 5.0, 1.0]), cal)
    np.testing.assert_allclose([r.theta_deg[u] for u in UNITS], [10.0, 5.0, 1.0], atol=1e-9)


def test_out_of_plane_wobble_barely_changes_the_planar_angle():
    bench = Bench(seed=5)
    cal = _calibrate(bench)
    r = theta_from_frame(bench.frame_at([12, 3, 4], extra=2.0), cal)
    assert abs(r.theta_deg["distal"] - 12.0) < 0.05  # second order in the 2 deg wobble
    assert abs(r.theta_deg["middle"] - 3.0) < 1e-9


def test_missing_and_rejected_are_reported_not_filled():
    bench = Bench(seed=6)
    cal = _calibrate(bench)
    r = theta_from_frame(bench.frame_at([5, 5, 5], missing=("middle",)), cal)
    # the middle sensor is both a unit and the reference of the distal unit
    assert set(r.missing) == {"middle", "distal"} and list(r.theta_deg) == ["proximal"]
    assert not r.complete
    r = theta_from_frame(bench.frame_at([5, 5, 5], quality=0.9), cal, max_quality=0.5)
    assert r.rejected == UNITS and r.theta_deg == {}


def test_calibration_saved_and_reused(tmp_path):
    bench = Bench(seed=7)
    cal = _calibrate(bench)
    p = tmp_path / "cal.json"
    save_calibration(p, cal)
    again = load_calibration(p)
    assert again == cal
    f = bench.frame_at([7, 8, 9])
    assert theta_from_frame(f, again).theta_deg == theta_from_frame(f, cal).theta_deg
    data = json.loads(p.read_text())
    data["schema"] = "other/9"
    p.write_text(json.dumps(data))
    with pytest.raises(DataError, match=r"cal.json: not a tracker calibration \(schema 'other/9'"):
        load_calibration(p)
    p.write_text("{")
    with pytest.raises(DataError, match="cal.json, line 1, column 2: not valid JSON"):
        load_calibration(p)


def test_calibration_errors():
    bench = Bench(seed=8)
    straight = [bench.frame_at([0, 0, 0])]
    with pytest.raises(DataError, match="measured only 0.00 deg; is the sensor attached"):
        calibration_from_frames(UNITS, straight, [(19.1, straight)])
    with pytest.raises(DataError, match="sensor 'middle' is missing"):
        calibration_from_frames(UNITS, [bench.frame_at([0, 0, 0], missing=("middle",))],
                                [(19.1, straight)])
    with pytest.raises(DataError, match="known bend angles must be > 0 deg"):
        calibration_from_frames(UNITS, straight, [(-3.0, straight)])
    with pytest.raises(DataError, match="no units"):
        AngleCalibration.from_dict({"schema": "bendmap.tracker_calibration/1", "units": []})


def test_quaternion_helpers():
    q = np.array(_wxyz(Rotation.from_rotvec([0, 0, np.deg2rad(30)])))
    assert twist_deg_from_quat(q, [0, 0, 1]) == pytest.approx(30)
    assert twist_deg_from_quat(-q, [0, 0, 1]) == pytest.approx(30)  # q and -q: same rotation
    assert swing_deg_from_quat(q, [0, 0, 1]) == pytest.approx(0, abs=1e-9)
    assert swing_deg_from_quat(q, [1, 0, 0]) == pytest.approx(30)
    m = quat_mean(np.array([q, -q, q]))
    np.testing.assert_allclose(m, q, atol=1e-12)
