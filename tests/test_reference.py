"""The embedded reference data (bendmap.reference): the shipped prebuilt map is the map of the
shipped sweeps, so `scripts/make_reference_dataset.py` must be rerun whenever either changes."""

import json
from importlib import resources

import numpy as np
import pytest

from bendmap.reference import REFERENCE_MAP, fitted_reference_map, reference_map, reference_sweeps
from bendmap.statics.io import map_to_dict
from bendmap.sweeps.table import Sweeps


def _without_version(doc):
    return {k: v for k, v in doc.items() if k != "bendmap_version"}


def test_the_shipped_map_equals_a_fresh_fit_of_the_shipped_sweeps():
    fresh = map_to_dict(fitted_reference_map())
    shipped = json.loads(resources.files("bendmap").joinpath(REFERENCE_MAP).read_text("utf-8"))
    assert _without_version(shipped) == _without_version(json.loads(json.dumps(fresh)))


def test_the_prebuilt_map_answers_like_the_fitted_one():
    fitted, shipped = fitted_reference_map(), reference_map()
    theta = np.linspace(6.0, 16.0, 11)
    for n, unit in ((1, "unit"), (2, "distal"), (3, "middle")):
        a = fitted.ts_from_theta(theta, 400.0, n_units=n, unit=unit, errors="nan")
        b = shipped.ts_from_theta(theta, 400.0, n_units=n, unit=unit, errors="nan")
        np.testing.assert_array_equal(a, b)
    assert reference_map() is shipped  # cached


def test_reference_sweeps_are_the_shipped_file():
    s = reference_sweeps()
    assert isinstance(s, Sweeps) and s.source == "bendmap/data/reference_sweeps.csv"
    assert s.sizes() == (1, 2, 3)


def test_the_reference_map_never_passes_the_stop():
    from bendmap.geometry import PAPER_UNIT

    top = max(float(um.theta_max_deg.max()) for um in reference_map().unit_maps)
    assert top == PAPER_UNIT.max_bend_deg  # the noisy sweeps reach past it; the map does not
    assert max(float(reference_sweeps().theta_deg.max()), 0.0) > PAPER_UNIT.max_bend_deg


def _assert_same_to_rounding(got, want, path="", rel=1e-9):
    """Equal structure, keys, strings and integers; floats within ``rel`` of each other."""
    if isinstance(want, dict):
        assert isinstance(got, dict) and got.keys() == want.keys(), path
        for k in want:
            _assert_same_to_rounding(got[k], want[k], f"{path}.{k}", rel)
    elif isinstance(want, list):
        assert isinstance(got, list) and len(got) == len(want), path
        for i, (g, w) in enumerate(zip(got, want, strict=True)):
            _assert_same_to_rounding(g, w, f"{path}[{i}]", rel)
    elif isinstance(want, float):
        assert isinstance(got, float) and got == pytest.approx(want, rel=rel, abs=1e-12), path
    else:
        assert type(got) is type(want) and got == want, path


def test_the_shipped_method_equals_a_fresh_fit_of_the_shipped_sweeps():
    from bendmap.hysteresis.selection import LevelsBranch
    from bendmap.hysteresis.stored import method_to_dict
    from bendmap.reference import REFERENCE_METHOD, fitted_reference_bendmap, reference_bendmap

    fresh = json.loads(json.dumps(method_to_dict(*fitted_reference_bendmap())))
    text = resources.files("bendmap").joinpath(REFERENCE_METHOD).read_text("utf-8")
    # the same fit, to rounding: the shipped file was fitted on another CPU, whose BLAS and
    # numpy SIMD kernels round differently in the last bits (5e-12 relative seen)
    _assert_same_to_rounding(json.loads(text), fresh)
    hmap, gains = reference_bendmap()
    assert json.loads(json.dumps(method_to_dict(hmap, gains))) == json.loads(text)  # loads back
    models = [m for ub in hmap.units.values() for m in (ub.bend, ub.release)]
    assert any(isinstance(m, LevelsBranch) for m in models)  # both kinds are exercised
    assert not all(isinstance(m, LevelsBranch) for m in models)
    assert all(m.statics is reference_map() for m in models if isinstance(m, LevelsBranch))
    assert reference_bendmap() is reference_bendmap()  # cached
