"""Building the methods from sweeps and map files."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.methods import BendmapMethod, PaperMethod
from bendmap.statics.io_hysteresis import save_hysteresis_map
from bendmap.sweeps.io import write_sweeps
from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import method_for, methods_for_sweeps, robot_for
from bendmap.validation.settings import ValidationSettings
from robot_doubles import FrictionRobot, double_sweeps


@pytest.fixture(scope="module")
def sweeps():
    return double_sweeps(1, step_g=40.0)


def test_methods_from_a_sweep_file(sweeps, tmp_path):
    path = tmp_path / "s.csv"
    write_sweeps(path, sweeps)
    paper = method_for("paper", sweeps_path=path)
    ours = method_for("bendmap", sweeps_path=path)
    assert isinstance(paper, PaperMethod) and isinstance(ours, BendmapMethod)
    s = ValidationSettings(approach="mixed", settle_samples=0, window_samples=1)
    p = run_validation(FrictionRobot(1), paper, s).approach_summaries()
    o = run_validation(FrictionRobot(1), ours, s).approach_summaries()
    assert p["bend"]["mean_abs_error_deg"] < 0.1 and o["bend"]["mean_abs_error_deg"] < 0.1
    assert o["release"]["mean_abs_error_deg"] < 0.1 < p["release"]["mean_abs_error_deg"]
    assert methods_for_sweeps(sweeps)[1].hmap.sizes() == (1,)


def test_method_from_a_hysteresis_map_file(sweeps, tmp_path):
    path = tmp_path / "h.json"
    save_hysteresis_map(path, hysteresis_map_from_sweeps(sweeps))
    ours = method_for("bendmap", map_path=path)
    assert isinstance(ours, BendmapMethod) and ours.hmap.sizes() == (1,)
    with pytest.raises(DataError, match="a hysteresis map; the paper method needs a statics"):
        method_for("paper", map_path=path)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(DataError, match=r"bad.json, line 1, column 2: not valid JSON"):
        method_for("bendmap", map_path=bad)
    with pytest.raises(DataError, match="unknown method 'best'"):
        method_for("best")


def test_robot_names_and_seeds_are_checked():
    with pytest.raises(DataError, match="unknown robot 'hardware'; valid: twin"):
        robot_for("hardware", 1)
    with pytest.raises(DataError, match="seed must be an integer in 0..4294967295, got 1.5"):
        robot_for("twin", 1, seed=1.5)


def test_validation_twins_are_reassembled_chains_and_noise_free_has_no_shift():
    from bendmap.twin.noise import NOISE_FREE, REASSEMBLED_NOISE

    assert robot_for("twin", 2, seed=3)._noise == REASSEMBLED_NOISE
    assert robot_for("twin", 2, seed=3, noise_scale=0.5)._noise == REASSEMBLED_NOISE.scaled(0.5)
    assert robot_for("twin", 2, seed=3, noise_free=True)._noise == NOISE_FREE
    a, b = robot_for("twin", 3, seed=3), robot_for("twin", 3, seed=4)
    assert a._assembly[-1] == 1.0 and not np.allclose(a._assembly, b._assembly)


def test_demo_validation_builds_the_methods_once_from_the_sweeps(sweeps):
    from bendmap.statics.map import map_from_sweeps
    from bendmap.validation.runs import demo_validation

    with pytest.raises(DataError, match="unknown method 'nope'; valid: paper, bendmap"):
        demo_validation(methods=("paper", "nope"))
    smap = map_from_sweeps(sweeps)
    assert methods_for_sweeps(sweeps, statics_map=smap)[0].statics is smap  # not fitted again
    s = ValidationSettings(theta_deg=(10.0,), tl_g=(400.0,))
    kw = dict(seed=3, sizes=(1,), approaches=("bend", "mixed"), settings=s, sweeps=sweeps)
    given = demo_validation(statics_map=smap, **kw)
    built = demo_validation(**kw)
    assert [(r.n_units, r.settings.approach, r.method) for r in given] == [
        (1, "bend", "paper"), (1, "bend", "bendmap"), (1, "mixed", "paper"),
        (1, "mixed", "bendmap")]
    assert [r.rows for r in given] == [r.rows for r in built]
    assert given[0].meta == {"seed": 3, "noise_free": False, "noise_scale": 1.0}
