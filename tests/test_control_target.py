import math

import numpy as np
import pytest

from bendmap.control.method import ClosedLoopMethod
from bendmap.control.settings import ControlSettings
from bendmap.control.target import ClosedLoopController
from bendmap.errors import DataError, DeviceError
from bendmap.twin.noise import DEFAULT_NOISE, NoiseModel
from bendmap.twin.robot import TwinRobot
from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import methods_for_sweeps
from bendmap.validation.settings import ValidationSettings


@pytest.fixture(scope="module")
def bendmap_method():
    return methods_for_sweeps()[1]


class RecordingTwin(TwinRobot):
    """A twin that records every commanded (tl, ts)."""

    def __init__(self, *args, **kw):
        self.commands = []
        super().__init__(*args, **kw)

    def apply(self, tl_g, ts_g):
        self.commands.append((float(tl_g), float(ts_g)))
        super().apply(tl_g, ts_g)


class FixedReading(TwinRobot):
    """A twin whose tracker always reads one value for unit ``unit``."""

    def __init__(self, value, *args, **kw):
        self.value = value
        super().__init__(*args, **kw)

    def measure_theta_deg(self, n_samples=1):
        return {"unit": self.value}


def _controller(m, n=1, **kw):
    return ClosedLoopController(m.hmap, n, ControlSettings(**kw), m.recentre)


def _start(robot, ctl, tl):
    robot.relax()
    robot.apply(tl, tl)
    ctl.reset(tl)


def test_closed_loop_beats_open_loop_on_the_twin_same_seed(bendmap_method):
    s = ValidationSettings(theta_deg=(8.0, 12.0), tl_g=(150.0, 400.0), approach="mixed")
    cl = ClosedLoopMethod(bendmap_method.hmap, recentre=bendmap_method.recentre)
    open_loop = run_validation(TwinRobot(1, noise=DEFAULT_NOISE, seed=3), bendmap_method, s)
    closed = run_validation(TwinRobot(1, noise=DEFAULT_NOISE, seed=3), cl, s)
    a, b = open_loop.summary(), closed.summary()
    assert b["mean_abs_error_deg"] < a["mean_abs_error_deg"]
    assert b["max_commands"] <= 8 and b["mean_commands"] > 1.0
    assert all(r.commands >= 1 for r in closed.rows)


def test_never_commands_past_the_tension_limit_or_the_stop(bendmap_method):
    robot = RecordingTwin(1, noise=DEFAULT_NOISE, seed=1)
    ctl = _controller(bendmap_method, ts_max_g=900.0)
    _start(robot, ctl, 400.0)
    res = ctl.reach(robot, "unit", 16.0, 400.0)
    assert max(ts for _, ts in robot.commands) <= 900.0
    assert res.reason in ("tension_limit", "budget") and not res.reached
    # the map's stop: never beyond the T_s at the calibrated maximum angle
    robot2 = RecordingTwin(1, noise=DEFAULT_NOISE, seed=1)
    ctl2 = _controller(bendmap_method)
    _start(robot2, ctl2, 150.0)
    ctl2.reach(robot2, "unit", 18.5, 150.0)
    cap = ctl2.ts_cap_g(bendmap_method.hmap.branches(1, "unit"), 150.0)
    assert max(ts for _, ts in robot2.commands) <= cap + 1e-9
    assert all(ts >= tl - 1e-9 for tl, ts in robot.commands + robot2.commands)


@pytest.mark.parametrize("budget", [1, 2, 3])
def test_stops_within_the_budget(bendmap_method, budget):
    robot = RecordingTwin(1, noise=DEFAULT_NOISE, seed=0)
    ctl = _controller(bendmap_method, max_commands=budget, tolerance_deg=0.001)
    _start(robot, ctl, 400.0)
    n0 = len(robot.commands)
    res = ctl.reach(robot, "unit", 12.0, 400.0)
    assert res.commands <= budget and len(robot.commands) - n0 == res.commands
    assert len(res.history) == res.commands


def test_reports_unreachable_targets_with_the_reason(bendmap_method):
    robot = RecordingTwin(1, noise=DEFAULT_NOISE, seed=0)
    ctl = _controller(bendmap_method)
    _start(robot, ctl, 400.0)
    n0 = len(robot.commands)
    res = ctl.reach(robot, "unit", 30.0, 400.0)
    assert res.reason == "above_max" and res.commands == 0 and "calibrated maximum" in res.message
    assert math.isnan(res.ts_g) and len(robot.commands) == n0
    res = ctl.reach(robot, "unit", 8.0, 5000.0)
    assert res.reason == "tl_range" and not res.reached


def test_does_not_chase_noise(bendmap_method):
    noisy = NoiseModel(theta_sd_deg=1.0)
    counts = []
    for seed in range(4):
        robot = TwinRobot(1, noise=noisy, seed=seed)
        ctl = _controller(bendmap_method, sensor_sd_deg=1.0, window_samples=4)
        _start(robot, ctl, 400.0)
        res = ctl.reach(robot, "unit", 12.0, 400.0)
        counts.append(res.commands)
        assert res.reason != "budget" or abs(res.error_deg) > ctl.settings.dead_band_deg
    # dead band 2 * 1.0 / sqrt(4) = 1 deg: a few commands, never the whole budget on noise
    assert ControlSettings(sensor_sd_deg=1.0, window_samples=4).dead_band_deg == pytest.approx(1.0)
    assert np.mean(counts) <= 4


def test_implausible_reading_relaxes_and_raises(bendmap_method):
    robot = FixedReading(float("nan"), 1, seed=0)
    ctl = _controller(bendmap_method)
    _start(robot, ctl, 400.0)
    with pytest.raises(DeviceError, match=r"unit unit read nan deg .*robot relaxed"):
        ctl.reach(robot, "unit", 12.0, 400.0)
    assert robot.tensions_g[1] == robot.tensions_g[0]  # relaxed: T_s back to T_l


def test_settings_are_validated():
    with pytest.raises(DataError, match=r"max_commands must be an integer in 1..100, got 0"):
        ControlSettings(max_commands=0)
    with pytest.raises(DataError, match=r"tolerance_deg must be in"):
        ControlSettings(tolerance_deg=-1.0)
    with pytest.raises(DataError, match=r"sure_loose must be in 0..1, got 1.5"):
        ControlSettings(sure_loose=1.5)
    with pytest.raises(DataError, match=r"sure_reserve must be an integer in 0..100, got -1"):
        ControlSettings(sure_reserve=-1)
    with pytest.raises(DataError, match=r"ess_floor must be in 0..1, got 2"):
        ControlSettings(ess_floor=2.0)
    with pytest.raises(DataError, match=r"tempered_units must be an integer in 1..3, got 0"):
        ControlSettings(tempered_units=0)


class FaultyTracker(TwinRobot):
    """A noisy twin whose tracker turns faulty after ``good`` readings: ``kind`` is
    ``frozen`` (repeats its last reading), ``lost`` (the frame raises DeviceError) or
    ``range`` (reads 40 deg)."""

    def __init__(self, kind, good, *args, **kw):
        self.kind, self.good, self.reads, self.last = kind, good, 0, None
        super().__init__(*args, **kw)

    def measure_theta_deg(self, n_samples=1):
        self.reads += 1
        if self.reads <= self.good:
            self.last = super().measure_theta_deg(n_samples)
            return self.last
        if self.kind == "lost":
            raise DeviceError("Aurora: no frame for 0.5 s")
        if self.kind == "range":
            return {"unit": 40.0}
        return dict(self.last)


@pytest.mark.parametrize("kind, match", [
    ("frozen", r"read exactly \(.*\) deg 4 times in a row \(frozen\); robot relaxed"),
    ("lost", r"tracker failed \(Aurora: no frame for 0.5 s\); robot relaxed"),
    ("range", r"unit unit read 40.0 deg \(outside \+/-25 deg"),
])
def test_tracker_faults_stop_relax_and_report(bendmap_method, kind, match):
    # 2 good readings: the feed-forward's settle + window; a tolerance no reading meets
    robot = FaultyTracker(kind, 2, 1, noise=DEFAULT_NOISE, seed=0)
    ctl = _controller(bendmap_method, max_commands=100, tolerance_deg=1e-6, noise_k=0.0)
    _start(robot, ctl, 400.0)
    with pytest.raises(DeviceError, match=match):
        ctl.reach(robot, "unit", 12.3, 400.0)
    assert robot.tensions_g[1] == robot.tensions_g[0]  # released: T_s back to T_l
    assert robot.reads <= 2 + 2 * ctl.settings.frozen_repeats  # 2 reads a measure: no loop


def test_a_noise_free_reading_may_repeat_and_frozen_check_can_be_off(bendmap_method):
    robot = FaultyTracker("frozen", 2, 1, seed=0)  # frozen after the feed-forward
    for kw in ({"sensor_sd_deg": 0.0}, {"frozen_repeats": 0}):
        ctl = _controller(bendmap_method, max_commands=6, **kw)
        _start(robot, ctl, 400.0)
        robot.reads = 0
        res = ctl.reach(robot, "unit", 12.3, 400.0)
        assert res.commands <= 6 and res.reason in ("budget", "tension_limit", "step_floor",
                                                    "reached")
    with pytest.raises(DataError, match=r"frozen_repeats must be 0 \(off\) or 2..1000, got 1"):
        ControlSettings(frozen_repeats=1)


def test_the_lattice_particles_beat_the_map_alone_within_the_budget(bendmap_method):
    # T_l = 800 g, where the steps are widest (at 150 and 400 g both reach the tolerance)
    s = ValidationSettings(theta_deg=(8.0, 12.0), tl_g=(150.0, 800.0), approach="bend")
    out = {}
    for lp in (0, 160):
        m = ClosedLoopMethod(bendmap_method.hmap, ControlSettings(lattice_particles=lp),
                             bendmap_method.recentre)
        out[lp] = run_validation(TwinRobot(1, noise=DEFAULT_NOISE, seed=1), m, s).summary()
    assert out[160]["mean_abs_error_deg"] < out[0]["mean_abs_error_deg"]
    assert out[160]["mean_commands"] <= 4 and out[160]["max_commands"] <= 8


def test_a_t_l_dip_lands_a_chain_unit_between_the_steps_where_offsets_do_not(bendmap_method):
    """A T_l dip reaches a chain target where T_s and the small offset detours stop short.

    The old twin's case (2 units, proximal at 8 deg, T_l = 800 g, ~3 deg treads) reaches
    the tolerance without dips on the break-loose twin (0.09 deg), whose treads are a third
    as wide. Scanned on seeds 0-1, both units, 8/12/16 deg at 400/800 g: the case where dips
    make the difference is seed 1's distal unit at 12 deg, T_l = 400 g: without dips it stops
    at ``step_floor`` 0.14 deg short after the feed-forward, with them it reaches the
    tolerance in 5 commands via a detour. The untempered weights and the fixed rule, and
    no assembly prior (the robot has no assembly scatter).
    """
    errors = {}
    for dips in (0, 2):
        robot = TwinRobot(2, noise=DEFAULT_NOISE, seed=1)
        ctl = _controller(bendmap_method, 2, dip_units=dips, ess_floor=0.0, sure_loose=0.8,
                          assembly_sd_deg=0.0)
        _start(robot, ctl, 400.0)
        res = ctl.reach(robot, "distal", 12.0, 400.0)
        errors[dips] = abs(res.error_deg)
        if dips:
            assert res.reached and res.commands < ctl.settings.max_commands
            assert any(math.isnan(theta) for _, theta in res.history)  # a detour
        else:
            assert res.reason == "step_floor"
    assert errors[0] > 0.1 >= errors[2]


def test_chains_get_particles_per_unit(bendmap_method):
    for n in (1, 3):
        ctl = _controller(bendmap_method, n, lattice_particles=10, ess_floor=0.25,
                          tempered_units=3)
        assert ctl.particles is not None and ctl.particles.n_particles == 10 * n
        assert ctl.particles.ess_floor == (0.25 if n == 3 else 0.0)
    with pytest.raises(DataError, match=r"dip_units must be an integer in 0..3, got 4"):
        ControlSettings(dip_units=4)


def test_a_tempered_cloud_reaches_where_the_collapsed_one_stops_at_step_floor(bendmap_method):
    """3 units, proximal at 12 deg, T_l = 800 g (seed 0): the collapsed cloud spends 7
    commands and stops at ``step_floor`` 0.12 deg off; tempered (a quarter of the particles
    effective) with the loose rule it reaches the tolerance. The old twin's case (distal at
    16 deg, seed 1) ends at ``step_floor`` both ways on the break-loose twin; this one was
    found by scanning seeds 0-1, distal and proximal, 8/12/16 deg at 150/400/800 g. No
    assembly prior (the robot has no assembly scatter)."""
    out = {}
    for floor in (0.0, 0.25):
        robot = TwinRobot(3, noise=DEFAULT_NOISE, seed=0)
        ctl = _controller(bendmap_method, 3, ess_floor=floor, sure_loose=0.5 if floor else 0.8,
                          tempered_units=3, assembly_sd_deg=0.0)
        _start(robot, ctl, 800.0)
        out[floor] = ctl.reach(robot, "proximal", 12.0, 800.0)
    assert out[0.0].reason == "step_floor" and abs(out[0.0].error_deg) > 0.1
    assert out[0.25].reached and out[0.25].commands <= 4


@pytest.mark.parametrize("on", [False, True])
def test_after_a_correction_lands_farther_only_sure_ones_are_taken(bendmap_method, monkeypatch,
                                                                    on):
    # scripted readings 12 deg target: the feed-forward reads 11.0, the first correction
    # 10.0 (farther by 1 deg), then closer each time; the particles' choice is replaced by
    # the first candidate, so only the threshold each call is given differs
    from bendmap.control import target

    thresholds = []

    def first(pc, paths, *args, sure, **kw):
        thresholds.append(sure(1))
        return paths[0]

    monkeypatch.setattr(target, "best_path", first)
    readings = iter([11.0, 10.0, 10.3, 10.6, 10.9, 11.2, 11.5, 11.8])
    robot = TwinRobot(1, noise=DEFAULT_NOISE, seed=0)
    ctl = _controller(bendmap_method, 1, strict_after_worse=on, dip_units=0)
    _start(robot, ctl, 400.0)
    res = ctl.reach(robot, "unit", 12.0, 400.0, measure=lambda: {"unit": next(readings)})
    s = ctl.settings
    assert res.commands == s.max_commands and len(thresholds) >= 4
    assert thresholds[0] == s.sure_loose_for(1) < s.sure_strict  # nothing went wrong yet
    # the second call comes after the landing 1 deg farther: strict from then on when on;
    # off, loose until the end of the budget
    assert thresholds[1] == (s.sure_strict if on else s.sure_loose_for(1))
    assert (set(thresholds[1:]) == {s.sure_strict}) == on


def test_the_particles_prior_knows_the_assembly_and_learns_it(bendmap_method):
    """A reassembled chain (seed 0: the distal joint's clearance 2.25x the calibrated one):
    particles that know no assembly scatter (``assembly_sd_deg=0``, the loop before) are sure
    of predictions that miss and spend the budget; with the assembly prior (the default) the
    loop learns the assembly from the readings and reaches the targets with fewer commands."""
    from bendmap.twin.noise import REASSEMBLED_NOISE

    d = _controller(bendmap_method, 2, lattice_particles=10)
    assert d.particles is not None and d.particles.carry_assembly
    assert d.particles.prior.assembly_clearance_sd_deg == ControlSettings().assembly_sd_deg == 1.2
    s = ValidationSettings(theta_deg=(12.0,), tl_g=(400.0,), approach="bend")
    out = {}
    for sd in (0.0, 1.2):
        m = ClosedLoopMethod(bendmap_method.hmap, ControlSettings(assembly_sd_deg=sd),
                             bendmap_method.recentre)
        out[sd] = run_validation(TwinRobot(2, noise=REASSEMBLED_NOISE, seed=0), m, s).summary()
    assert out[1.2]["mean_abs_error_deg"] < 0.5 * out[0.0]["mean_abs_error_deg"]
    assert out[1.2]["mean_commands"] < out[0.0]["mean_commands"]
    with pytest.raises(DataError, match=r"assembly_sd_deg must be in 0..3, got 4"):
        ControlSettings(assembly_sd_deg=4.0)
    with pytest.raises(DataError, match=r"carry_assembly must be true or false, got 'yes'"):
        ControlSettings(carry_assembly="yes")  # type: ignore[arg-type]


def test_the_feed_forward_from_above_is_weighed_on_the_particles(bendmap_method):
    """A reassembled chain (seed 2: the distal joint's clearance 0.07x the calibrated one),
    the distal unit bent to the map's maximum at T_l = 400 g, then asked for 16 deg from
    above: the map's release lands 2 deg below and the joint stays there (``step_floor``); with
    ``score_feed_forward="moved"`` the particles, weighted by the readings of the way up, send
    a path of their own in its place and it reaches the target. The way up started relaxed
    and is commanded as before (not weighed)."""
    from bendmap.twin.noise import REASSEMBLED_NOISE

    hi = float(bendmap_method.hmap.branches(2, "distal").theta_range_deg(400.0, "bend")[1])
    out, sent = {}, {}
    for mode in ("off", "moved"):
        robot = RecordingTwin(2, noise=REASSEMBLED_NOISE, seed=2)
        ctl = _controller(bendmap_method, 2, score_feed_forward=mode)
        _start(robot, ctl, 400.0)
        up = ctl.reach(robot, "distal", hi, 400.0)
        n_up = len(robot.commands)
        out[mode] = ctl.reach(robot, "distal", 16.0, 400.0)
        assert up.commands == n_up - 1  # the relaxed start's (T_l, T_l), then the way up
        sent[mode] = robot.commands[:n_up], robot.commands[n_up]
    assert sent["off"][0] == sent["moved"][0]  # the way up: the same commands
    assert sent["off"][1] != sent["moved"][1]  # from above: the particles' first command
    assert out["off"].reason == "step_floor" and out["off"].error_deg < -1.5
    assert out["moved"].reached and out["moved"].commands <= 4
    assert len(out["moved"].history) == out["moved"].commands  # a detour's first point: NaN
    with pytest.raises(DataError, match=r"score_feed_forward must be one of off, moved, "
                                        r"always, got 'yes'"):
        ControlSettings(score_feed_forward="yes")


@pytest.mark.parametrize("mode, weighed", [("off", 0), ("moved", 0), ("always", 1)])
def test_from_the_relaxed_start_only_always_weighs_the_feed_forward(bendmap_method, monkeypatch,
                                                                    mode, weighed):
    # one bend trial from the relaxed start; the particles' scoring is counted, not changed
    from bendmap.control import target

    calls = []
    real = target.scored_feed_forward

    def counted(pc, ff, *args, **kw):
        calls.append(ff)
        return real(pc, ff, *args, **kw)

    monkeypatch.setattr(target, "scored_feed_forward", counted)
    robot = TwinRobot(1, noise=DEFAULT_NOISE, seed=0)
    ctl = _controller(bendmap_method, 1, score_feed_forward=mode)
    _start(robot, ctl, 400.0)
    ctl.reach(robot, "unit", 12.0, 400.0)
    assert len(calls) == weighed
