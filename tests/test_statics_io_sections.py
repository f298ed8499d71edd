"""The sections map file, schema version 2 (the releasing branches inside) and version 1."""

import json

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.statics.io_sections import (
    SECTIONS_SCHEMA_VERSION,
    load_any_map,
    load_sections_map,
    load_sections_release,
    save_sections_map,
    sections_map_to_dict,
    sections_release_from_dict,
)
from bendmap.statics.section_release import SectionsRelease
from bendmap.statics.sections import SectionsMap


def _same_branches(a, b):
    for x, y in zip(a.branches, b.branches, strict=True):
        for k in ("levels_g", "rest_deg", "slope_deg_per_g", "max_deg"):
            assert getattr(x, k).tolist() == getattr(y, k).tolist()


def test_version_2_holds_the_releasing_branches_bit_for_bit(sections2_release, tmp_path):
    _, rel = sections2_release
    p = tmp_path / "map.json"
    save_sections_map(rel.smap, p, rel)
    doc = json.loads(p.read_text())
    assert doc["schema_version"] == SECTIONS_SCHEMA_VERSION == 2
    assert len(doc["release_joints"]) == rel.n_joints == 6
    back = load_sections_release(p)
    assert isinstance(back, SectionsRelease) and isinstance(load_any_map(p), SectionsMap)
    _same_branches(rel, back)
    tl, ts = np.full((20, 2), 300.0), np.linspace(400, 1400, 40).reshape(20, 2)
    assert np.array_equal(back.smap.forward(tl, ts).theta_deg, rel.smap.forward(tl, ts).theta_deg)
    # without branches: null, and the loader of the branches says what to do
    save_sections_map(rel.smap, p)
    assert json.loads(p.read_text())["release_joints"] is None
    assert isinstance(load_sections_map(p), SectionsMap)
    with pytest.raises(DataError, match=r"map.json: field 'release_joints': the map holds no "
                                        r"releasing branches .*refit it with bendmap fit"):
        load_sections_release(p)
    with pytest.raises(DataError, match="belong to another map"):
        sections_map_to_dict(load_sections_map(p), rel)


def test_version_1_is_still_read_and_has_no_branches(sections2_release, tmp_path):
    _, rel = sections2_release
    doc = sections_map_to_dict(rel.smap, rel)
    v1 = {k: v for k, v in doc.items() if k != "release_joints"} | {"schema_version": 1}
    p = tmp_path / "v1.json"
    p.write_text(json.dumps(v1))
    smap = load_sections_map(p)
    tl, ts = np.full((5, 2), 300.0), np.linspace(400, 1400, 10).reshape(5, 2)
    assert np.array_equal(smap.forward(tl, ts).theta_deg, rel.smap.forward(tl, ts).theta_deg)
    assert sections_release_from_dict(v1) is None
    with pytest.raises(DataError, match="v1.json: field 'release_joints': the map holds no"):
        load_sections_release(p)
    p.write_text(json.dumps(v1 | {"release_joints": doc["release_joints"]}))
    with pytest.raises(DataError, match="v1.json: field 'release_joints': unknown field"):
        load_sections_map(p)
    p.write_text(json.dumps(doc | {"schema_version": 3}))
    with pytest.raises(DataError, match="unsupported version 3; this bendmap reads version 1, 2"):
        load_sections_map(p)


def test_version_2_checks_its_releasing_branches(sections2_release):
    _, rel = sections2_release
    doc = sections_map_to_dict(rel.smap, rel)
    missing = {k: v for k, v in doc.items() if k != "release_joints"}
    with pytest.raises(DataError, match="x.json: field 'release_joints': missing"):
        sections_release_from_dict(missing, source="x.json")
    short = doc | {"release_joints": doc["release_joints"][:5]}
    with pytest.raises(DataError, match=r"x.json: field 'release_joints': SectionsRelease: 5 "
                                        "releasing branches for a map of 6 units"):
        sections_release_from_dict(short, source="x.json")
    bad = json.loads(json.dumps(doc))
    bad["release_joints"][2]["slope_deg_per_g"][0] = -1.0
    with pytest.raises(DataError, match=r"field 'release_joints\[2\]': ReleaseBranch: slope"):
        sections_release_from_dict(bad, source="x.json")
    typo = json.loads(json.dumps(doc))
    typo["release_joints"][1]["slope_deg_per_gf"] = typo["release_joints"][1]["slope_deg_per_g"]
    with pytest.raises(DataError, match=r"field 'release_joints\[1\]\.slope_deg_per_gf': "
                                        "unknown field; known: levels_g"):
        sections_release_from_dict(typo, source="x.json")
    bad["release_joints"] = []
    with pytest.raises(DataError, match="field 'release_joints': expected a non-empty list"):
        sections_release_from_dict(bad, source="x.json")


def test_version_2_keeps_the_calibration_wrap_and_reads_a_file_without_it_as_off(
        sections2_release, tmp_path):
    import dataclasses

    _, rel = sections2_release
    on = SectionsRelease(dataclasses.replace(rel.smap, calibration_wrap=True), rel.branches)
    p = tmp_path / "wrap.json"
    save_sections_map(on.smap, p, on)
    assert json.loads(p.read_text())["calibration_wrap"] is True
    back = load_sections_release(p)
    assert back.smap.calibration_wrap
    tl, ts = np.full((10, 2), 300.0), np.linspace(400, 1400, 20).reshape(10, 2)
    assert np.array_equal(back.forward_free(tl, ts, 1), on.forward_free(tl, ts, 1))
    doc = sections_map_to_dict(rel.smap, rel)
    assert "calibration_wrap" not in doc  # off: the file as before the field
    p.write_text(json.dumps(doc))
    assert not load_sections_map(p).calibration_wrap
    p.write_text(json.dumps(doc | {"calibration_wrap": False}))
    assert not load_sections_map(p).calibration_wrap
    p.write_text(json.dumps(doc | {"calibration_wrap": "yes"}))
    with pytest.raises(DataError, match="wrap.json.*calibration_wrap"):
        load_sections_map(p)
