"""A pose model of a tracked chain for the tracker tests, independent of bendmap's
quaternions (scipy): units rotate about a tilted bending-plane normal, sensors mounted askew."""

import numpy as np
from scipy.spatial.transform import Rotation

from bendmap.hardware.angle_calibration import calibration_from_frames
from bendmap.hardware.samples import SensorPose, TrackerFrame

UNITS = ("distal", "middle", "proximal")
PLANE_NORMAL = np.array([0.3, -0.2, 0.93])  # bending-plane normal in the tracker frame


def wxyz(rot):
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
                poses.append(SensorPose(name, wxyz(body * self.mount[name]), (0.0, 0.0, 0.0),
                                        quality))
        self.frame += 1
        return TrackerFrame(host_time_s=float(self.frame), frame_number=self.frame, poses=tuple(poses))


def calibrate(bench, known=19.1):
    straight = [bench.frame_at([0, 0, 0]) for _ in range(3)]
    bent = [bench.frame_at([known] * 3) for _ in range(3)]  # every unit on its stop
    return calibration_from_frames(UNITS, straight, [(known, bent)])
