from dataclasses import replace

import numpy as np
import pytest

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.recorder import AcquisitionPlan, PlannedSweep, SweepRecorder
from bendmap.hardware.resume import resume_state
from bendmap.hardware.runner import ExperimentRunner
from bendmap.hardware.safety import AcquisitionFault, RunSettings
from bendmap.hardware.samples import SensorPose, TrackerFrame
from bendmap.hardware.sim import SimTracker
from bendmap.hardware.sim_bench import sim_bench
from bendmap.hardware.tl_source import HangingWeights
from bendmap.sweeps.io import read_sweeps
from sim_robots import LinearRobot

SETTINGS = RunSettings(ramp_rate_g_per_s=20.0, sample_period_s=1.0, realtime=False)
PLAN = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0), PlannedSweep(1, 1, 300.0),
                    PlannedSweep(2, 2, 200.0)), settings=SETTINGS.plan_settings())


def _run(path, open_bench, plan=PLAN, settings=SETTINGS, resume=None, events=None):
    if resume is None:
        rec = SweepRecorder.create(path, plan, sync_every=4)
    else:
        rec = SweepRecorder.append(path, resume, sync_every=4)
    runner = ExperimentRunner(plan, settings, rec, open_bench,
                              progress=None if events is None else events.append)
    try:
        return runner.run(resume)
    finally:
        rec.close()


def _quiet(n):
    return sim_bench(LinearRobot(n), force_noise_g=0.0)


def test_sweeps_bend_then_release_and_angles_come_back_through_the_tracker(tmp_path):
    p = tmp_path / "s.csv"
    events = []
    report = _run(p, _quiet, events=events)
    assert report.sweeps_completed == [0, 1, 2] and report.tension_limited == {}
    s = read_sweeps(p)
    assert s.sizes() == (1, 2)
    for sid in (0, 1, 2):
        m = (s.sweep_id == sid) & (s.unit == s.unit[s.sweep_id == sid][0])
        ts, d = s.ts_g[m], s.direction[m]
        k = int(np.argmax(ts))
        assert (d[: k + 1] == "bend").all() and (d[k + 1:] == "release").all()
        assert np.all(np.diff(ts[: k + 1]) == 20.0) and np.all(np.diff(ts[k:]) == -20.0)
        assert ts[0] == ts[-1] == PLAN.sweep(sid).tl_g  # starts and ends at T_s = T_l
    # the angle comes back through poses + calibration equal to the robot's own model
    robot = LinearRobot(1)
    robot.tl = 100.0
    m = (s.sweep_id == 0) & (s.direction == "bend")
    for ts, th in zip(s.ts_g[m], s.theta_deg[m], strict=True):
        robot.apply(100.0, ts)
        assert th == pytest.approx(robot.theta[0], abs=1e-3)
    # every unit reached the stop angle at the peak
    peak = (s.sweep_id == 2) & (s.ts_g == s.ts_g[s.sweep_id == 2].max())
    assert (s.theta_deg[peak] >= SETTINGS.stop_angle_deg).all()
    kinds = [e.kind for e in events]
    assert kinds.count("sweep_start") == 3 and kinds.count("sweep_end") == 3
    assert kinds.count("sample") == report.samples_recorded == len(s) // 1 - (s.n_units == 2).sum() // 2


def test_tension_limit_stops_the_rise_and_still_releases(tmp_path):
    settings = RunSettings(ramp_rate_g_per_s=20.0, sample_period_s=1.0, ts_max_g=300.0,
                           realtime=False)
    plan = AcquisitionPlan(sweeps=(PlannedSweep(0, 2, 100.0),), settings=settings.plan_settings())
    report = _run(tmp_path / "s.csv", _quiet, plan=plan, settings=settings)
    assert report.tension_limited == {0: ("distal", "proximal")}
    s = read_sweeps(tmp_path / "s.csv")
    assert s.ts_g.max() == 300.0 and (s.direction == "release").sum() == 2 * 10


class DroppingTracker(SimTracker):
    """Loses the distal sensor for good after ``after`` frames."""

    def __init__(self, *a, after=30, sensor=None, quality=None, **kw):
        super().__init__(*a, **kw)
        self.sensor = sensor or self.state.robot.unit_names[0]
        self.after, self.bad_quality, self.count = after, quality, 0

    def read_frame(self):
        f = super().read_frame()
        self.count += 1
        if self.count <= self.after:
            return f
        poses = tuple(SensorPose.missing_pose(p.name) if p.name == self.sensor and
                      self.bad_quality is None else
                      (SensorPose(p.name, p.quat_wxyz, p.position_mm, self.bad_quality)
                       if p.name == self.sensor else p) for p in f.poses)
        return TrackerFrame(f.host_time_s, f.frame_number, poses)


def _with_tracker(n, **kw):
    b = _quiet(n)
    b.tracker = DroppingTracker(b.tracker.state, **kw)
    return b


def test_lost_sensor_stops_pulling_releases_and_reports(tmp_path):
    p = tmp_path / "s.csv"
    benches = []

    def open_bench(n):
        benches.append(_with_tracker(n, after=60))
        return benches[-1]

    with pytest.raises(AcquisitionFault, match=r"during sweep 1 \(n_units=1, T_l=300 g\) at sample "
                                               r"\d+: tracker: 5 bad frames in a row \(lost sensor\?\)"
                                               r": frame \d+: unit missing; guide halted") as info:
        _run(p, open_bench)
    rep = info.value.report
    assert isinstance(info.value, DeviceError) and rep.safe
    assert "guide moved to its safe position 0 mm (T_s released)" in rep.actions[1]
    state = benches[0].tracker.state
    assert state.x_mm == 0.0 and state.robot.tensions_g == (300.0, 0.0)  # T_s tendon slack
    # every acknowledged sample is on disk, and the file resumes
    st = resume_state(p, PLAN)
    assert st.samples == rep.samples_synced and st.completed == {0}
    assert st.partial.sweep_id == 1


def test_poor_quality_frames_are_rejected_counted_and_fault(tmp_path):
    settings = RunSettings(ramp_rate_g_per_s=20.0, sample_period_s=1.0, realtime=False,
                           max_quality=0.5, max_bad_frames=3)
    plan = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0),), settings=settings.plan_settings())
    events = []
    with pytest.raises(AcquisitionFault, match=r"3 bad frames in a row.*unit quality > 0.5"):
        _run(tmp_path / "s.csv", lambda n: _with_tracker(n, after=10, sensor="base", quality=0.9),
             plan=plan, settings=settings, events=events)
    assert [e.kind for e in events].count("bad_frame") == 3


class MisreadingLoop:
    """The bench's tension loop, whose reading is replaced after ``after`` pulls."""

    def __init__(self, loop, after, reading):
        self.loop, self.after, self.reading, self.count = loop, after, reading, 0

    def pull_to(self, target_g):
        sample = self.loop.pull_to(target_g)
        self.count += 1
        if self.count <= self.after:
            return sample
        return replace(sample, ts_g=self.reading(target_g))

    def __getattr__(self, name):
        return getattr(self.loop, name)


def _misreading(after, reading):
    def open_bench(n):
        b = _quiet(n)
        b.loop = MisreadingLoop(b.loop, after, reading)
        return b
    return open_bench


@pytest.mark.parametrize("reading, match", [
    (lambda target: target + 80.0,  # a slipped tendon: 80 g off, the limit is 50 g
     r"T_s read 320\.0 g where 240\.0 g was commanded \(more than 50 g off\): tendon slip or "
     r"sensor fault"),
    (lambda target: 5100.0,  # beyond ts_max_g = 5000 g plus the 50 g jump allowance
     r"T_s = 5100\.0 g exceeds the tension limit 5000 g \(\+50 g\)"),
])
def test_tension_faults_stop_the_run_and_release(tmp_path, reading, match):
    p = tmp_path / "s.csv"
    # pull 1 sets T_s = T_l, pulls 2-8 are samples 0..6 (100..220 g); sample 7 (240 g) misreads
    with pytest.raises(AcquisitionFault, match=r"during sweep 0 \(n_units=1, T_l=100 g\) at "
                                               r"sample 7: " + match) as info:
        _run(p, _misreading(8, reading))
    rep = info.value.report
    assert rep.safe and "guide moved to its safe position 0 mm (T_s released)" in rep.actions[1]
    # the bad reading is not recorded: every sample on disk was read within the limits
    s = read_sweeps(p, min_samples=1)
    assert len(s) == rep.samples_synced == 7
    assert np.all(np.abs(s.ts_g - (100.0 + 20.0 * s.sample)) <= SETTINGS.ts_jump_g)


def test_resume_continues_exactly_where_it_stopped(tmp_path):
    whole = tmp_path / "whole.csv"
    _run(whole, _quiet)
    part = tmp_path / "part.csv"
    with pytest.raises(AcquisitionFault, match=r"during sweep 1 \(n_units=1, T_l=300 g\) at sample "
                                               r"\d+: tracker: 5 bad frames in a row"):
        _run(part, lambda n: _with_tracker(n, after=80))  # fails in the releasing branch of sweep 1
    st = resume_state(part, PLAN)
    assert st.partial.last_direction == "release"
    report = _run(part, _quiet, resume=st)
    assert report.sweeps_completed == [1, 2]
    a, b = read_sweeps(whole), read_sweeps(part)
    for col in ("n_units", "unit", "direction", "tl_g", "ts_g", "sweep_id", "sample"):
        np.testing.assert_array_equal(getattr(a, col), getattr(b, col))
    np.testing.assert_allclose(a.theta_deg, b.theta_deg, atol=1e-6)  # the replayed history


def test_resume_with_wrong_order_is_refused(tmp_path):
    p = tmp_path / "s.csv"
    with pytest.raises(AcquisitionFault, match=r"during sweep 0 \(n_units=1, T_l=100 g\) at sample "
                                               r"\d+: tracker: 5 bad frames in a row"):
        _run(p, lambda n: _with_tracker(n, after=5))
    st = resume_state(p, PLAN)
    other = AcquisitionPlan(sweeps=(PlannedSweep(1, 1, 300.0), PlannedSweep(0, 1, 100.0),
                         PlannedSweep(2, 2, 200.0)), settings=PLAN.settings)
    rec = SweepRecorder.append(p, st)
    with pytest.raises(DataError, match="the interrupted sweep 0 is not the next one"):
        ExperimentRunner(other, SETTINGS, rec, _quiet).run(st)
    rec.close()


def test_angle_limit_is_a_fault(tmp_path):
    plan = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0),), settings=SETTINGS.plan_settings())
    with pytest.raises(AcquisitionFault, match=r"unit unit at 2\d\.\d\d deg is beyond the angle "
                                               r"limit \+/-22 deg"):
        _run(tmp_path / "s.csv",
             lambda n: sim_bench(LinearRobot(n, gain_deg_per_g=0.15, overshoot_deg=10.0), force_noise_g=0.0,
                                 calibration=_quiet(n).calibration),
             plan=plan, settings=RunSettings(ramp_rate_g_per_s=20.0, sample_period_s=1.0,
                                             stop_angle_deg=21.9, realtime=False))


def test_operator_weights_prompt_and_decline():
    answers = iter(["maybe", "y", "abort"])
    asked = []

    def prompt(msg):
        asked.append(msg)
        return next(answers)

    w = HangingWeights(prompt)
    assert w.set_tl(500) == 500 and w.tl_g == 500
    assert asked[0].startswith("Hang 500 g on the T_l tendon") and "Please answer" in asked[1]
    with pytest.raises(DeviceError, match="operator declined to set T_l = 700 g"):
        w.set_tl(700)


def test_realtime_pacing_sleeps_one_period_per_sample(tmp_path):
    settings = RunSettings(ramp_rate_g_per_s=20.0, sample_period_s=0.5, realtime=True,
                           ts_max_g=180.0)
    plan = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0),), settings=settings.plan_settings())
    now = [0.0]
    slept = []

    def sleep(dt):
        slept.append(dt)
        now[0] += dt

    rec = SweepRecorder.create(tmp_path / "s.csv", plan)
    ExperimentRunner(plan, settings, rec, _quiet, clock=lambda: now[0], sleep=sleep).run()
    rec.close()
    assert slept == [0.5] * len(read_sweeps(tmp_path / "s.csv", min_samples=1))
