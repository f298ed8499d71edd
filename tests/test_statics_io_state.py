"""The multi-section robot's state file (``bendmap.sections_state``)."""

import json

import pytest

from bendmap.errors import DataError
from bendmap.statics.io_state import load_state, save_state, state_from_dict, state_to_dict
from bendmap.statics.section_commander import SectionsState


def test_state_round_trip_and_one_line_errors(sections2, tmp_path):
    _, smap = sections2
    names = smap.unit_names
    state = SectionsState((300.0, 200.0), (900.0, 450.0), tuple(0.5 * i for i in range(6)))
    p = tmp_path / "state.json"
    save_state(state, names, p)
    assert load_state(p, names, 2) == state
    doc = json.loads(p.read_text())
    assert list(doc["theta_deg"]) == list(names) and doc["theta_deg"]["s2.proximal"] == 2.5
    cases = [(doc | {"tl_g": [300.0]}, r"field 'tl_g': 1 values for a map of 2 sections"),
             (doc | {"ts_g": [900.0, -1.0]}, r"field 'ts_g': -1 g: a tendon tension must be >= 0"),
             (doc | {"theta_deg": {k: v for k, v in doc["theta_deg"].items()
                                   if k != "s1.distal"}},
              r"field 'theta_deg.s1.distal': missing"),
             (doc | {"theta_deg": doc["theta_deg"] | {"s3.distal": 1.0}},
              r"field 'theta_deg.s3.distal': unknown unit; the map's units: s1.distal"),
             (doc | {"theta_deg": doc["theta_deg"] | {"s1.distal": "x"}},
              r"field 'theta_deg.s1.distal': expected a finite number"),
             (doc | {"extra": 1}, r"field 'extra': unknown field"),
             (doc | {"schema": "bendmap.sections_map"}, r"field 'schema': expected")]
    for bad, message in cases:
        with pytest.raises(DataError, match=f"s.json: {message}"):
            state_from_dict(bad, names, 2, source="s.json")
    with pytest.raises(DataError, match="5 unit names for 6 angles"):
        state_to_dict(state, names[:5])
