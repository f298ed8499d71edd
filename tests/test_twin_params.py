"""TwinParams: validation and JSON round trip."""

import json

import pytest

from bendmap.errors import DataError
from bendmap.twin.params import (
    TwinParams,
    load_twin_params,
    save_twin_params,
    shipped_twin_params,
    twin_params_from_dict,
)


def test_json_round_trip(tmp_path):
    p = TwinParams(kinetic_ratio=0.7, friction_scale=(1.0, 1.1, 0.9, 1.0, 1.0, 1.2), variant="x")
    save_twin_params(tmp_path / "p.json", p, extra={"note": 1})
    assert load_twin_params(tmp_path / "p.json") == p
    assert json.loads((tmp_path / "p.json").read_text())["note"] == 1  # extras are kept


def test_shipped_params_are_the_selected_variant():
    p = shipped_twin_params()
    assert p.mu_static == 0.28 and p.max_bend_deg == 19.1
    assert p.variant != "default"
    # the variant model selection kept: a known variant, adequate in the shipped selection
    from importlib import resources

    from bendmap.twin.calibrate import VARIANTS

    assert p.variant in {v.name for v in VARIANTS}
    doc = json.loads(resources.files("bendmap").joinpath("data", "twin_params.json").read_text())
    (entry,) = [s for s in doc["selection"] if s["variant"] == p.variant]
    assert entry["adequate"] is True


def test_errors(tmp_path):
    with pytest.raises(DataError, match="unknown twin parameter.*bogus"):
        twin_params_from_dict({"bogus": 1})
    with pytest.raises(DataError, match=r"kinetic_ratio=1.5 is outside 0.05..1"):
        TwinParams(kinetic_ratio=1.5)
    with pytest.raises(DataError, match="friction_scale=.* must be 6 factors"):
        TwinParams(friction_scale=(1.0, 1.0))
    bad = tmp_path / "bad.json"
    bad.write_text("{\n oops")
    with pytest.raises(DataError, match=r"bad.json, line 2, column 2: not valid JSON"):
        load_twin_params(bad)
    bad.write_text(json.dumps({"schema": "other"}))
    with pytest.raises(DataError, match="not a twin parameter file"):
        load_twin_params(bad)


def test_a_switched_off_break_loose_is_not_written_and_a_switched_on_one_round_trips(tmp_path):
    """Off (b = 1) is not written, so files from before break-loose keep their bytes; the
    shipped twin breaks loose (b = 1.3), so the off case takes ``b = 1`` explicitly."""
    p = shipped_twin_params().with_values(breakaway_ratio=1.0)
    save_twin_params(tmp_path / "off.json", p)
    assert "breakaway_ratio" not in json.loads((tmp_path / "off.json").read_text())["params"]
    assert load_twin_params(tmp_path / "off.json") == p
    shipped = shipped_twin_params()
    save_twin_params(tmp_path / "shipped.json", shipped)
    assert json.loads((tmp_path / "shipped.json").read_text())["params"]["breakaway_ratio"] == 1.3
    assert load_twin_params(tmp_path / "shipped.json") == shipped
    on = p.with_values(breakaway_ratio=1.4)
    save_twin_params(tmp_path / "on.json", on)
    assert json.loads((tmp_path / "on.json").read_text())["params"]["breakaway_ratio"] == 1.4
    assert load_twin_params(tmp_path / "on.json") == on
