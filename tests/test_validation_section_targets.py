"""The multi-section validation's target grid (``bendmap.validation.section_targets``)."""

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
