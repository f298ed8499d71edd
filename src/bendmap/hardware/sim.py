"""Simulated bench devices backed by a :class:`~bendmap.robot.Robot` (the digital twin).

The simulated devices share one :class:`SimTendonState`: the robot, the T_l hanging on it and
the guide position. The T_s tendon is a linear spring between the guide and the robot,
``T_s = k (x - x_slack)``, so the runner's closed tension loop works as on the bench. Each
device implements the same protocol as its real counterpart:

- :class:`SimGuide` (:class:`~bendmap.hardware.protocols.TendonActuator`): moves are
  instantaneous; every move applies the new tensions to the robot (quasi-statically);
- :class:`SimTensionSensor`: the robot's T_s plus seeded Gaussian noise, quantised;
- :class:`SimTracker`: sensor poses built from the robot's measured joint angles
  (``Robot.measure_theta_deg``, which carries the twin's own noise model), with seeded mounting
  rotations of each sensor, a base reference sensor and a tilted bending plane, so the angles
  must come back through :mod:`bendmap.hardware.angles` and its calibration
  (:mod:`bendmap.hardware.angle_calibration`);
- :class:`SimWeights` (:class:`~bendmap.hardware.protocols.TlSource`): hanging a new weight
  relaxes the robot and sets the guide where T_s = T_l, the start state of a sweep (what
  the operator does on the bench).

A complete simulated bench of these devices, its tracker calibrated:
:mod:`bendmap.hardware.sim_bench`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.angle_calibration import BASE_SENSOR
from bendmap.hardware.protocols import DeviceContext
from bendmap.hardware.quaternions import quat_from_axis_angle, quat_multiply
from bendmap.hardware.samples import (
    ActuatorStatus,
    ForceCalibration,
    SensorPose,
    TensionSample,
    TrackerFrame,
)
from bendmap.robot import Robot

__all__ = [
    "SimTendonState",
    "SimGuide",
    "SimTensionSensor",
    "SimTracker",
    "SimWeights",
]


@dataclass
class SimTendonState:
    """State shared by the simulated devices of one bench.

    Attributes
    ----------
    robot : Robot
        The simulated robot (digital twin).
    stiffness_g_per_mm : float
        Spring rate of the T_s tendon [gf/mm].
    travel_mm : (float, float)
        Soft limits of the guide [mm].
    """

    robot: Robot
    stiffness_g_per_mm: float = 200.0
    travel_mm: tuple[float, float] = (0.0, 100.0)
    tl_g: float = math.nan
    x_mm: float = 0.0
    x_slack_mm: float = 0.0
    clock_s: float = 0.0

    def __post_init__(self) -> None:
        if not (math.isfinite(self.stiffness_g_per_mm) and self.stiffness_g_per_mm > 0):
            raise DataError(f"sim stiffness_g_per_mm must be > 0, got {self.stiffness_g_per_mm!r}")

    @property
    def ts_g(self) -> float:
        """T_s the tendon spring gives at the present guide position [gf]."""
        return max(0.0, self.stiffness_g_per_mm * (self.x_mm - self.x_slack_mm))

    def apply(self) -> None:
        """Apply the present tensions to the robot."""
        if math.isnan(self.tl_g):
            raise DeviceError("simulated bench: set T_l before moving the guide")
        self.robot.apply(self.tl_g, self.ts_g)

    def tick(self, dt_s: float = 1.0 / 60.0) -> float:
        """Advance the simulated clock [s] and return it."""
        self.clock_s += dt_s
        return self.clock_s


class _SimDevice(DeviceContext):
    def __init__(self, state: SimTendonState) -> None:
        self.state = state
        self.is_open = False

    def open(self) -> None:
        self.is_open = True

    def close(self) -> None:
        self.is_open = False

    def _check_open(self) -> None:
        if not self.is_open:
            raise DeviceError(f"{type(self).__name__}: not open; call open() first")


class SimGuide(_SimDevice):
    """Simulated linear guide; positions [mm], larger pulls harder."""

    def __init__(self, state: SimTendonState) -> None:
        super().__init__(state)
        self._seq = 0

    @property
    def travel_mm(self) -> tuple[float, float]:
        """Soft limits [mm]."""
        return self.state.travel_mm

    def status(self) -> ActuatorStatus:
        """Always idle (moves are instantaneous)."""
        self._check_open()
        self._seq += 1
        return ActuatorStatus(host_time_s=self.state.clock_s, state="Idle",
                              position_mm=self.state.x_mm, sequence=self._seq)

    def move_to(self, position_mm: float) -> ActuatorStatus:
        """Move to ``position_mm`` and load the robot accordingly."""
        self._check_open()
        lo, hi = self.state.travel_mm
        if not (math.isfinite(position_mm) and lo <= position_mm <= hi):
            raise DeviceError(f"simulated guide: target {position_mm:.3f} mm is outside the soft "
                              f"limits {lo:g}..{hi:g} mm")
        self.state.x_mm = float(position_mm)
        self.state.apply()
        return self.status()

    def jog(self, delta_mm: float) -> ActuatorStatus:
        """Move by ``delta_mm``."""
        return self.move_to(self.state.x_mm + delta_mm)

    def halt(self) -> None:
        """Nothing moves between calls in the simulation; kept for the protocol."""
        self._check_open()


class SimTensionSensor(_SimDevice):
    """T_s of the simulated robot with seeded noise [gf] and resolution [gf]."""

    def __init__(self, state: SimTendonState, *, noise_g: float = 0.3, resolution_g: float = 0.1,
                 seed: int = 0) -> None:
        super().__init__(state)
        if noise_g < 0 or resolution_g <= 0:
            raise DataError(f"sim force sensor: noise_g >= 0 and resolution_g > 0 needed, got "
                            f"{noise_g!r}, {resolution_g!r}")
        self.noise_g = float(noise_g)
        self.resolution_g = float(resolution_g)
        self._rng = np.random.default_rng(seed)
        self._seq = 0
        self._calibration = ForceCalibration(counts_per_unit=1.0 / self.resolution_g, unit="gf")

    @property
    def calibration(self) -> ForceCalibration:
        """Counts of ``resolution_g`` each."""
        return self._calibration

    def read(self) -> TensionSample:
        """One noisy, quantised reading of the robot's T_s."""
        self._check_open()
        ts = self.state.robot.tensions_g[1] + self._rng.normal(0.0, self.noise_g)
        counts = float(round(ts / self.resolution_g))
        self._seq += 1
        return TensionSample(host_time_s=self.state.tick(0.0), sequence=self._seq,
                             ts_g=self._calibration.ts_g(counts), raw=counts)

    def tare(self, n_samples: int = 10) -> ForceCalibration:
        """The simulated sensor has no offset; the tare stays 0."""
        self._check_open()
        return self._calibration


class SimTracker(_SimDevice):
    """Simulated EM tracker: a sensor on every unit and on the base, mounted askew.

    Parameters
    ----------
    state : SimTendonState
    seed : int
        Seeds the mounting rotations, the base orientation and the bending-plane normal.
    mount_deg : float
        Typical mounting misalignment of a sensor [deg].
    quality : float
        Error indicator reported for every pose.
    """

    def __init__(self, state: SimTendonState, *, seed: int = 0, mount_deg: float = 10.0,
                 quality: float = 0.05) -> None:
        super().__init__(state)
        rng = np.random.default_rng(seed + 7919)
        names = tuple(state.robot.unit_names) + (BASE_SENSOR,)
        self._names = names
        self._mount = {n: quat_from_axis_angle(rng.normal(size=3), rng.normal(0, mount_deg))
                       for n in names}
        self._base = quat_from_axis_angle(rng.normal(size=3), rng.uniform(0, 180))
        self._normal = rng.normal(size=3)
        self._normal /= np.linalg.norm(self._normal)
        self._mounts = np.vstack([self._mount[n] for n in names])
        self.quality = float(quality)
        self._frame = 0

    @property
    def sensor_names(self) -> tuple[str, ...]:
        """The units' sensors, distal first, then ``base``."""
        return self._names

    def poses_from_theta(self, theta_deg: dict[str, float]) -> tuple[SensorPose, ...]:
        """Sensor poses for given joint angles [deg] (distal first, relative)."""
        names = self.state.robot.unit_names
        headings = np.cumsum([theta_deg[n] for n in reversed(names)])[::-1]  # distal first
        bodies = quat_multiply(quat_from_axis_angle(self._normal, headings), self._base)
        quats = quat_multiply(np.vstack([bodies, self._base]), self._mounts)
        return tuple(SensorPose(n, tuple(q), (0.0, 0.0, 0.0), self.quality)  # type: ignore[arg-type]
                     for n, q in zip(self._names, quats.tolist(), strict=True))

    def read_frame(self) -> TrackerFrame:
        """One frame from the robot's present (noisy) angles; frames advance at 60 Hz."""
        self._check_open()
        theta = self.state.robot.measure_theta_deg(1)
        self._frame += 1
        return TrackerFrame(host_time_s=self.state.tick(), frame_number=self._frame,
                            poses=self.poses_from_theta(theta))


class SimWeights(_SimDevice):
    """Simulated hanging weights: set T_l, relax the robot, bring the guide to T_s = T_l."""

    @property
    def tl_g(self) -> float:
        """The T_l hanging now [gf]."""
        return self.state.tl_g

    def set_tl(self, tl_g: float) -> float:
        """Hang ``tl_g`` [gf]; the robot starts straight and relaxed with T_s = T_l."""
        self._check_open()
        if not (math.isfinite(tl_g) and tl_g > 0):
            raise DataError(f"T_l must be > 0 g, got {tl_g!r}")
        s = self.state
        s.tl_g = float(tl_g)
        s.robot.relax()
        s.x_mm = s.x_slack_mm + s.tl_g / s.stiffness_g_per_mm  # the T_s tendon taut at T_l
        s.apply()
        return s.tl_g
