"""The safety contract of an acquisition (bendmap.hardware.safety, enforced by the runner):
every exit path of a run, whatever raised and whenever a signal came, ends with T_s released
and a one-line fault report; limits cannot be bypassed; implausible calibrations are refused."""

import os
import signal

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.hardware.angle_calibration import calibration_from_frames
from bendmap.hardware.recorder import AcquisitionPlan, PlannedSweep, SweepRecorder
from bendmap.hardware.resume import resume_state
from bendmap.hardware.runner import ExperimentRunner
from bendmap.hardware.safety import (
    AcquisitionFault,
    RunSettings,
    TerminationRequested,
    cause_of,
    check_levels_g,
    signals_deferred,
    terminate_raises,
)
from bendmap.hardware.sim import SimGuide
from bendmap.hardware.sim_bench import sim_bench
from sim_robots import JammedRobot, LinearRobot

SETTINGS = RunSettings(ramp_rate_g_per_s=40.0, sample_period_s=1.0, realtime=False,
                       ts_max_g=3000.0)
# two robot sizes, so that "between sizes" is a phase
PLAN = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0), PlannedSweep(1, 1, 300.0),
                    PlannedSweep(2, 2, 200.0)), settings=SETTINGS.plan_settings())


class Trap:
    """Raises (or signals) at the ``after``-th call of one device method of a bench."""

    def __init__(self, where, after, action):
        self.where, self.after, self.action, self.calls = where, after, action, 0

    def arm(self, bench):
        obj_name, meth = self.where.split(".")
        obj = bench if obj_name == "bench" else getattr(bench, obj_name)
        original = getattr(obj, meth)

        def trapped(*args, **kw):
            self.calls += 1
            if self.calls == self.after:
                self.action()
            return original(*args, **kw)

        setattr(obj, meth, trapped)


def _run(path, trap=None, *, size_trap=None, benches=None, plan=PLAN):
    benches = [] if benches is None else benches

    def open_bench(n):
        if size_trap is not None and size_trap[0] == n:
            size_trap[1]()
        b = sim_bench(LinearRobot(n), force_noise_g=0.0)
        b.x_built_mm = b.tracker.state.x_mm
        if trap is not None:
            trap.arm(b)
        benches.append(b)
        return b

    rec = SweepRecorder.create(path, plan, sync_every=4)
    try:
        return ExperimentRunner(plan, SETTINGS, rec, open_bench).run()
    finally:
        rec.close()


def _raise(exc):
    def action():
        raise exc
    return action


def _signal(sig):
    def action():
        os.kill(os.getpid(), sig)
    return action


def _assert_released(info, benches):
    rep = info.value.report
    assert rep.safe, rep.summary()
    state = benches[-1].tracker.state
    if any("no tension had been applied" in a for a in rep.actions):
        # stopped while the bench was opening: the guide was never reached, nor moved
        assert state.x_mm == benches[-1].x_built_mm
    else:
        assert any("T_s released" in a for a in rep.actions)
        assert state.x_mm == benches[-1].safe_position_mm
        assert state.robot.tensions_g[1] == 0.0  # the T_s tendon is slack
    summary = info.value.report.summary()
    assert "\n" not in summary and "bench in a safe state" in summary
    return rep


# --- any exception type in any device --------------------------------------------------------
@pytest.mark.parametrize("where, after", [
    ("tracker.read_frame", 7),
    ("sensor.read", 5),
    ("actuator.move_to", 4),
    ("tl_source.set_tl", 2),
])
@pytest.mark.parametrize("exc", [ZeroDivisionError("division by zero"), KeyError("port"),
                                 OSError(5, "Input/output error"), RuntimeError("boom")])
def test_any_exception_in_any_device_releases_and_reports(tmp_path, where, after, exc):
    benches = []
    with pytest.raises(AcquisitionFault,
                       match=rf"unexpected {type(exc).__name__} in a device or the robot") as info:
        _run(tmp_path / "s.csv", Trap(where, after, _raise(exc)), benches=benches)
    rep = _assert_released(info, benches)
    assert isinstance(info.value.__cause__, type(exc))
    # every sample acknowledged before the fault is on disk, and the file resumes
    assert resume_state(tmp_path / "s.csv", PLAN).samples == rep.samples_synced


def test_exception_inside_the_robot_releases(tmp_path):
    benches = []

    class Broken(LinearRobot):
        def apply(self, tl_g, ts_g):
            if tl_g == 300.0 and ts_g > 400:  # in the second sweep, not in calibration
                raise ZeroDivisionError("float division by zero")
            super().apply(tl_g, ts_g)

    def open_bench(n):
        benches.append(sim_bench(Broken(n), force_noise_g=0.0))
        return benches[-1]

    rec = SweepRecorder.create(tmp_path / "s.csv", PLAN, sync_every=4)
    with pytest.raises(AcquisitionFault, match="unexpected ZeroDivisionError") as info:
        try:
            ExperimentRunner(PLAN, SETTINGS, rec, open_bench).run()
        finally:
            rec.close()
    rep = _assert_released(info, benches)
    assert rep.sweep_id == 1 and rep.samples_synced > 0


# --- SIGINT and SIGTERM at every phase --------------------------------------------------------
PHASES = [
    ("bench.open", 1),             # while the bench opens
    ("tl_source.set_tl", 1),       # setting T_l of the first sweep
    ("tracker.read_frame", 3),     # bending
    ("tracker.read_frame", 40),    # releasing (the first sweep has ~30 bending samples)
]


@pytest.mark.parametrize("where, after", PHASES)
@pytest.mark.parametrize("sig, cause", [(signal.SIGINT, r"interrupted by the operator \(Ctrl-C\)"),
                                        (signal.SIGTERM, r"terminated \(SIGTERM\)")])
def test_signal_at_every_phase_releases(tmp_path, where, after, sig, cause):
    benches = []
    with pytest.raises(AcquisitionFault, match=cause) as info:
        _run(tmp_path / "s.csv", Trap(where, after, _signal(sig)), benches=benches)
    _assert_released(info, benches)
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL  # the handler is uninstalled


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_during_the_final_release_of_a_size(tmp_path, sig):
    """The move to the safe position that ends a size is interrupted: released all the same."""
    benches = []
    # move_to is called once per T_s step by the tension loop; the last call of size 1 is the
    # final release; trap a call late in the first size
    calls = []

    def open_bench(n):
        b = sim_bench(LinearRobot(n), force_noise_g=0.0)
        original = b.actuator.move_to

        def move_to(x):
            calls.append(x)
            if x == b.safe_position_mm and n == 1 and len(calls) > 10:
                os.kill(os.getpid(), sig)
            return original(x)

        b.actuator.move_to = move_to
        benches.append(b)
        return b

    rec = SweepRecorder.create(tmp_path / "s.csv", PLAN, sync_every=4)
    with pytest.raises(AcquisitionFault) as info:
        try:
            ExperimentRunner(PLAN, SETTINGS, rec, open_bench).run()
        finally:
            rec.close()
    rep = _assert_released(info, benches)
    assert rep.n_units == 1 and rep.sweep_id is None  # after the sweeps of size 1
    assert len(benches) == 1  # size 2 was never started


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_between_sizes_is_a_fault_before_the_next_bench(tmp_path, sig):
    benches = []
    with pytest.raises(AcquisitionFault, match="the bench could not be built; no device was moved"):
        _run(tmp_path / "s.csv", size_trap=(2, _signal(sig)), benches=benches)
    # size 1 ended released; nothing of size 2 was built
    assert len(benches) == 1 and benches[0].tracker.state.robot.tensions_g[1] == 0.0
    assert resume_state(tmp_path / "s.csv", PLAN).completed == {0, 1}


def test_a_second_ctrl_c_does_not_stop_the_release(tmp_path):
    benches = []
    state = {"n": 0}

    class Stubborn(SimGuide):
        def move_to(self, position_mm):
            state["n"] += 1
            if state["n"] == 5:
                raise KeyboardInterrupt  # the first Ctrl-C, while pulling
            if position_mm == 0.0 and state["n"] > 5:
                os.kill(os.getpid(), signal.SIGINT)  # a second one, during the release
            return super().move_to(position_mm)

    def open_bench(n):
        b = sim_bench(LinearRobot(n), force_noise_g=0.0)
        b.actuator.__class__ = Stubborn
        benches.append(b)
        return b

    rec = SweepRecorder.create(tmp_path / "s.csv", PLAN, sync_every=4)
    with pytest.raises(AcquisitionFault, match="interrupted by the operator") as info:
        try:
            ExperimentRunner(PLAN, SETTINGS, rec, open_bench).run()
        finally:
            rec.close()
    _assert_released(info, benches)
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


# --- limits that cannot be bypassed -----------------------------------------------------------
def test_a_plan_above_the_tension_limit_is_refused_before_any_device_opens(tmp_path):
    plan = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0), PlannedSweep(1, 1, 7000.0)),
                settings=SETTINGS.plan_settings())
    opened = []
    rec = SweepRecorder.create(tmp_path / "s.csv", plan, sync_every=4)
    with pytest.raises(DataError, match=r"planned sweep 1: T_l = 7000 g is outside \(0, 3000\) g, "
                                        r"the tension limit ts_max_g; nothing was pulled"):
        try:
            ExperimentRunner(plan, SETTINGS, rec, lambda n: opened.append(n)).run()
        finally:
            rec.close()
    assert opened == []


@pytest.mark.parametrize("levels, match", [
    ((), r"no T_l level given; give at least one, in \(0, 3000\) g"),
    ((100.0, 3000.0), r"T_l level 3000 g is outside \(0, 3000\) g"),
    ((100.0, float("nan")), r"T_l level nan g is outside"),
    ((-1.0,), r"T_l level -1 g is outside"),
    ((100.0, 200.0, 100.0), r"T_l level\(s\) 100 g repeat"),
])
def test_check_levels(levels, match):
    with pytest.raises(DataError, match=r"^src: " + match):
        check_levels_g(levels, SETTINGS, "src")


def test_check_levels_returns_the_levels_as_floats():
    assert check_levels_g([100, 250], SETTINGS, "x") == (100.0, 250.0)


# --- the helpers -----------------------------------------------------------------------------
def test_cause_of_names_the_kind():
    assert cause_of(KeyboardInterrupt()) == "interrupted by the operator (Ctrl-C)"
    assert cause_of(TerminationRequested()) == "terminated (SIGTERM)"
    assert cause_of(DataError("bad value")) == "bad value"
    assert cause_of(ValueError("x")) == "unexpected ValueError in a device or the robot: x"


def test_terminate_raises_only_while_active():
    with pytest.raises(TerminationRequested), terminate_raises():
        os.kill(os.getpid(), signal.SIGTERM)
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_signals_deferred_holds_both_signals():
    with signals_deferred():
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGTERM)
        done = True  # reached: neither signal interrupted the block
    assert done and signal.getsignal(signal.SIGINT) is signal.default_int_handler


# --- calibration plausibility -----------------------------------------------------------------
def test_a_joint_jammed_during_calibration_is_refused():
    with pytest.raises(DataError, match=r"unit 'unit': the known bend of 19.1 deg measured 5.00 deg "
                                        r"\(scale 3.82, plausible 0.8 .. 1.25\): a joint jammed"):
        sim_bench(JammedRobot(1), force_noise_g=0.0)


def test_a_healthy_calibration_has_a_scale_near_one():
    cal = sim_bench(LinearRobot(3), force_noise_g=0.0).calibration
    scales = np.array([u.scale for u in cal.units.values()])
    assert np.all(np.abs(scales - 1.0) < 0.05)


def test_scale_range_is_a_parameter():
    bench = sim_bench(LinearRobot(1), force_noise_g=0.0)
    tracker = bench.tracker
    state = tracker.state
    tracker.open()
    bench.tl_source.open()
    bench.actuator.open()
    bench.tl_source.set_tl(100.0)
    straight = [tracker.read_frame() for _ in range(3)]
    bench.actuator.move_to(state.x_slack_mm + 3000.0 / state.stiffness_g_per_mm)
    bent = [tracker.read_frame() for _ in range(3)]
    # the unit really is on its 19.1 deg stop; told it is at 10 deg, the scale is ~0.52
    with pytest.raises(DataError, match=r"scale 0.52, plausible 0.8 .. 1.25"):
        calibration_from_frames(("unit",), straight, [(10.0, bent)])
    cal = calibration_from_frames(("unit",), straight, [(10.0, bent)], scale_range=(0.5, 2.0))
    assert cal.units["unit"].scale == pytest.approx(10.0 / 19.1, rel=0.02)


def test_a_ramp_step_too_small_to_ever_end_a_sweep_is_refused():
    from bendmap.hardware.safety import RunSettings

    with pytest.raises(DataError, match=r"ramp_rate_g_per_s x sample_period_s = 1e-300 g per "
                                        r"sample: a sweep up to ts_max_g = 5000 g would take "
                                        r"more than 1000000 samples"):
        RunSettings(ramp_rate_g_per_s=1e-300)
    assert RunSettings(ramp_rate_g_per_s=0.01).step_g == 0.01  # 500000 samples: allowed
