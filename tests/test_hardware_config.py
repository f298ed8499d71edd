import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from bendmap.cli import main
from bendmap.errors import DataError
from bendmap.hardware.aurora import AuroraTracker
from bendmap.hardware.build import devices_from_config, plan_from_config, sim_bench_from_config
from bendmap.hardware.config import config_from_dict, load_config
from bendmap.hardware.grbl import GrblGuide
from bendmap.hardware.lab import lab_bench_from_config
from bendmap.hardware.netft import NetFTSensor
from bendmap.hardware.tl_source import HangingWeights
from test_cli import _env

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def _lab(tmp_path):
    shutil.copy(EXAMPLES / "bench_lab.toml", tmp_path / "bench.toml")
    return tmp_path / "bench.toml"


def test_examples_load(tmp_path):
    lab = load_config(EXAMPLES / "bench_lab.toml")
    assert lab.n_units == 3 and lab.levels_g == (100, 200, 300, 500, 700, 900, 1000)
    assert lab.settings.realtime and lab.settings.max_quality == 1.0
    assert lab.settings.step_g == 5.0
    sim = load_config(EXAMPLES / "bench_sim.toml", sim=True)
    assert not sim.settings.realtime and sim.settings.ts_max_g == 6000.0
    plan = plan_from_config(sim, (1, 2), (100.0, 500.0), {"bench": "sim"})
    assert [(s.sweep_id, s.n_units, s.tl_g) for s in plan.sweeps] == [
        (0, 1, 100.0), (1, 1, 500.0), (2, 2, 100.0), (3, 2, 500.0)]
    assert plan.settings["bench"] == "sim" and plan.settings["ramp_rate_g_per_s"] == 6.0


@pytest.mark.parametrize("data, match", [
    ({"expriment": {}}, r"unknown table \[expriment\]; allowed: experiment, safety"),
    ({"experiment": {"ramp_rate": 5}}, r"\[experiment\] ramp_rate: unknown key; allowed: levels_g"),
    ({"experiment": {"n_units": 13}}, r"\[experiment\] n_units = 13: out of range 1..12"),
    ({"experiment": {"n_units": "3"}}, r"\[experiment\] n_units = '3': expected an integer"),
    ({"experiment": {"levels_g": [100, -5]}}, r"levels_g\[1\] = -5: out of range \[1, 20000\]"),
    ({"experiment": {"levels_g": [100, 100]}}, r"\[experiment\] levels_g: T_l level\(s\) 100 g repeat"),
    ({"experiment": {"ramp_rate_g_per_s": 0}}, r"ramp_rate_g_per_s = 0: out of range \(0, inf\]"),
    ({"experiment": {"ramp_rate_g_per_s": 80}},
     r"ramp_rate_g_per_s = 80 exceeds the bench's max_ramp_rate_g_per_s = 50"),
    ({"safety": {"ts_max_g": 800}}, r"\[experiment\] levels_g: T_l level 900 g is outside \(0, 800\) g: a sweep "
                                    r"starts at T_s = T_l, which must stay below the tension limit ts_max_g = 800 g"),
    ({"safety": {"angle_limit_deg": 18}}, r"stop_angle_deg = 18.8 must be below angle_limit_deg"),
    ({"experiment": []}, r"experiment must be a table"),
])
def test_config_errors_name_file_key_value_and_range(data, match):
    with pytest.raises(DataError, match=match):
        config_from_dict(data, source="BENCH.toml")


def test_bad_toml_and_missing_file(tmp_path):
    p = tmp_path / "b.toml"
    p.write_text("[experiment\n")
    with pytest.raises(DataError, match=r"b.toml: not valid TOML"):
        load_config(p)
    with pytest.raises(DataError, match=r"nope.toml: cannot read bench configuration"):
        load_config(tmp_path / "nope.toml")


def _save_tracker_calibration(path):
    from bendmap.hardware.angle_calibration import save_calibration
    from bendmap.hardware.sim_bench import sim_bench
    from sim_robots import LinearRobot

    save_calibration(path, sim_bench(LinearRobot(3)).calibration)


def test_lab_bench_built_without_connecting(tmp_path):
    cfg_path = _lab(tmp_path)
    sim = load_config(EXAMPLES / "bench_sim.toml", sim=True)
    cfg = load_config(cfg_path)
    _save_tracker_calibration(tmp_path / "tracker_calibration.json")
    bench = lab_bench_from_config(cfg, 3, prompt=lambda m: "y")
    assert isinstance(bench.tracker, AuroraTracker) and isinstance(bench.sensor, NetFTSensor)
    assert isinstance(bench.actuator, GrblGuide) and isinstance(bench.tl_source, HangingWeights)
    assert bench.tracker.sensor_names == ("distal", "middle", "proximal", "base")
    assert bench.sensor.calibration.sign == -1.0 and bench.actuator.travel_mm == (0.0, 80.0)
    assert bench.loop.gain_mm_per_g == 0.004 and bench.safe_position_mm == 0.0
    with pytest.raises(DataError, match=r"calibration is for units \('distal', 'middle', "
                                        r"'proximal'\), the robot has \('distal', 'proximal'\)"):
        lab_bench_from_config(cfg, 2)
    assert sim.n_units == 3


@pytest.mark.parametrize("old, new, match", [
    ('kind = "netft"', 'kind = "strain"', r"\[tension\] kind = 'strain': not one of netft, gauge"),
    ('calibration = "tracker_calibration.json"', "",
     r"\[tracker\] calibration: missing \(required\); run 'bendmap calibrate-tracker' first"),
    ("middle = 11\n", "", r"\[tracker.port_handles\] middle: missing \(required\)"),
    ("travel_mm = [0.0, 80.0]", "travel_mm = [80.0, 0.0]",
     r"\[actuator\] travel_mm = \[80.0, 0.0\]: min must be < max"),
])
def test_lab_section_errors(tmp_path, old, new, match):
    text = _lab(tmp_path).read_text()
    assert old in text
    _save_tracker_calibration(tmp_path / "tracker_calibration.json")
    (tmp_path / "bench.toml").write_text(text.replace(old, new))
    with pytest.raises(DataError, match=match):
        lab_bench_from_config(load_config(tmp_path / "bench.toml"), 3)


def test_sim_robot_import_errors(tmp_path):
    cfg = config_from_dict({"sim": {"robot": "no_such_module:Robot"}}, sim=True)
    with pytest.raises(DataError, match=r"\[sim\] robot = 'no_such_module:Robot': cannot import"):
        sim_bench_from_config(cfg, 1)
    cfg = config_from_dict({"sim": {"robot": "sim_robots"}}, sim=True)
    with pytest.raises(DataError, match="expected 'twin' or 'module:callable'"):
        sim_bench_from_config(cfg, 1)


def test_devices_listing(capsys):
    cfg = load_config(EXAMPLES / "bench_lab.toml")
    rows = devices_from_config(cfg)
    assert rows[0] == {"device": "tracker", "kind": "aurora", "where": "/dev/ttyUSB0"}
    assert rows[1] == {"device": "tension", "kind": "netft", "where": "192.168.1.1:49152"}
    assert rows[3] == {"device": "tl_source", "kind": "weights", "where": "operator"}
    assert main(["devices", "--config", str(EXAMPLES / "bench_lab.toml")]) == 0
    out = capsys.readouterr().out
    assert "serial (pyserial; GRBL guide, force gauge): installed" in out
    assert "actuator: grbl at /dev/ttyACM0" in out


def test_devices_command_as_a_subprocess_matches_in_process(capsys):
    args = ["devices", "--config", str(EXAMPLES / "bench_lab.toml")]
    assert main(args) == 0
    here = capsys.readouterr().out
    out = subprocess.run([sys.executable, "-m", "bendmap", *args], capture_output=True,
                         text=True, check=True, env=_env())
    assert out.stdout == here and "actuator: grbl at /dev/ttyACM0" in here


def test_devices_probe_opens_and_reads_every_device(tmp_path, monkeypatch, capsys):


    from hw_fakes import FakeGrbl, VendorTracker, install_vendor
    from test_hardware_netft import FakeNetFT

    class NDITracker(VendorTracker):
        handles = {"distal": 10, "middle": 11, "proximal": 12, "base": 13}

        def poses(self):
            return dict.fromkeys(self.handles, (1.0, 0.0, 0.0, 0.0))

    install_vendor(monkeypatch, NDITracker)
    ft, grbl = FakeNetFT(), FakeGrbl()
    try:
        text = (EXAMPLES / "bench_lab.toml").read_text()
        text = text.replace('host = "192.168.1.1"', 'host = "127.0.0.1"')
        text = text.replace("port = 49152", f"port = {ft.port}")
        text = text.replace('url = "/dev/ttyACM0"', f'url = "{grbl.path}"')
        cfg = tmp_path / "bench.toml"
        cfg.write_text(text)
        assert main(["devices", "--config", str(cfg), "--probe"]) == 0
        out = capsys.readouterr().out
        assert "tracker: aurora at /dev/ttyUSB0 [connected]" in out
        assert f"tension: netft at 127.0.0.1:{ft.port} [connected]" in out
        assert f"actuator: grbl at {grbl.path} [connected]" in out
        assert ft.wait_for(1)[0] == b"\x12\x34\x00\x02\x00\x00\x00\x01"
        assert bytes(grbl.received).startswith(b"??")
        ft.answer = False
        assert main(["devices", "--config", str(cfg), "--probe"]) == 0
        assert "[not connected: Net F/T at 127.0.0.1:" in capsys.readouterr().out
    finally:
        ft.close()
        grbl.close()


@pytest.mark.parametrize("spec,match", [
    ("math:pi", r"\[sim\] robot = 'math:pi': float is not callable; expected a class or "
                r"function called as callable\(n_units=, seed=\)"),
    ("os:getcwd", r"\[sim\] robot = 'os:getcwd': calling it as callable\(n_units=1, seed=1\) "
                  r"failed \(TypeError: "),
    ("builtins:dict", r"\[sim\] robot = 'builtins:dict': returned a dict, not a robot"),
])
def test_sim_robot_of_the_wrong_kind(spec, match):
    cfg = config_from_dict({"sim": {"robot": spec}}, sim=True)
    with pytest.raises(DataError, match=match):
        sim_bench_from_config(cfg, 1)


@pytest.mark.parametrize("data,match", [
    (b"\xff\xfe[sim]\n", r"bench\.toml: not a UTF-8 text file"),
    (b"\x00\x01\x02[sim\n", r"bench\.toml: not valid TOML"),
])
def test_binary_bench_file_is_a_clean_error(tmp_path, data, match):
    (tmp_path / "bench.toml").write_bytes(data)
    with pytest.raises(DataError, match=match):
        load_config(tmp_path / "bench.toml")


def test_the_simulated_bench_twin_takes_every_named_noise_model_and_refuses_others():
    from bendmap.hardware.build import sim_robot_factory
    from bendmap.twin.noise import DEFAULT_NOISE, NOISE_FREE, REASSEMBLED_NOISE

    for name, want in (("default", DEFAULT_NOISE), ("reassembled", REASSEMBLED_NOISE),
                       ("none", NOISE_FREE)):
        cfg = config_from_dict({"sim": {"noise": name, "noise_scale": 1.0}}, sim=True)
        assert sim_robot_factory(cfg)(2, 0)._noise == want
    cfg = config_from_dict({"sim": {"noise": "loud"}}, sim=True)
    with pytest.raises(DataError, match="noise.*loud.*default, reassembled, none"):
        sim_robot_factory(cfg)
