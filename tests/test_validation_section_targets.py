"""The multi-section validation's target grid (``bendmap.validation.section_targets``)."""

import pytest

from bendmap.validation.section_targets import SECTION_TARGETS, SectionTarget


def test_the_documented_grid_is_the_grid_validated():
    """docs/multisection.md's grid table lists every target of ``SECTION_TARGETS`` (bends and
    T_l, distal first), in order."""
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[1] / "docs" / "multisection.md").read_text()
    rows = []
    for line in doc.split("| target | section bend [deg] | T_l [gf] |", 1)[1].splitlines()[2:]:
        if not line.startswith("|"):
            break
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows.append(SectionTarget(tuple(map(float, cells[1].split(","))),
                                  tuple(map(float, cells[2].split(",")))))
    assert tuple(rows) == SECTION_TARGETS


def test_the_default_robot_keeps_the_documented_grid_and_other_sections_are_scaled():
    """targets_for_robot: sections of three paper units keep their bends exactly; a section of
    two units of a 17-deg stop takes 2 x 17 / (3 x 19.1) of each bend (to 0.1 deg); T_l is
    kept."""
    from bendmap.geometry import PAPER_UNIT, UnitGeometry
    from bendmap.robot import RobotDescription, Section, default_robot
    from bendmap.validation.section_targets import targets_for, targets_for_robot

    for s in (1, 3, 4, 6):
        assert targets_for_robot(default_robot(s)) == targets_for(s)
    small = UnitGeometry(diameter_mm=18.0, height_mm=15.0, ball_radius_mm=7.0,
                         max_bend_deg=17.0)
    desc = RobotDescription((Section(2, small, 7.5), Section(3, PAPER_UNIT, 7.0)))
    got, base = targets_for_robot(desc), targets_for(2)
    k = 2 * 17.0 / (3 * PAPER_UNIT.max_bend_deg)
    for g, b in zip(got, base, strict=True):
        assert g.tl_g == b.tl_g
        assert g.section_bend_deg[0] == round(b.section_bend_deg[0] * k, 1)
        assert g.section_bend_deg[1] == b.section_bend_deg[1]


def test_a_section_grid_file_reads_back_the_grid_it_was_written_from(tmp_path):
    from bendmap.validation.section_targets import (
        csv_text_from_targets,
        targets_for,
        targets_from_csv,
    )

    grid = targets_for(4)
    path = tmp_path / "grid.csv"
    path.write_text("# a lab's grid\n" + csv_text_from_targets(grid))
    assert targets_from_csv(path, 4) == grid
    # the rows of a target may come in any order; targets keep the order of their first row
    path.write_text("section,target,tl_g,section_bend_deg\n2,7,300,-12\n1,3,200,10\n"
                    "1,7,250,14.5\n2,3,200,11\n")
    assert targets_from_csv(path, 2) == (SectionTarget((14.5, -12.0), (250.0, 300.0)),
                                         SectionTarget((10.0, 11.0), (200.0, 200.0)))


@pytest.mark.parametrize("text, message", [
    ("", "empty section grid; expected a header target,section,section_bend_deg,tl_g"),
    ("target,section,bend_deg,tl_g\n", "line 1: columns must be target, section, "
     "section_bend_deg, tl_g, got target, section, bend_deg, tl_g"),
    ("target,section,section_bend_deg,tl_g\n", "no targets"),
    ("target,section,section_bend_deg,tl_g\n0,1,20\n", "line 2: expected 4 fields"),
    ("target,section,section_bend_deg,tl_g\n0,3,20,200\n",
     "line 2: column section: '3' must be an integer in 1..2"),
    ("target,section,section_bend_deg,tl_g\n-1,1,20,200\n",
     "line 2: column target: '-1' must be an integer in 0..1000000"),
    ("target,section,section_bend_deg,tl_g\n0,\u00b2,20,200\n",
     "line 2: column section: '\u00b2' must be an integer in 1..2"),
    ("target,section,section_bend_deg,tl_g\n0,1,abc,200\n",
     "line 2: column section_bend_deg: not a number: 'abc'"),
    ("target,section,section_bend_deg,tl_g\n0,1,0,200\n",
     "line 2: column section_bend_deg: 0 must be in -60..60 deg, not 0"),
    ("target,section,section_bend_deg,tl_g\n0,1,20,9000\n",
     "line 2: column tl_g: 9000 must be in (0, 5000] g"),
    ("target,section,section_bend_deg,tl_g\n0,1,20,200\n0,1,21,200\n",
     "line 3: target 0 names section 1 twice"),
    ("target,section,section_bend_deg,tl_g\n0,1,20,200\n1,1,20,200\n1,2,20,200\n",
     "line 2: target 0 has no row for section 2 of 1..2"),
])
def test_a_bad_section_grid_file_is_refused_naming_the_line_and_value(tmp_path, text, message):
    from bendmap.errors import DataError
    from bendmap.validation.section_targets import targets_from_csv

    path = tmp_path / "grid.csv"
    path.write_text(text)
    with pytest.raises(DataError) as exc:
        targets_from_csv(path, 2)
    assert str(exc.value).startswith(str(path))
    assert message in str(exc.value)


def test_a_scaled_grid_past_the_bend_range_is_refused_naming_the_robot_and_the_way_out():
    """Sections of five paper units scale target 3's 40 deg to 66.7 deg, past the -60..60 deg
    of a section target: the refusal names the robot, the section, the target and
    --section-grid (it was SectionTarget's message, which named none of them)."""
    from bendmap.errors import DataError
    from bendmap.robot import RobotDescription, Section
    from bendmap.validation.section_targets import targets_for_robot

    desc = RobotDescription(tuple(Section(5) for _ in range(4)), name="four of five")
    with pytest.raises(DataError, match=r"robot 'four of five': the documented section grid "
                                        r"scaled to its sections' reach asks 66\.7 deg of "
                                        r"section 4 in target 3 .*--section-grid GRID\.csv"):
        targets_for_robot(desc)
    assert max(abs(b) for t in targets_for_robot(RobotDescription(
        tuple(Section(4) for _ in range(4)))) for b in t.section_bend_deg) == 53.3
