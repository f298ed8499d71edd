"""Fault tests with the real drivers (Net F/T over UDP, GRBL over a pty, Aurora through a
mocked vendor library) on fakes whose physics is a simulated robot: each fault must end with
the T_s tendon released (or a report saying it could not be) and the samples on disk."""

import socket
import struct
import threading
import types

import pytest

from bendmap.hardware.aurora import AuroraTracker
from bendmap.hardware.bench import Bench
from bendmap.hardware.grbl import GrblGuide
from bendmap.hardware.netft import NetFTSensor
from bendmap.hardware.recorder import AcquisitionPlan, PlannedSweep, SweepRecorder
from bendmap.hardware.resume import resume_state
from bendmap.hardware.runner import ExperimentRunner
from bendmap.hardware.safety import AcquisitionFault, RunSettings
from bendmap.hardware.samples import ForceCalibration
from bendmap.hardware.sim import SimTendonState, SimTracker
from bendmap.hardware.sim_bench import sim_bench
from hw_fakes import FakeGrbl, VendorTracker
from sim_robots import LinearRobot

COUNTS_PER_N = 1_000_000
GF_PER_N = 1000 / 9.80665
SETTINGS = RunSettings(ramp_rate_g_per_s=40.0, sample_period_s=1.0, realtime=False)
PLAN = AcquisitionPlan(sweeps=(PlannedSweep(0, 1, 100.0), PlannedSweep(1, 1, 200.0)),
            settings=SETTINGS.plan_settings())


class PhysicsNetFT:
    """UDP Net F/T whose Fz is the simulated robot's T_s; stops answering after ``answers``."""

    def __init__(self, state, answers=10**9):
        self.state, self.answers = state, answers
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.02)
        self.port = self.sock.getsockname()[1]
        self.requests = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        seq = 0
        while not self.stop.is_set():
            try:
                data, addr = self.sock.recvfrom(64)
            except TimeoutError:
                continue
            if data != b"\x12\x34\x00\x02\x00\x00\x00\x01":
                continue
            self.requests += 1
            if self.requests > self.answers:
                continue
            seq += 1
            fz = round(self.state.robot.tensions_g[1] / GF_PER_N * COUNTS_PER_N)
            self.sock.sendto(struct.pack(">III6i", seq, 10 * seq, 0, 0, 0, fz, 0, 0, 0), addr)

    def close(self):
        self.stop.set()
        self.thread.join()
        self.sock.close()


class PhysicsGrbl(FakeGrbl):
    """GRBL fake whose axis position drives the simulated tendon."""

    def __init__(self, sim, **kw):
        self.sim = sim
        super().__init__(**kw)

    def status_line(self):
        self.sim.x_mm = self.pos
        if self.sim.tl_g == self.sim.tl_g:  # T_l set
            self.sim.apply()
        return super().status_line()


class PhysicsWeights:
    """T_l on the simulated robot: relax it, leave the guide where it is."""

    def __init__(self, state):
        self.state = state

    def open(self):
        pass

    def close(self):
        pass

    @property
    def tl_g(self):
        return self.state.tl_g

    def set_tl(self, tl_g):
        self.state.tl_g = tl_g
        self.state.robot.relax()
        self.state.apply()
        return tl_g


def _vendor(state, drop_after=None):
    """A stand-in for sksurgerynditracker's NDITracker reporting the simulated poses."""
    sim = SimTracker(state, seed=0)
    handles = {name: 10 + i for i, name in enumerate(sim.sensor_names)}

    class Vendor(VendorTracker):
        def poses(self):
            out = {p.name: p.quat_wxyz for p in sim.poses_from_theta(state.robot.measure_theta_deg(1))}
            if drop_after is not None and self.frames > drop_after:
                out["unit"] = None
            return out

    Vendor.handles = handles
    return types.SimpleNamespace(factory=Vendor, handles=handles)


@pytest.fixture
def rig(tmp_path):
    made = []

    def build(netft_answers=10**9, drop_after=None):
        state = SimTendonState(LinearRobot(1), stiffness_g_per_mm=200.0)
        cal = sim_bench(LinearRobot(1), force_noise_g=0.0).calibration  # same seed: same mounts
        ft = PhysicsNetFT(state, answers=netft_answers)
        grbl = PhysicsGrbl(state, position=0.0)
        made.extend([ft, grbl])
        vendor = _vendor(state, drop_after)
        sensor = NetFTSensor("127.0.0.1", ft.port, timeout_s=0.05, retries=1,
                             calibration=ForceCalibration(COUNTS_PER_N, "N"))
        guide = GrblGuide(grbl.path, travel_mm=(0.0, 40.0), feed_mm_per_min=600.0, poll_s=0.0,
                          timeout_s=0.5)
        from bendmap.hardware.tension import TensionLoop
        loop = TensionLoop(guide, sensor, gain_mm_per_g=0.8 / 200.0, tolerance_g=1.0)
        tracker = AuroraTracker(vendor.handles, vendor_factory=vendor.factory)
        bench = Bench(1, tracker, sensor, guide, PhysicsWeights(state), loop, cal,
                      safe_position_mm=0.0)
        return types.SimpleNamespace(bench=bench, state=state, ft=ft, grbl=grbl,
                                     path=tmp_path / "s.csv")

    yield build
    for m in made:
        m.close()


def _run(r):
    rec = SweepRecorder.create(r.path, PLAN, sync_every=4)
    try:
        return ExperimentRunner(PLAN, SETTINGS, rec, lambda n: r.bench).run()
    finally:
        rec.close()


def test_healthy_rig_records_both_sweeps(rig):
    r = rig()
    report = _run(r)
    assert report.sweeps_completed == [0, 1]
    assert b"G90 G1 X0.000 F600.0\n" in r.grbl.received  # released at the end
    assert r.state.x_mm == 0.0
    assert resume_state(r.path, PLAN).completed == {0, 1}


def test_force_sensor_stops_answering(rig):
    r = rig(netft_answers=40)
    with pytest.raises(AcquisitionFault, match=r"Net F/T at 127.0.0.1:\d+: no RDT record within "
                                               r"0.05 s.*guide halted \(feed hold\); guide moved to "
                                               r"its safe position 0 mm \(T_s released\); bench in a "
                                               r"safe state") as info:
        _run(r)
    tail = bytes(r.grbl.received).rsplit(b"!", 1)[1]
    assert tail.endswith(b"G90 G1 X0.000 F600.0\n??")  # feed hold, then the release move
    assert r.state.x_mm == 0.0 and r.state.robot.tensions_g[1] == 0.0
    assert resume_state(r.path, PLAN).samples == info.value.report.samples_synced > 0


def test_guide_alarm_is_reported_unsafe(rig):
    r = rig()
    lines = [0]
    original = r.grbl.on_line

    def on_line(line):
        lines[0] += 1
        if lines[0] == 25:
            r.grbl.alarm_on_move = 1
        original(line)

    r.grbl.on_line = on_line
    with pytest.raises(AcquisitionFault, match=r"ALARM:1 \(hard limit triggered; position lost, "
                                               r"re-home\).*release failed \(.*controller is in "
                                               r"Alarm state.*BENCH NOT SAFE, release the T_s tendon "
                                               r"by hand") as info:
        _run(r)
    assert not info.value.report.safe
    assert b"$X" not in r.grbl.received  # never unlocked behind the operator's back


def test_tracker_drops_a_sensor(rig):
    r = rig(drop_after=30)
    with pytest.raises(AcquisitionFault, match=r"5 bad frames in a row \(lost sensor\?\): frame 35: "
                                               r"unit missing.*bench in a safe state") as info:
        _run(r)
    assert info.value.report.sweep_id == 1 and info.value.report.sample == 7
    assert r.state.x_mm == 0.0
