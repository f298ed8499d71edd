"""``bendmap simulate`` and ``bendmap twin``."""

import json

import pytest

from bendmap.cli import main
from bendmap.sweeps.io import read_sweeps


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_twin_json_angles_and_regimes(capsys):
    out = _json(capsys, ["twin", "--units", "3", "--tl", "200", "--ts", "1500", "--json"])
    assert set(out["theta_deg"]) == {"distal", "middle", "proximal"}
    assert all(5.0 < v < 19.1 for v in out["theta_deg"].values())
    assert set(out["regime"].values()) <= {"static", "quasi-static", "sliding", "stop"}
    low = _json(capsys, ["twin", "--units", "1", "--tl", "500", "--ts", "510", "--json"])
    assert low["theta_deg"] == {"unit": 0.0} and low["regime"] == {"unit": "static"}
    top = _json(capsys, ["twin", "--units", "2", "--tl", "100", "--ts", "6000", "--json"])
    assert top["regime"] == {"distal": "stop", "proximal": "stop"}


def test_twin_history_shows_hysteresis(capsys):
    up = _json(capsys, ["twin", "--units", "1", "--tl", "500", "--ts", "1500", "--json"])
    back = _json(capsys, ["twin", "--units", "1", "--history", "500:3000,500:1500", "--json"])
    assert back["theta_deg"]["unit"] > up["theta_deg"]["unit"] + 1.0


def test_twin_step_load_differs_from_slow_ramp(capsys):
    slow = _json(capsys, ["twin", "--units", "1", "--tl", "200", "--ts", "330", "--json"])
    step = _json(capsys, ["twin", "--units", "1", "--tl", "200", "--ts", "330", "--step-load",
                          "--json"])
    assert step["loading"] == "step" and step["theta_deg"]["unit"] > slow["theta_deg"]["unit"]


def test_twin_text_and_errors(capsys):
    js = _json(capsys, ["twin", "--units", "1", "--tl", "300", "--ts", "900", "--json"])
    assert main(["twin", "--units", "1", "--tl", "300", "--ts", "900"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("n_units=1  T_l=300 g  T_s=900 g  (slow ramp")
    # the text shows the same angle and regime as --json
    name, label, eq, theta, unit, regime = lines[1].split()
    assert (name, label, eq, unit, regime) == ("unit", "theta", "=", "deg", js["regime"]["unit"])
    assert float(theta) == pytest.approx(js["theta_deg"]["unit"], abs=5e-4)
    assert len(lines) == 2
    assert main(["twin", "--units", "1", "--tl", "300"]) == 2
    assert "give both --tl and --ts" in capsys.readouterr().err
    assert main(["twin", "--units", "1", "--history", "300-900"]) == 2
    assert "point '300-900' is not TL:TS" in capsys.readouterr().err


@pytest.mark.parametrize("noise", ["none", "default"])
def test_simulate_writes_valid_sweeps(tmp_path, capsys, noise):
    out = tmp_path / "s.csv"
    assert main(["simulate", "-o", str(out), "--units", "1,2", "--tl", "200,700",
                 "--seed", "4", "--noise", noise]) == 0
    assert "wrote" in capsys.readouterr().out
    sw = read_sweeps(out)
    assert sw.sizes() == (1, 2)
    assert list(sw.levels(2)) == [200.0, 700.0]
    assert (sw.theta_deg[sw.direction == "bend"] < 0).any() == (noise == "default")


@pytest.mark.parametrize("units", ["1,a", "1.9", "2.0", "1e0", "0", "13", "1,,13", ""])
def test_simulate_rejects_bad_units(tmp_path, capsys, units):
    """Sizes are integers in 1..12, never rounded from a float (1.9 once ran n = 1)."""
    out = tmp_path / "x.csv"
    assert main(["simulate", "-o", str(out), "--units", units]) == 2
    err = capsys.readouterr().err
    assert err == (f"bendmap simulate: error: --units must be comma-separated integers, got "
                   f"{units!r}; valid: 1..12\n")
    assert not out.exists()


@pytest.mark.parametrize("argv, message", [
    (["--units", "1,2"], "--units 1,2: a multi-section robot's units are per section"),
    (["--params", "twin.json"], "--params twin.json: the multi-section sweeps run the shipped "
                                "twin parameters"),
])
def test_simulate_sections_refuses_the_options_it_ignored(argv, message, tmp_path, capsys):
    out = tmp_path / "s.csv"
    assert main(["simulate", "--sections", "1", "--record-every", "30", "-o", str(out),
                 *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1 and not out.exists()


@pytest.mark.parametrize("robot", [["--units", "1"], ["--sections", "1"]])
@pytest.mark.parametrize("value", ["0", "nan", "-6", "1000", "six"])
def test_simulate_record_every_out_of_range_is_one_line(capsys, tmp_path, robot, value):
    """--record-every nan was a traceback for sections; 0 named the twin's step_g."""
    with pytest.raises(SystemExit) as exc:  # an argparse type: the parser exits
        main(["simulate", *robot, "--record-every", value, "-o", str(tmp_path / "x.csv")])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert f"--record-every: T_s travel between samples must be a number in 1..500 g, got " \
           f"{value!r}" in err
    assert not (tmp_path / "x.csv").exists()
