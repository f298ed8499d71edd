"""Tests of bendmap.statics.io: versioned JSON save/load of a statics map."""

import copy
import json
import os
import stat

import numpy as np
import pytest

from bendmap import __version__
from bendmap.errors import DataError
from bendmap.reference import reference_map
from bendmap.statics.io import SCHEMA_VERSION, load_map, map_from_dict, map_to_dict, save_map


@pytest.fixture(scope="module")
def content():
    return map_to_dict(reference_map())


def test_round_trip_evaluates_identically(tmp_path):
    smap = reference_map()
    path = tmp_path / "map.json"
    save_map(smap, path)
    back = load_map(path)
    assert back.unit_maps == smap.unit_maps  # every array and curve coefficient
    assert back.settings == smap.settings and back.onset_settings == smap.onset_settings
    assert back.source_sha256 == smap.source_sha256
    th = np.linspace(4.0, 18.0, 57)
    for n, u in ((1, "unit"), (3, "middle")):
        a = smap.ts_from_theta(th, 555.0, n_units=n, unit=u, errors="nan")
        b = back.ts_from_theta(th, 555.0, n_units=n, unit=u, errors="nan")
        assert np.array_equal(a, b, equal_nan=True) and np.isfinite(a).sum() > 40
    assert back.theta_from_ts(420.0, 1500.0, n_units=3) == smap.theta_from_ts(420.0, 1500.0,
                                                                               n_units=3)
    assert not list(tmp_path.glob(".map.json.*"))  # no temp file left behind


def test_the_monotone_solver_is_written_and_a_file_without_it_reads_as_slsqp(content):
    """Maps fitted since NNLS became the default say so; a file written before the field
    existed was fitted with SLSQP's fallback and is read so."""
    assert content["fit_settings"]["monotone_solver"] == "nnls"
    assert map_from_dict(content).settings.monotone_solver == "nnls"
    old = copy.deepcopy(content)
    del old["fit_settings"]["monotone_solver"]
    assert map_from_dict(old).settings.monotone_solver == "slsqp"


def test_saved_file_has_the_usual_permissions(tmp_path):
    path = tmp_path / "perm.json"
    old = os.umask(0o022)
    try:
        save_map(reference_map(), path)
    finally:
        os.umask(old)
    assert stat.S_IMODE(path.stat().st_mode) == 0o644


def test_file_records_versions_hash_and_settings(content):
    assert content["schema"] == "bendmap.statics_map"
    assert content["schema_version"] == SCHEMA_VERSION
    assert content["bendmap_version"] == __version__
    assert len(content["source_sha256"]) == 64
    assert content["fit_settings"]["criterion"] == "aicc"
    lev = content["unit_maps"][0]["levels"][0]
    assert set(lev) == {"tl_g", "ts_onset_g", "theta_onset_deg", "theta_max_deg",
                        "theta_rest_deg", "curve"}
    assert all(isinstance(c, float) for c in lev["curve"]["pieces"][0]["coef_g"])


def _broken(content, edit):
    d = copy.deepcopy(content)
    edit(d)
    return d


@pytest.mark.parametrize("edit,match", [
    (lambda d: d.update(schema_version=2),
     r"field 'schema_version': unsupported version 2; this bendmap reads version 1"),
    (lambda d: d.update(schema="other"), r"field 'schema': expected 'bendmap.statics_map'"),
    (lambda d: d.pop("fit_settings"), r"field 'fit_settings': missing"),
    (lambda d: d["fit_settings"].update(criterion="r2"),
     r"field 'fit_settings': unknown criterion 'r2'"),
    (lambda d: d["fit_settings"].update(colour=1), r"field 'fit_settings.colour': unknown setting"),
    (lambda d: d["unit_maps"][1]["levels"][2]["curve"].pop("pieces"),
     r"field 'unit_maps\[1\]\.levels\[2\]\.curve\.pieces': missing"),
    (lambda d: d["unit_maps"][0]["levels"][0]["curve"]["pieces"][0]["coef_g"].__setitem__(1, "x"),
     r"field 'unit_maps\[0\]\.levels\[0\]\.curve\.pieces\[0\]\.coef_g\[1\]': expected a finite "
     r"number, got 'x'"),
    (lambda d: d["unit_maps"][0]["levels"][3].update(tl_g=float("nan")),
     r"field 'unit_maps\[0\]\.levels\[3\]\.tl_g': expected a finite number, got nan"),
    (lambda d: d["unit_maps"][0].update(n_units="one"),
     r"field 'unit_maps\[0\]\.n_units': expected an integer"),
    (lambda d: d["unit_maps"][0]["levels"].reverse(),
     r"field 'unit_maps\[0\]': .*T_l levels must be strictly ascending"),
    (lambda d: d["unit_maps"][0]["levels"][0]["curve"].update(breakpoint_deg=None)
     if len(d["unit_maps"][0]["levels"][0]["curve"]["pieces"]) == 2 else
     d["unit_maps"][0]["levels"][0]["curve"].update(breakpoint_deg=10.0),
     r"field .*curve\.pieces.: expected one piece without a breakpoint or two with one"),
    (lambda d: d["unit_maps"].append(copy.deepcopy(d["unit_maps"][0])),
     r"duplicate unit map for n_units=1, unit=unit, direction=bend"),
])
def test_malformed_content_rejected(content, edit, match):
    with pytest.raises(DataError, match=r"^map\.json: " + match):
        map_from_dict(_broken(content, edit), source="map.json")


def test_bad_files(tmp_path):
    p = tmp_path / "m.json"
    p.write_text("{not json", encoding="utf-8")
    with pytest.raises(DataError, match=r"m\.json, line 1, column 2: not valid JSON"):
        load_map(p)
    p.write_text("[1, 2]", encoding="utf-8")
    with pytest.raises(DataError, match=r"m\.json: not a statics map"):
        load_map(p)
    with pytest.raises(DataError, match=r"missing\.json: cannot read map file"):
        load_map(tmp_path / "missing.json")
    p.write_bytes(b"\xff\xfe")
    with pytest.raises(DataError, match="not a UTF-8 text file"):
        load_map(p)
    with pytest.raises(DataError, match=r"dir\.json: cannot write: the folder \S+such does not exist"):
        save_map(reference_map(), tmp_path / "no" / "such" / "dir.json")


def test_unknown_version_in_a_file(tmp_path, content):
    p = tmp_path / "future.json"
    p.write_text(json.dumps({**content, "schema_version": 99}), encoding="utf-8")
    with pytest.raises(DataError, match=r"future\.json: field 'schema_version': unsupported "
                                        r"version 99"):
        load_map(p)
