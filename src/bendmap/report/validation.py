"""Report section and figures of the validation protocol (Tables 4-6, both methods).

:func:`validation_section` renders validation runs computed before
(:class:`bendmap.validation.result.ValidationResult` values; for the report and the demo,
:func:`bendmap.validation.runs.demo_validation` on the digital twin, seeded, for 1, 2 and 3
units, bending and mixed approaches, the paper's method and bendmap's); it runs nothing itself.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from bendmap import published
from bendmap.naming import unit_names
from bendmap.report.document import ReportFigure, Section, Table
from bendmap.report.sections import TITLE_VALIDATION
from bendmap.viz.common import figure_bytes
from bendmap.viz.data import validation_columns
from bendmap.viz.results import plot_validation_grid

if TYPE_CHECKING:
    from bendmap.validation.result import ValidationResult

__all__ = ["validation_section"]

#: Which approach the figure of a robot size shows, first present first: the mixed approach
#: is where the methods differ (with the bend approach alone they command the same tensions).
_FIGURE_APPROACHES = ("mixed", "release", "sequence", "bend")


def _figure_approach(present: Sequence[str]) -> str:
    return next((a for a in _FIGURE_APPROACHES if a in present), present[0])


def validation_section(validation: Sequence[ValidationResult], *,
                       source: str = "the embedded reference data") -> Section:
    """Summary per (size, approach, method) beside the published averages, and figures.

    ``source`` says what the methods were built from.
    """
    robots = sorted({f"{r.robot} (seed {r.meta.get('seed', '?')})" for r in validation})
    note = (f"The paper's protocol (Section 3.1) on {', '.join(robots) or 'no robot'}, the "
            f"same seed for both methods, built from {source}; mixed: each target also "
            "approached by releasing from a larger angle.")
    rows = []
    for r in validation:
        s = r.summary()
        pub = published.PUBLISHED_VALIDATION.get(r.n_units, {})
        bend = r.settings.approach == "bend"
        rows.append((r.n_units, r.settings.approach, r.method, s["n_points"],
                     s["n_not_commanded"], s["mean_abs_error_deg"], s["std_abs_error_deg"],
                     s["mean_pct_error"], s["std_pct_error"], s["max_abs_error_deg"],
                     pub.get("mean_abs_error_deg", np.nan) if bend else np.nan,
                     pub.get("mean_pct_error", np.nan) if bend else np.nan))
    table = Table("Validation errors per robot size, approach and method",
                  ("n_units", "approach", "method", "points", "not commanded",
                   "mean |error| [deg]", "std |error| [deg]", "mean error [%]", "std error [%]",
                   "max |error| [deg]", "published mean |error| [deg]",
                   "published mean error [%]"), tuple(rows),
                  note="Published averages (bending approach): 0.3 / 0.7 / 0.6 deg and "
                       "2.7 / 6.6 / 5.3 % for 1 / 2 / 3 units.")
    figures = []
    for n in sorted({r.n_units for r in validation}):
        approach = _figure_approach([r.settings.approach for r in validation if r.n_units == n])
        results = {r.method: validation_columns(r) for r in validation
                   if r.n_units == n and r.settings.approach == approach}
        axes = plot_validation_grid(results, unit_names(n), approach=approach)
        figures.append(ReportFigure(
            stem=f"validation_{n}units",
            caption=f"Measured vs target angle, {n} unit(s), {approach} approach, "
                    f"{', '.join(results)}: every point at its target; a marker per method, "
                    "filled where the target was approached by bending, open where by "
                    "releasing; a colour per T_l.",
            png=figure_bytes(np.asarray(axes).ravel()[0].figure)))
    return Section(TITLE_VALIDATION, paragraphs=(note,), tables=(table,), figures=tuple(figures))
