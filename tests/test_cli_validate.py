"""``bendmap validate``: options, errors, output formats."""

import pytest

from bendmap._cli.validate import grid_from_text
from bendmap.cli import main
from bendmap.errors import DataError


def test_grid_parses_and_rejects():
    assert grid_from_text("8,12x150,400") == ((8.0, 12.0), (150.0, 400.0))
    with pytest.raises(DataError, match="--grid must look like THETAS x T_LS"):
        grid_from_text("8,12,16")
    with pytest.raises(DataError, match="--grid: theta list '8,a' is not a comma-separated"):
        grid_from_text("8,ax150")


@pytest.mark.parametrize("argv, message", [
    (["--units", "1", "--grid", "8;12"], "--grid must look like THETAS x T_LS"),
    (["--units", "1", "--grid", "30x400"], "theta_deg: value 30 out of range 1e-09..19.1 deg"),
    (["--units", "1", "--approach", "sideways"], "unknown approach 'sideways'; valid: bend, "
                                                 "release, mixed"),
    (["--units", "1", "--method", "magic"], "unknown method 'magic'; valid: paper, bendmap"),
    (["--units", "1", "--robot", "bench"], "unknown robot 'bench'; valid: twin"),
    (["--units", "2", "--unit", "middle"], "unknown unit 'middle' for n_units=2; valid: "
                                           "distal, proximal"),
    (["--units", "0"], "n_units must be an integer in 1..12, got 0"),
    (["--units", "1", "--repetitions", "0"], "repetitions must be an integer in 1..100"),
    (["--units", "1", "--window-samples", "0"], "window_samples must be an integer in 1..10000"),
    (["--units", "1", "--seed", "-1"], "seed must be an integer in 0..4294967295"),
])
def test_bad_options_exit_2_with_one_line(capsys, argv, message):
    assert main(["validate", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bendmap validate: error: ") and message in err
    assert err.count("\n") == 1
