"""The multi-section robot description and its TOML form."""

import math

import pytest

from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.naming import section_names, section_unit_names
from bendmap.robot import (
    MAX_DEFAULT_LEVEL_G,
    RobotDescription,
    Section,
    default_hole_radius_mm,
    default_robot,
    default_tl_levels_g,
)
from bendmap.robotfile import load_robot_file, robot_from_dict


def test_default_robot_is_four_sections_of_three_paper_units():
    r = default_robot()
    assert r.units_per_section == (3, 3, 3, 3)
    assert r.unit_names[:4] == ("s1.distal", "s1.middle", "s1.proximal", "s2.distal")
    assert r.unit_names[-1] == "s4.proximal"
    assert r.hole_radius_mm[0] == 8.5
    assert r.sections[0].unit == PAPER_UNIT


def test_default_hole_radii_follow_the_hole_circle():
    # holes on the 8.5 mm circle at 1.5 mm pitch: arm R cos(q p / R)
    assert default_hole_radius_mm(1) == pytest.approx(8.5 * math.cos(1.5 / 8.5))
    assert default_hole_radius_mm(2) == default_hole_radius_mm(1)
    assert default_hole_radius_mm(3) == pytest.approx(8.5 * math.cos(3.0 / 8.5))
    small = UnitGeometry(diameter_mm=16.0, ball_radius_mm=6.0)
    assert default_hole_radius_mm(0, small) == 6.5


def test_proximal_sections_calibrate_higher_levels():
    assert default_tl_levels_g(0) == (100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0)
    assert default_tl_levels_g(3)[-1] == 4000.0
    assert 1250.0 in default_tl_levels_g(1) and max(default_tl_levels_g(1)) == 2000.0
    # from the fifth section on, the levels stop at 5 kg (higher ones never bend in a sweep)
    assert default_tl_levels_g(4)[-1] == default_tl_levels_g(7)[-1] == MAX_DEFAULT_LEVEL_G
    assert default_tl_levels_g(7) == default_tl_levels_g(4)


def test_section_names():
    assert section_names(3) == ("s1", "s2", "s3")
    assert section_unit_names((2, 1)) == ("s1.distal", "s1.proximal", "s2.unit")
    with pytest.raises(DataError, match=r"n_sections must be an integer in 1\.\.8, got 9"):
        section_names(9)


@pytest.mark.parametrize("kwargs, match", [
    ({"hole_radius_mm": -1.0}, r"hole_radius_mm = -1.0 is outside \(0, 10\) mm"),
    ({"hole_radius_mm": 10.0}, r"hole_radius_mm = 10.0 is outside"),
    ({"n_units": 0}, r"n_units must be an integer in 1\.\.12"),
    ({"tl_levels_g": (100.0,)}, r"at least two distinct ascending"),
    ({"tl_levels_g": (300.0, 200.0)}, r"at least two distinct ascending"),
])
def test_section_rejects_bad_values(kwargs, match):
    with pytest.raises(DataError, match=match):
        Section(**kwargs)


def test_zero_sections_is_an_error():
    with pytest.raises(DataError, match="a robot needs 1..8 sections, got 0"):
        RobotDescription(())


def test_toml_five_sections_of_two(tmp_path):
    f = tmp_path / "ROBOT.toml"
    f.write_text('name = "five"\nsections = 5\nunits_per_section = 2\n'
                 '[unit]\nheight_mm = 15.0\n')
    r = load_robot_file(f)
    assert r.name == "five" and r.units_per_section == (2,) * 5
    assert r.sections[4].unit.height_mm == 15.0
    assert r.unit_names[-1] == "s5.proximal"


def test_toml_section_tables(tmp_path):
    f = tmp_path / "ROBOT.toml"
    f.write_text('[[section]]\nunits = 3\n[[section]]\nunits = 2\nhole_radius_mm = 7.0\n'
                 'tl_levels_g = [100, 500, 1500]\n[section.unit]\nmax_bend_deg = 15.0\n')
    r = load_robot_file(f)
    assert r.units_per_section == (3, 2)
    assert r.hole_radius_mm == (8.5, 7.0)
    assert r.sections[1].tl_levels_g == (100.0, 500.0, 1500.0)
    assert r.sections[1].unit.max_bend_deg == 15.0 and r.sections[0].unit.max_bend_deg == 19.1


@pytest.mark.parametrize("doc, match", [
    ({"sections": 0}, r"R\.toml: sections = 0 must be an integer in 1\.\.8"),
    ({"section": [{"hole_radius_mm": -2.0}]},
     r"R\.toml: section\[1\]: hole_radius_mm = -2\.0 is outside \(0, 10\) mm"),
    ({"section": [{}, {"units": 13}]}, r"section\[2\]: units = 13 must be an integer in 1\.\.12"),
    ({"sections": 3, "section": [{}]}, r"sections = 3 but 1 \[\[section\]\] tables given"),
    ({"colour": "red"}, r"R\.toml: unknown field\(s\) colour; valid: name, sections"),
    ({"unit": {"height": 3}}, r"\[unit\]: unknown field\(s\) height"),
    ({"unit": {"diameter_mm": -3.0}}, r"\[unit\]: UnitGeometry\.diameter_mm must be > 0"),
    ({"section": [{"tl_levels_g": "low"}]}, r"section\[1\]: tl_levels_g = 'low' must be a list"),
])
def test_toml_errors_name_file_field_value(doc, match):
    with pytest.raises(DataError, match=match):
        robot_from_dict(doc, source="R.toml")


def test_toml_syntax_error(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text("sections = = 3\n")
    with pytest.raises(DataError, match=r"bad\.toml: not valid TOML"):
        load_robot_file(f)


def test_conventions_page_lists_every_unit_field_with_its_default():
    """docs/conventions.md "Robot files" is where a newcomer finds the [unit] fields of
    ROBOT.toml: the table holds every UnitGeometry field, in order, with its default."""
    import dataclasses
    import re
    from pathlib import Path

    from bendmap.geometry import UnitGeometry

    page = (Path(__file__).resolve().parents[1] / "docs" / "conventions.md").read_text()
    table = page.split("### Robot files", 1)[1].split("\n\n")[1]
    rows = re.findall(r"^\| `(\w+)` \| ([\d.]+) \|", table, flags=re.M)
    assert [(f.name, f.default) for f in dataclasses.fields(UnitGeometry)] \
        == [(name, float(v)) for name, v in rows]
