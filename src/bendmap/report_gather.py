"""Gathering the report's data from the package's modules (the adapters behind
:func:`bendmap.report_sections.build_sections`).

Each function returns plain data for a section builder, or ``None`` with a reason when the
module that computes it is not part of this installation. Errors raised while computing are
not hidden: they propagate.
"""

from __future__ import annotations

from typing import Any

from bendmap.report import Section, not_computed
from bendmap.report_sections import TITLE_PLAN, TITLE_VALIDATION, module_available
from bendmap.sweeps import Sweeps

__all__ = [
    "sweeps_or_reason",
    "map_or_reason",
    "overlays_from_map",
    "onset_tables",
    "fit_rows",
    "inverse_at_paper_points",
    "result_sections",
]


def _absent(module: str) -> str:
    return f"module bendmap.{module} is not part of this installation"


def sweeps_or_reason(sweeps: Sweeps | None) -> tuple[Sweeps | None, str]:
    """The given sweeps, or the embedded reference sweeps, or ``None`` and why."""
    if sweeps is not None:
        return sweeps, ""
    if not module_available("reference"):
        return None, _absent("reference") + " (no embedded reference sweeps)"
    from bendmap.reference import reference_sweeps

    return reference_sweeps(), ""


def map_or_reason(statics_map: Any, sweeps: Sweeps | None, sweeps_reason: str
                  ) -> tuple[Any, str]:
    """The given map, or the map built from ``sweeps``, or ``None`` and why."""
    if statics_map is not None:
        return statics_map, ""
    if not module_available("statics"):
        return None, _absent("statics")
    if sweeps is None:
        return None, f"no sweeps to build the map from ({sweeps_reason})"
    from bendmap.statics import map_from_sweeps

    return map_from_sweeps(sweeps), ""


def overlays_from_map(statics_map: Any) -> tuple[Any, Any]:
    """Fitted curves and onsets per (n_units, unit) for the sweep figures, or ``(None, None)``."""
    if statics_map is None:
        return None, None
    from bendmap.plots_data import fits_from_map, onsets_from_map

    return fits_from_map(statics_map), onsets_from_map(statics_map)


def onset_tables(statics_map: Any) -> Any:
    """Onset tables per robot size (columns as :func:`bendmap.paper.onset_table`), or None."""
    if statics_map is None:
        return None
    from bendmap.plots_data import onset_tables_from_map

    return onset_tables_from_map(statics_map)


def fit_rows(statics_map: Any) -> Any:
    """One row per fitted curve (see :func:`bendmap.report_sections.fit_section`), or None."""
    if statics_map is None:
        return None
    from bendmap.plots_data import fit_rows_from_map

    return fit_rows_from_map(statics_map)


def inverse_at_paper_points(statics_map: Any) -> Any:
    """The map's T_s at the rows of Tables 4-6, per robot size, or None."""
    if statics_map is None:
        return None
    from bendmap.plots_data import inverse_at_paper_points as compute

    return compute(statics_map)


def result_sections(statics_map: Any, map_reason: str, *, validation: Any = None,
                    plans: Any = None, sweeps: Sweeps | None = None, given_sweeps: bool = False,
                    skip: tuple[str, ...] = ()) -> list[Section]:
    """The validation and planning sections (computed on the twin when not given).

    ``skip`` may hold ``"validation"`` and ``"plans"``: those sections say they were skipped.
    """
    out = []
    if "validation" in skip:
        out.append(not_computed(TITLE_VALIDATION, "skipped on request (--skip validation)"))
    elif validation is None and not module_available("validation_setup"):
        out.append(not_computed(TITLE_VALIDATION, _absent("validation_setup")
                                + " (the validation protocol on the twin)"))
    else:
        from bendmap.report_validation import validation_section

        out.append(validation_section(validation, statics_map,
                                      sweeps=sweeps if given_sweeps else None))
    if "plans" in skip:
        out.append(not_computed(TITLE_PLAN, "skipped on request (--skip plans)"))
    elif plans is None and not module_available("planning"):
        out.append(not_computed(TITLE_PLAN, _absent("planning")))
    elif plans is None and statics_map is None:
        out.append(not_computed(TITLE_PLAN, f"no statics map ({map_reason})"))
    elif plans is None and 3 not in statics_map.sizes():
        out.append(not_computed(TITLE_PLAN, "the statics map has no 3-unit curves; the plan of "
                                "the paper's 3-unit robot needs them (sizes in the map: "
                                f"{', '.join(map(str, statics_map.sizes()))})"))
    else:
        from bendmap.report_results import plan_section

        out.append(plan_section(plans, statics_map))
    return out
