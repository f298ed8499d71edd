"""The target grid of the multi-section validation (``docs/multisection.md``): one
:class:`SectionTarget` is a bend and a T_l per section, distal first; :data:`SECTION_TARGETS`
is the documented grid and :func:`targets_for` its first S sections; :func:`targets_for_robot`
scales it to a robot of other sections, and :func:`targets_from_csv` reads a lab's own grid
(``--section-grid GRID.csv``). The validation that runs it is :mod:`bendmap.validation.sections`.
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

from bendmap.errors import DataError
from bendmap.fileio import csv_text, finite_cell, read_numbered_rows
from bendmap.geometry import PAPER_UNIT
from bendmap.naming import check_n_sections

if TYPE_CHECKING:
    from bendmap.robot import RobotDescription

__all__ = ["SectionTarget", "SECTION_TARGETS", "GRID_COLUMNS", "targets_for",
           "targets_for_robot", "targets_from_csv", "csv_text_from_targets"]

#: Columns of a section-grid file, one row per (target, section); sections numbered 1 .. S,
#: distal first (``docs/conventions.md``).
GRID_COLUMNS = ("target", "section", "section_bend_deg", "tl_g")


@dataclass(frozen=True)
class SectionTarget:
    """One target of the grid: a bend per section [deg] and a T_l per section [gf], distal
    first, for four sections (a robot of S sections takes the first S of each)."""

    section_bend_deg: tuple[float, ...]
    tl_g: tuple[float, ...]

    def __post_init__(self) -> None:
        b, t = tuple(map(float, self.section_bend_deg)), tuple(map(float, self.tl_g))
        if not b or len(b) != len(t):
            raise DataError(f"SectionTarget: {len(b)} bends and {len(t)} T_l values; give one "
                            "of each per section")
        if any(not (math.isfinite(v) and 0 < abs(v) <= 60) for v in b):
            raise DataError(f"SectionTarget: section_bend_deg {list(b)} must be in "
                            "-60..60 deg, not 0")
        if any(not (math.isfinite(v) and 0 < v <= 5000) for v in t):
            raise DataError(f"SectionTarget: tl_g {list(t)} must be in (0, 5000] g")
        object.__setattr__(self, "section_bend_deg", b)
        object.__setattr__(self, "tl_g", t)

    def first(self, n_sections: int) -> SectionTarget:
        """The target of the first ``n_sections`` sections (a longer robot repeats the
        pattern: section ``j`` takes entry ``j mod len``)."""
        idx = [j % len(self.tl_g) for j in range(int(n_sections))]
        return SectionTarget(tuple(self.section_bend_deg[j] for j in idx),
                             tuple(self.tl_g[j] for j in idx))


#: The documented grid (``docs/multisection.md``): both bending sides, mixed magnitudes, a C
#: shape, a graded bend and S-bends. The T_l of a section that bends negative is the larger
#: tendon; where the distal tendons' load passes through, a proximal section may need its own
#: T_l raised to be reachable at all. Target 4's T_l is the lowest-sum one that the composed
#: maps of three calibration draws all reach at S = 1..4 (``benchmarks/section_grid_tl.py``;
#: it was 1000, 200, 200, 500 g, refused at S = 3 and 4 on the re-calibrated twin).
SECTION_TARGETS: tuple[SectionTarget, ...] = (
    SectionTarget((20.0, 20.0, 20.0, 20.0), (200.0, 200.0, 200.0, 200.0)),
    SectionTarget((30.0, 25.0, 20.0, 15.0), (200.0, 200.0, 200.0, 200.0)),
    SectionTarget((-20.0, -20.0, -20.0, -20.0), (500.0, 200.0, 200.0, 200.0)),
    SectionTarget((15.0, 25.0, 35.0, 40.0), (200.0, 200.0, 200.0, 200.0)),
    SectionTarget((-30.0, -25.0, 20.0, 25.0), (1000.0, 500.0, 1000.0, 1000.0)),
)


def targets_for(n_sections: int, targets: Sequence[SectionTarget] = SECTION_TARGETS
                ) -> tuple[SectionTarget, ...]:
    """The grid for a robot of ``n_sections`` sections (the first sections of every target)."""
    n = check_n_sections(n_sections)
    return tuple(t.first(n) for t in targets)


def targets_for_robot(description: RobotDescription,
                      targets: Sequence[SectionTarget] = SECTION_TARGETS
                      ) -> tuple[SectionTarget, ...]:
    """The grid for ``description``: :func:`targets_for` with each section's bend scaled by
    that section's reach (its units times its unit's stop) over the paper's section's (three
    units at the paper unit's stop), rounded to 0.1 deg. T_l is kept. A section of three paper
    units keeps its bends exactly, so the default robot's grid is :func:`targets_for`'s; a
    section of two paper units takes two thirds of them (20 deg -> 13.3 deg)."""
    base = targets_for(description.n_sections, targets)
    ref = 3 * PAPER_UNIT.max_bend_deg
    scale = [s.n_units * s.unit.max_bend_deg / ref for s in description.sections]
    bends = [tuple(b if k == 1.0 else round(b * k, 1)
                   for b, k in zip(t.section_bend_deg, scale, strict=True)) for t in base]
    for i, bs in enumerate(bends):
        for j, b in enumerate(bs):
            if not 0 < abs(b) <= 60:
                raise DataError(
                    f"robot {description.name!r}: the documented section grid scaled to its "
                    f"sections' reach asks {b:g} deg of section {j + 1} in target {i} (a "
                    f"section bend must be in -60..60 deg, not 0); give a grid of its own with "
                    "--section-grid GRID.csv (targets_from_csv)")
    return tuple(SectionTarget(bs, t.tl_g) for bs, t in zip(bends, base, strict=True))


def targets_from_csv(path: str | os.PathLike[str], n_sections: int
                     ) -> tuple[SectionTarget, ...]:
    """A section grid from a CSV file of :data:`GRID_COLUMNS` (``#`` lines are comments): one
    row per target and section, every target naming each section 1 .. ``n_sections`` once.
    Targets keep the order of their first row; the file's ``target`` ids only group the rows
    (the validation numbers the targets 0, 1, .. in that order). Errors name the file, line,
    column and value."""
    n = check_n_sections(n_sections)
    name, header_line, header, rows = read_numbered_rows(
        path, what="section grid", empty_hint=f"; expected a header {','.join(GRID_COLUMNS)}")
    if sorted(header) != sorted(GRID_COLUMNS):
        raise DataError(f"{name}: line {header_line}: columns must be "
                        f"{', '.join(GRID_COLUMNS)}, got {', '.join(header)}")
    cells: dict[int, dict[int, tuple[float, float]]] = {}
    first_line: dict[int, int] = {}
    for lineno, row in rows:
        if len(row) != len(header):
            raise DataError(f"{name}: line {lineno}: expected {len(header)} fields "
                            f"({', '.join(header)}), got {len(row)}")
        rec = dict(zip(header, (c.strip() for c in row), strict=True))
        ids = {}
        for col, lo, hi in (("target", 0, 10**6), ("section", 1, n)):
            raw = rec[col]
            if not (raw.isascii() and raw.isdigit()) or not lo <= int(raw) <= hi:
                raise DataError(f"{name}: line {lineno}: column {col}: {raw!r} must be an "
                                f"integer in {lo}..{hi}")
            ids[col] = int(raw)
        bend = finite_cell(name, lineno, "section_bend_deg", rec["section_bend_deg"])
        tl = finite_cell(name, lineno, "tl_g", rec["tl_g"])
        if not 0 < abs(bend) <= 60:
            raise DataError(f"{name}: line {lineno}: column section_bend_deg: {bend:g} must be "
                            "in -60..60 deg, not 0")
        if not 0 < tl <= 5000:
            raise DataError(f"{name}: line {lineno}: column tl_g: {tl:g} must be in (0, 5000] g")
        got = cells.setdefault(ids["target"], {})
        first_line.setdefault(ids["target"], lineno)
        if ids["section"] in got:
            raise DataError(f"{name}: line {lineno}: target {ids['target']} names section "
                            f"{ids['section']} twice")
        got[ids["section"]] = (bend, tl)
    if not cells:
        raise DataError(f"{name}: no targets; expected rows of {','.join(GRID_COLUMNS)}")
    out = []
    for tid, got in cells.items():
        missing = [j for j in range(1, n + 1) if j not in got]
        if missing:
            raise DataError(f"{name}: line {first_line[tid]}: target {tid} has no row for "
                            f"section{'s' if len(missing) > 1 else ''} "
                            f"{', '.join(map(str, missing))} of 1..{n}")
        out.append(SectionTarget(tuple(got[j][0] for j in range(1, n + 1)),
                                 tuple(got[j][1] for j in range(1, n + 1))))
    return tuple(out)


def csv_text_from_targets(targets: Sequence[SectionTarget]) -> str:
    """``targets`` as the text of a section-grid file (:func:`targets_from_csv` reads it back
    exactly: floats are written with ``repr``)."""
    rows = [(i, j + 1, b, t) for i, tgt in enumerate(targets)
            for j, (b, t) in enumerate(zip(tgt.section_bend_deg, tgt.tl_g, strict=True))]
    return csv_text(GRID_COLUMNS, rows)
