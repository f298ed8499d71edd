"""The twin's noise model: named models, scaling, and the per-trial scatter it draws."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.twin.noise import (
    DEFAULT_NOISE,
    NOISE_FREE,
    NoiseModel,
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
