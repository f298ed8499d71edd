"""A complete simulated bench around a :class:`~bendmap.robot.Robot` (the digital twin): the
simulated devices of :mod:`bendmap.hardware.sim` on one shared tendon state, the tension loop
on the guide, and the tracker calibrated as an operator would on the bench
(:func:`sim_calibration`: straight, then every unit on its stop).
"""

from __future__ import annotations

from bendmap.hardware.angle_calibration import AngleCalibration, calibration_from_frames
from bendmap.hardware.bench import Bench
from bendmap.hardware.sim import SimGuide, SimTendonState, SimTensionSensor, SimTracker, SimWeights
from bendmap.hardware.tension import TensionLoop
from bendmap.robot import Robot

__all__ = ["sim_calibration", "sim_bench"]


def sim_calibration(tracker: SimTracker, weights: SimWeights, guide: SimGuide, *,
                    known_deg: float = 19.1, tl_g: float = 100.0, ts_g: float = 3000.0,
                    n_frames: int = 10) -> AngleCalibration:
    """Calibrate the simulated tracker as an operator would: straight, then on the stops.

    Hangs ``tl_g``, records ``n_frames`` of the straight robot, pulls T_s to ``ts_g`` (far past
    the maximum angle, every unit on its ``known_deg`` stop), records again, and relaxes.
    """
    state = tracker.state
    weights.set_tl(tl_g)
    straight = [tracker.read_frame() for _ in range(n_frames)]
    guide.move_to(state.x_slack_mm + ts_g / state.stiffness_g_per_mm)
    bent = [tracker.read_frame() for _ in range(n_frames)]
    weights.set_tl(tl_g)
    return calibration_from_frames(tuple(state.robot.unit_names), straight, [(known_deg, bent)],
                                   note=f"simulated: straight at T_l = T_s = {tl_g:g} g; stop at "
                                        f"T_s = {ts_g:g} g taken as {known_deg:g} deg")


def sim_bench(robot: Robot, *, seed: int = 0, stiffness_g_per_mm: float = 200.0,
              force_noise_g: float = 0.3, force_resolution_g: float = 0.1,
              travel_mm: tuple[float, float] = (0.0, 100.0),
              tolerance_g: float = 2.0, calibration: AngleCalibration | None = None,
              known_deg: float = 19.1) -> Bench:
    """A complete simulated bench around ``robot``, its tracker calibrated as on the bench.

    Without ``calibration`` the tracker is calibrated by :func:`sim_calibration` (opening and
    closing the simulated devices for it).
    """
    state = SimTendonState(robot, stiffness_g_per_mm=stiffness_g_per_mm, travel_mm=travel_mm)
    tracker = SimTracker(state, seed=seed)
    sensor = SimTensionSensor(state, noise_g=force_noise_g, resolution_g=force_resolution_g,
                              seed=seed)
    guide = SimGuide(state)
    weights = SimWeights(state)
    if calibration is None:
        for d in (tracker, guide, weights):
            d.open()
        calibration = sim_calibration(tracker, weights, guide, known_deg=known_deg)
        for d in (tracker, guide, weights):
            d.close()
    loop = TensionLoop(guide, sensor, gain_mm_per_g=1.0 / stiffness_g_per_mm,
                       tolerance_g=tolerance_g, max_step_mm=(travel_mm[1] - travel_mm[0]) / 4)
    return Bench(n_units=robot.n_units, tracker=tracker, sensor=sensor, actuator=guide,
                 tl_source=weights, loop=loop, calibration=calibration,
                 safe_position_mm=travel_mm[0])
