import json
import re

import pytest

from bendmap.cli import main
from bendmap.hardware.angle_calibration import load_calibration
from bendmap.sweeps.io import read_sweeps

CONFIG = """
[experiment]
n_units = 2
levels_g = [100, 300]
ramp_rate_g_per_s = 20.0
sample_period_s = 1.0

[safety]
ts_max_g = 6000.0

[sim]
robot = "sim_robots:LinearRobot"
seed = 2
"""


@pytest.fixture
def cfg(tmp_path):
    p = tmp_path / "bench.toml"
    p.write_text(CONFIG)
    return p


def test_acquire_sim_json_report_and_resume_of_a_complete_file(tmp_path, cfg, capsys):
    out = tmp_path / "s.csv"
    assert main(["acquire", "--sim", "--config", str(cfg), "-o", str(out), "--json",
                 "--progress", "none"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["sweeps_completed"] == [0, 1] and rep["samples_in_file"] == rep["samples_recorded"]
    s = read_sweeps(out)
    assert s.sizes() == (2,) and set(s.levels(2)) == {100.0, 300.0}
    assert main(["acquire", "--sim", "--config", str(cfg), "-o", str(out), "--resume", "--json",
                 "--progress", "none"]) == 0
    again = json.loads(capsys.readouterr().out)
    assert again["sweeps_completed"] == [] and again["samples_in_file"] == rep["samples_in_file"]


def test_acquire_progress_jsonl(tmp_path, cfg, capsys):
    out = tmp_path / "s.csv"
    assert main(["acquire", "--sim", "--config", str(cfg), "-o", str(out), "--units", "1",
                 "--levels", "200", "--progress", "jsonl"]) == 0
    events = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    kinds = {e["event"] for e in events}
    assert {"synced", "sweep_start", "sample", "sweep_end"} <= kinds
    synced = [e["samples_synced"] for e in events if e["event"] == "synced"]
    assert synced == sorted(synced) and synced[-1] == sum(e["event"] == "sample" for e in events)
    first = next(e for e in events if e["event"] == "sample")
    assert first["ts_g"] == pytest.approx(200.0, abs=2.0) and first["direction"] == "bend"


@pytest.mark.parametrize("argv, match", [
    (["--units", "1,2"], "a bench holds one robot size per acquisition"),
    (["--sim", "--units", "x"], "--units must be comma-separated integers, got 'x'"),
    (["--sim", "--tl", "100,-3"], r"--tl: T_l level -3 g is outside \(0, 6000\) g"),
    # --tl gets the same limit as the config's levels: never a T_l at or above ts_max_g
    (["--sim", "--units", "1", "--tl", "7000"],
     r"--tl: T_l level 7000 g is outside \(0, 6000\) g: a sweep starts at T_s = T_l, which "
     r"must stay below the tension limit ts_max_g = 6000 g"),
    (["--sim", "--tl", "100,100"], r"--tl: T_l level\(s\) 100 g repeat; give each level once"),
    (["--sim", "--levels", "100,100"], r"--tl: T_l level\(s\) 100 g repeat"),  # old spelling
    (["--sim", "--tl", ","], r"--tl: no T_l level given; give at least one, in \(0, 6000\) g"),
])
def test_acquire_argument_errors(tmp_path, cfg, capsys, argv, match):
    assert main(["acquire", "--config", str(cfg), "-o", str(tmp_path / "s.csv"), *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bendmap acquire: error: ") and len(err.splitlines()) == 1
    assert re.search(match, err)
    assert not (tmp_path / "s.csv").exists()  # refused before anything was recorded


def test_acquire_refuses_to_overwrite(tmp_path, cfg, capsys):
    out = tmp_path / "s.csv"
    out.write_text("precious\n")
    assert main(["acquire", "--sim", "--config", str(cfg), "-o", str(out)]) == 2
    assert "exists; use --resume to continue it or choose another file" in capsys.readouterr().err
    assert out.read_text() == "precious\n"


def test_calibrate_tracker_refuses_a_jammed_joint(tmp_path, capsys):
    bench = tmp_path / "bench.toml"
    bench.write_text(CONFIG.replace("sim_robots:LinearRobot", "sim_robots:JammedRobot"))
    cal = tmp_path / "cal.json"
    assert main(["calibrate-tracker", "--sim", "--config", str(bench), "-o", str(cal)]) == 2
    err = capsys.readouterr().err
    assert len(err.splitlines()) == 1
    assert re.search(r"unit 'distal': the known bend of 19.1 deg measured 5.00 deg \(scale 3.82, "
                     r"plausible 0.8 .. 1.25\): a joint jammed or short of its stop", err)
    assert not cal.exists()


def test_calibrate_tracker_sim_saves_a_reusable_calibration(tmp_path, cfg, capsys):
    cal = tmp_path / "cal.json"
    assert main(["calibrate-tracker", "--sim", "--config", str(cfg), "-o", str(cal), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert set(rep["units"]) == {"distal", "proximal"}
    assert rep["units"]["proximal"]["below"] == "base"
    c = load_calibration(cal)
    assert c.unit_names == ("distal", "proximal")
    assert all(abs(u.scale - 1.0) < 1e-6 for u in c.units.values())  # LinearRobot stops at 19.1
    # reuse it: a run with [sim] calibration = the file
    cfg.write_text(CONFIG + f'calibration = "{cal.name}"\n')
    assert main(["acquire", "--sim", "--config", str(cfg), "-o", str(tmp_path / "s.csv"),
                 "--levels", "100", "--progress", "none"]) == 0


def test_devices_without_config_lists_extras(capsys):
    assert main(["devices", "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["devices"] == []
    assert rep["extras"]["serial (pyserial; GRBL guide, force gauge)"] is True


@pytest.mark.parametrize("progress", [False, True])
def test_calibrate_tracker_on_the_lab_bench_with_the_vendor_library_mocked(tmp_path, monkeypatch,
                                                                           capsys, progress):
    import shutil
    from pathlib import Path

    from bendmap.hardware.angles import theta_from_frame
    from bendmap.hardware.samples import TrackerFrame
    from bendmap.hardware.sim import SimTendonState, SimTracker
    from hw_fakes import VendorTracker, install_vendor
    from sim_robots import LinearRobot

    sim = SimTracker(SimTendonState(LinearRobot(3)), seed=11)
    phase = {"theta": {"distal": 0.0, "middle": 0.0, "proximal": 0.0}}

    class NDITracker(VendorTracker):
        handles = {"distal": 10, "middle": 11, "proximal": 12, "base": 13}

        def poses(self):
            assert self.settings["serial port"] == "/dev/ttyUSB0"
            return {p.name: p.quat_wxyz for p in sim.poses_from_theta(phase["theta"])}

    install_vendor(monkeypatch, NDITracker)
    prompts = []

    def fake_input(msg):
        prompts.append(msg)
        if len(prompts) == 2:  # the operator pulls every unit onto its stop
            phase["theta"] = {"distal": 19.1, "middle": 19.1, "proximal": 19.1}
        return ""

    monkeypatch.setattr("builtins.input", fake_input)
    shutil.copy(Path(__file__).resolve().parents[1] / "examples" / "bench_lab.toml",
                tmp_path / "bench.toml")
    cal = tmp_path / "tracker_calibration.json"
    assert main(["calibrate-tracker", "--config", str(tmp_path / "bench.toml"), "-o", str(cal),
                 "--frames", "3", *(["--progress"] if progress else [])]) == 0
    assert prompts[0].startswith("Let every unit hang straight")
    assert "onto its stop (19.1 deg)" in prompts[1]
    out = capsys.readouterr()
    assert "distal: scale 1.0000, out of plane 0.00 deg, relative to middle" in out.out
    steps = [f"[{k}/6] calibrate-tracker: frame {(k - 1) % 3 + 1} of 3, robot "
             f"{'straight' if k <= 3 else 'on the stops (19.1 deg)'}" for k in range(1, 7)]
    assert out.err.splitlines() == ([
        "recording 3 tracker frames, robot straight", *steps[:3],
        "recording 3 tracker frames, robot on the stops (19.1 deg)", *steps[3:]]
        if progress else [])
    c = load_calibration(cal)
    frame = TrackerFrame(0.0, 1, sim.poses_from_theta({"distal": 4.0, "middle": 8.0,
                                                       "proximal": 12.0}))
    r = theta_from_frame(frame, c)
    assert r.theta_deg == pytest.approx({"distal": 4.0, "middle": 8.0, "proximal": 12.0}, abs=1e-9)
