"""The target grid of the multi-section validation (``docs/multisection.md``): one
:class:`SectionTarget` is a bend and a T_l per section, distal first; :data:`SECTION_TARGETS`
is the documented grid and :func:`targets_for` its first S sections. The validation that runs
it is :mod:`bendmap.validation.sections`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from bendmap.errors import DataError
from bendmap.naming import check_n_sections

__all__ = ["SectionTarget", "SECTION_TARGETS", "targets_for"]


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
