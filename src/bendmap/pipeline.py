"""The orchestration: every result the report shows, computed once, before it is rendered.

:func:`report_inputs` takes sweeps and a statics map (default: the embedded reference data),
computes the onset tables, fit quality and inverse statics from the map, runs the validation
protocol on the digital twin (:func:`bendmap.validation.runs.demo_validation`) and plans the
paper's arc, verified on the twin (:func:`bendmap.planning.standard.standard_plans`), and
returns them as one :class:`bendmap.report.inputs.ReportInputs`. The report
(:func:`bendmap.report.build.build_sections`) then only renders it. ``bendmap report`` and
``bendmap demo`` (:func:`bendmap.demo.run_demo`) are both "compute, then render".
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

from bendmap.errors import DataError
from bendmap.report.inputs import ReportInputs
from bendmap.statics.map import StaticsMap
from bendmap.sweeps.table import Sweeps

__all__ = ["DEMO_SEED", "SKIPPABLE", "sweeps_or_reference", "map_or_built", "sections_results",
           "report_inputs"]

#: Seed of the digital twin in the validation runs (the same for both methods).
DEMO_SEED = 0
#: Results ``bendmap report --skip`` may leave out (the report says they were skipped).
SKIPPABLE: tuple[str, ...] = ("validation", "plans", "sections")
#: The multi-section part of the report: validated for S = 1, 2 on the first targets of the
#: grid (coarse calibration sweeps: the demo stays fast), the shape of the default 12-unit
#: robot at the tensions of ``bendmap forward``'s example.
REPORT_SECTIONS_S: tuple[int, ...] = (1, 2)
REPORT_SECTIONS_TARGETS = 3
SHAPE_TL_G: tuple[float, ...] = (400.0, 400.0, 400.0, 400.0)
SHAPE_TS_G: tuple[float, ...] = (1500.0, 1200.0, 900.0, 700.0)

T = TypeVar("T")
log = logging.getLogger(__name__)
#: ``stage(name, compute)`` runs ``compute()`` and returns its value (the demo times it).
Stage = Callable[[str, Callable[[], Any]], Any]


def _untimed(name: str, compute: Callable[[], T]) -> T:
    log.info("%s", name)
    return compute()


def sweeps_or_reference(sweeps: Sweeps | None) -> Sweeps:
    """The given sweeps, or the embedded reference sweeps."""
    if sweeps is not None:
        return sweeps
    from bendmap.reference import reference_sweeps

    return reference_sweeps()


def map_or_built(statics_map: StaticsMap | None, sweeps: Sweeps | None) -> StaticsMap:
    """The given map, or the map built from ``sweeps`` (None: the embedded reference map)."""
    if statics_map is not None:
        return statics_map
    if sweeps is None:
        from bendmap.reference import reference_map

        return reference_map()
    from bendmap.statics.map import map_from_sweeps

    log.info("fitting the statics map to %s", sweeps.source)
    return map_from_sweeps(sweeps)


def _check_skip(skip: Sequence[str]) -> tuple[str, ...]:
    unknown = [s for s in skip if s not in SKIPPABLE]
    if unknown:
        raise DataError(f"report: cannot skip {', '.join(unknown)}; valid: {', '.join(SKIPPABLE)}")
    return tuple(skip)


def _plans_or_reason(statics_map: StaticsMap, skip: tuple[str, ...]) -> str:
    if "plans" in skip:
        return "skipped on request (--skip plans)"
    if 3 not in statics_map.sizes():
        return ("the statics map has no 3-unit curves; the plan of the paper's 3-unit robot "
                f"needs them (sizes in the map: {', '.join(map(str, statics_map.sizes()))})")
    return ""


def sections_results(seed: int = DEMO_SEED) -> Any:
    """The multi-section results of the report (:class:`bendmap.report.inputs.SectionsResults`):
    the twin's shape of the default 4-section robot at :data:`SHAPE_TL_G`, :data:`SHAPE_TS_G`
    and the section-bend validation (``composed``, ``isolated``) for :data:`REPORT_SECTIONS_S`."""
    import numpy as np

    from bendmap.report.inputs import SectionsResults
    from bendmap.robot import default_robot
    from bendmap.statics.sections import sections_map_from_sweeps
    from bendmap.twin.section_robot import MultiSectionTwin
    from bendmap.twin.section_sweeps import section_sweeps_from_twin
    from bendmap.validation.section_targets import targets_for
    from bendmap.validation.sections import SECTION_METHODS, run_section_validation

    twin = MultiSectionTwin(default_robot(len(SHAPE_TL_G)), seed=seed)
    twin.apply(SHAPE_TL_G, SHAPE_TL_G)
    twin.apply(SHAPE_TL_G, SHAPE_TS_G)
    results = []
    for s in REPORT_SECTIONS_S:
        desc = default_robot(s)
        smap = sections_map_from_sweeps(section_sweeps_from_twin(
            desc, record_every_g=30.0, step_g=5.0, seed=seed), desc.hole_radius_mm)
        grid = targets_for(s)[:REPORT_SECTIONS_TARGETS]
        results += [run_section_validation(smap, m, description=desc, targets=grid, seed=seed)
                    for m in SECTION_METHODS]
    return SectionsResults(twin.description, SHAPE_TL_G, SHAPE_TS_G,
                           np.array(list(twin.true_theta_deg().values())), tuple(results),
                           calibration=(
        f"Maps calibrated from coarse simulated sweeps (5 g steps, a sample every 30 g, seed "
        f"{seed}); the first {REPORT_SECTIONS_TARGETS} targets of the documented grid; the "
        "full study: benchmarks/section_validation.py."))


def report_inputs(sweeps: Sweeps | None = None, statics_map: StaticsMap | None = None, *,
                  validation: Sequence[Any] | None = None, plans: Sequence[Any] | None = None,
                  skip: Sequence[str] = (), seed: int = DEMO_SEED,
                  sizes: Sequence[int] | None = None,
                  approaches: Sequence[str] = ("bend", "mixed"),
                  stage: Stage = _untimed) -> ReportInputs:
    """Compute every result of the report, once.

    Parameters
    ----------
    sweeps : Sweeps, optional
        Default: the embedded reference sweeps. When given, the validated methods are built
        from them too (else from the embedded reference).
    statics_map : StaticsMap, optional
        Default: the map built from ``sweeps`` (the cached reference map without sweeps).
    validation, plans : sequences, optional
        Results computed before (ValidationResult, PlannedPath values); used as they are
        (a given validation is described as built from the embedded reference data).
    skip : sequence of str
        Results not to compute (:data:`SKIPPABLE`); the report says they were skipped.
    seed : int
        Twin seed of the validation runs.
    sizes : sequence of int, optional
        Robot sizes validated (default: those of ``sweeps`` up to 3, or 1, 2, 3).
    approaches : sequence of str
        Validation approaches.
    stage : callable
        ``stage(name, compute)`` around the two runs on the twin (the demo times them).
    """
    from bendmap.viz import data

    skip = _check_skip(skip)
    smap = map_or_built(statics_map, sweeps)
    reasons: dict[str, str] = {}
    source = "the embedded reference data"
    if validation is None and "validation" in skip:
        reasons["validation"] = "skipped on request (--skip validation)"
    elif validation is None:
        from bendmap.validation.runs import demo_validation

        if sizes is None:
            sizes = (1, 2, 3) if sweeps is None else tuple(n for n in sweeps.sizes() if n <= 3)
        built = smap if statics_map is None and sweeps is not None else None  # not twice
        validation = stage("validation protocol on the twin", lambda: demo_validation(
            seed=seed, sizes=tuple(sizes), approaches=tuple(approaches), sweeps=sweeps,
            statics_map=built))
        source = source if sweeps is None else sweeps.source
    plans_reason = "" if plans is not None else _plans_or_reason(smap, skip)
    if plans_reason:
        reasons["plans"] = plans_reason
    elif plans is None:
        from bendmap.planning.standard import standard_plans
        from bendmap.twin.robot import TwinRobot

        plans = stage("plan the paper's arc (verified on the twin)",
                      lambda: standard_plans(smap, TwinRobot))
    sections = None
    if "sections" in skip:
        reasons["sections"] = "skipped on request (--skip sections)"
    else:
        sections = stage("multi-section robots on the twin", lambda: sections_results(seed))
    return ReportInputs(
        sweeps=sweeps_or_reference(sweeps), fits=data.fits_from_map(smap),
        onsets=data.onsets_from_map(smap), onset_tables=data.onset_tables_from_map(smap),
        fit_rows=data.fit_rows_from_map(smap), inverse_ts_g=data.inverse_at_paper_points(smap),
        validation=None if validation is None else tuple(validation), validation_source=source,
        plans=None if plans is None else tuple(plans), sections=sections, reasons=reasons)
