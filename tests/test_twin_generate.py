"""The sweep generator and the shipped reference dataset."""

from importlib import resources

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.sweeps.io import read_sweeps
from bendmap.twin.generate import reference_sweeps_text, sweeps_from_twin
from bendmap.twin.noise import NOISE_FREE


def _shipped_path():
    return resources.files("bendmap").joinpath("data", "reference_sweeps.csv")


def test_same_seed_same_dataset_other_seed_differs():
    a = sweeps_from_twin(sizes=(2,), tl_levels_g=(300.0, 700.0), seed=11)
    b = sweeps_from_twin(sizes=(2,), tl_levels_g=(300.0, 700.0), seed=11)
    c = sweeps_from_twin(sizes=(2,), tl_levels_g=(300.0, 700.0), seed=12)
    for name, col in a.columns().items():
        np.testing.assert_array_equal(col, b.columns()[name])
    assert not np.array_equal(a.theta_deg, c.theta_deg)


def test_every_sweep_bends_to_the_stop_then_releases_to_tl():
    sw = sweeps_from_twin(sizes=(1, 3), tl_levels_g=(100.0, 1000.0), noise=NOISE_FREE)
    assert {(k.n_units, k.direction) for k in sw.keys()} == {(1, "bend"), (1, "release"),
                                                            (3, "bend"), (3, "release")}
    for key, ts, th in sw.groups():
        if key.direction == "bend":
            assert ts[0] == key.tl_g and th[0] == 0.0
            assert np.all(np.diff(ts) > 0)
            assert th[-1] == pytest.approx(19.1)
        else:
            assert np.all(np.diff(ts) < 0)
            assert ts[-1] == key.tl_g
            assert th[-1] < 19.1


def test_reference_dataset_is_valid_small_and_reproducible_byte_for_byte():
    path = _shipped_path()
    with resources.as_file(path) as p:
        sw = read_sweeps(p)
        size = p.stat().st_size
    assert size < 3_000_000
    assert sw.sizes() == (1, 2, 3)
    assert list(sw.levels(3)) == [100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0]
    assert path.read_text("utf-8") == reference_sweeps_text()


def test_generator_rejects_bad_sampling():
    with pytest.raises(DataError, match="need 0 < step_g <= record_every_g"):
        sweeps_from_twin(sizes=(1,), record_every_g=0.5, step_g=1.0)


def _bend_tail_at_stop(sw, n, unit, tl):
    """Bend samples at the end of a sweep that sit at the stop (noise-free: exactly 19.1 deg)."""
    from bendmap.sweeps.table import SweepKey

    _, th = sw.curve(SweepKey(n, unit, "bend", tl))
    at = np.isclose(th, 19.1, atol=1e-6)
    return int(np.argmin(at[::-1])) if not at.all() else at.size


def test_overtravel_records_several_samples_at_the_stop():
    kw = dict(sizes=(1,), tl_levels_g=(100.0, 900.0), noise=NOISE_FREE)
    pulled = sweeps_from_twin(**kw, overtravel_g=30.0)
    turned = sweeps_from_twin(**kw, overtravel_g=0.0)
    for tl in (100.0, 900.0):
        # 30 g past the stop at 6 g per sample: the turning sample and 5 more hold the stop
        assert _bend_tail_at_stop(pulled, 1, "unit", tl) >= 5
        assert _bend_tail_at_stop(turned, 1, "unit", tl) == 1
    with pytest.raises(DataError, match="overtravel_g must be >= 0 g, got -1.0"):
        sweeps_from_twin(sizes=(1,), overtravel_g=-1.0)


def test_assembly_scatter_is_one_draw_per_size_and_leaves_other_draws_alone(monkeypatch):
    from dataclasses import replace

    import bendmap.twin.generate as gen
    from bendmap.twin.noise import DEFAULT_NOISE

    seen = []
    real = gen.joint_set_from_params
    monkeypatch.setattr(gen, "joint_set_from_params",
                        lambda p, chains, **kw: seen.append(kw["clearance_mult"]) or
                        real(p, chains, **kw))
    on = replace(NOISE_FREE, assembly_clearance_sd_deg=1.0)
    sweeps_from_twin(sizes=(1, 2), tl_levels_g=(300.0, 700.0), noise=on, seed=5)
    cm = seen[0]  # joints: 1-unit x 2 levels, then (distal, proximal) x 2 levels
    np.testing.assert_array_equal(cm[[0, 1, 3, 5]], np.ones(4))
    assert cm[2] == cm[4] != 1.0  # both 2-unit sweeps are the same assembled chain
    # the trial scatter is drawn as before (the sensor noise is one stream over every sweep,
    # in the increment order, so it moves once a 2-unit sweep changes length: switched off)
    trials = replace(DEFAULT_NOISE, theta_sd_deg=0.0, force_sd_g=0.0)
    a = sweeps_from_twin(sizes=(1, 2), tl_levels_g=(300.0,),
                         noise=replace(trials, assembly_clearance_sd_deg=1.0), seed=5)
    b = sweeps_from_twin(sizes=(1, 2), tl_levels_g=(300.0,), noise=trials, seed=5)
    one_a, one_b = a.n_units == 1, b.n_units == 1
    np.testing.assert_array_equal(a.theta_deg[one_a], b.theta_deg[one_b])
    np.testing.assert_array_equal(a.ts_g[one_a], b.ts_g[one_b])
    assert not np.array_equal(a.theta_deg[~one_a], b.theta_deg[~one_b])
