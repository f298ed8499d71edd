"""The twin's noise model: named models, scaling, and the per-trial scatter it draws."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.twin.noise import (
    DEFAULT_NOISE,
    NOISE_FREE,
    REASSEMBLED_NOISE,
    NoiseModel,
    assembly_clearance_mult,
    noise_from_dict,
    noise_from_name,
    scatter_from_noise,
)


def test_named_models_and_scaling():
    assert noise_from_name("none") == NOISE_FREE and noise_from_name("default") == DEFAULT_NOISE
    d = DEFAULT_NOISE
    twice = noise_from_name("default", 2.0)
    assert (twice.friction_sd, twice.rod_sd, twice.clearance_sd, twice.theta_sd_deg,
            twice.force_sd_g) == pytest.approx((2 * d.friction_sd, 2 * d.rod_sd,
                                                2 * d.clearance_sd, 2 * d.theta_sd_deg,
                                                2 * d.force_sd_g))
    assert twice.force_resolution_g == d.force_resolution_g  # a property of the sensor
    assert noise_from_name("default", 0.0) == NoiseModel(0.0, 0.0, 0.0, 0.0, 0.0,
                                                         d.force_resolution_g)
    with pytest.raises(DataError, match="unknown noise model 'loud'; valid: none, default"):
        noise_from_name("loud")
    with pytest.raises(DataError, match="noise scale 11 is outside 0..10"):
        DEFAULT_NOISE.scaled(11)
    with pytest.raises(DataError, match=r"noise parameter friction_sd=0.6 is outside 0..0.5"):
        NoiseModel(friction_sd=0.6)


def test_scatter_is_lognormal_with_mean_one():
    n = 200_000
    sc = scatter_from_noise(DEFAULT_NOISE, np.random.default_rng(3), n)
    for mult, sd in ((sc.friction, DEFAULT_NOISE.friction_sd), (sc.rod, DEFAULT_NOISE.rod_sd),
                     (sc.clearance, DEFAULT_NOISE.clearance_sd)):
        assert mult.shape == (n,) and np.all(mult > 0)
        # E[exp(sd z - sd^2 / 2)] = 1 (the scatter does not bias the calibrated model)
        se = sd / np.sqrt(n)
        assert abs(mult.mean() - 1.0) < 5 * se
        assert np.std(np.log(mult)) == pytest.approx(sd, rel=0.01)
    free = scatter_from_noise(NOISE_FREE, np.random.default_rng(3), 6)
    for mult in (free.friction, free.rod, free.clearance):
        np.testing.assert_array_equal(mult, np.ones(6))


def test_assembly_scatter_is_off_by_default_and_scales():
    assert DEFAULT_NOISE.assembly_clearance_sd_deg == 0.0
    assert NOISE_FREE.assembly_clearance_sd_deg == 0.0
    on = NoiseModel(assembly_clearance_sd_deg=1.2)
    assert on.scaled(0.5).assembly_clearance_sd_deg == pytest.approx(0.6)
    assert noise_from_dict({"assembly_clearance_sd_deg": 1.2}) == on
    assert noise_from_dict({}) == DEFAULT_NOISE


@pytest.mark.parametrize("bad, shown", [(-0.1, "-0.1"), (3.5, "3.5"), (float("nan"), "nan"),
                                        ("1", "'1'"), (True, "True")])
def test_bad_assembly_scatter_is_refused_in_one_line(bad, shown):
    with pytest.raises(DataError, match=rf"^noise parameter assembly_clearance_sd_deg={shown} "
                                        r"is outside 0..3$"):
        NoiseModel(assembly_clearance_sd_deg=bad)


def test_noise_file_errors_name_the_source_and_field():
    with pytest.raises(DataError, match=r"^n.json: unknown noise field 'assembly_sd'; valid: "
                                        r"friction_sd, .*assembly_clearance_sd_deg$"):
        noise_from_dict({"assembly_sd": 1.0}, "n.json")
    with pytest.raises(DataError, match=r"^n.json: noise parameter rod_sd=0.9 is outside "):
        noise_from_dict({"rod_sd": 0.9}, "n.json")
    with pytest.raises(DataError, match="n.json: expected a JSON object of noise fields, got list"):
        noise_from_dict([1.0], "n.json")


def test_assembly_shift_spares_the_proximal_joint_and_the_parent_stream():
    noise = NoiseModel(assembly_clearance_sd_deg=1.0)
    rng, ref = np.random.default_rng(5), np.random.default_rng(5)
    m = assembly_clearance_mult(noise, rng, 3, 1.4)
    assert m.shape == (3,) and m[2] == 1.0 and np.all(m[:2] != 1.0) and np.all(m >= 0)
    # the shift is additive in degrees: (1.4 m - 1.4) / sd is the child's normal draw
    z = np.random.default_rng(5).spawn(1)[0].standard_normal(2)
    np.testing.assert_allclose(1.4 * m[:2] - 1.4, np.maximum(1.0 * z, -1.4), atol=1e-12)
    assert rng.standard_normal() == ref.standard_normal()  # the parent's stream is untouched
    np.testing.assert_array_equal(assembly_clearance_mult(noise, rng, 1, 1.4), [1.0])
    np.testing.assert_array_equal(assembly_clearance_mult(DEFAULT_NOISE, rng, 3, 1.4), np.ones(3))
    many = assembly_clearance_mult(NoiseModel(assembly_clearance_sd_deg=3.0),
                                   np.random.default_rng(0), 2000, 1.4)
    assert many.min() == 0.0  # shifts past the whole clearance leave none, never a negative one


def test_noise_files_load_and_the_candidate_file_only_adds_assembly_scatter(tmp_path):
    from dataclasses import replace
    from pathlib import Path

    from bendmap.twin.noise import NOISE_SCHEMA, load_noise

    cand = load_noise(Path(__file__).resolve().parents[1] / "benchmarks" / "data"
                      / "twin_noise_breakaway_seating.json")
    assert cand.assembly_clearance_sd_deg > 0
    assert replace(cand, assembly_clearance_sd_deg=0.0) == DEFAULT_NOISE
    bad = tmp_path / "n.json"
    bad.write_text('{"schema": "other", "noise": {}}')
    with pytest.raises(DataError, match=rf"n.json: not a noise-model file \(expected schema "
                                        rf"'{NOISE_SCHEMA}'\)"):
        load_noise(bad)


def test_the_reassembled_noise_is_the_default_plus_the_candidate_assembly_scatter():
    from dataclasses import replace
    from pathlib import Path

    from bendmap.twin.noise import load_noise

    assert noise_from_name("reassembled") == REASSEMBLED_NOISE
    assert replace(REASSEMBLED_NOISE, assembly_clearance_sd_deg=0.0) == DEFAULT_NOISE
    cand = load_noise(Path(__file__).resolve().parents[1] / "benchmarks" / "data"
                      / "twin_noise_breakaway_seating.json")
    assert REASSEMBLED_NOISE == cand  # the calibrated candidate is what ships
