"""What the report shows, computed before it is rendered: :class:`ReportInputs`.

The report only renders: :func:`bendmap.report.build.build_sections` turns one
:class:`ReportInputs` into sections. The values are computed elsewhere (by
:func:`bendmap.pipeline.report_inputs` for ``bendmap report`` and ``bendmap demo``, or by hand);
a result that was not computed is ``None`` and ``reasons[name]`` says why, which the report
shows as "Not computed: <reason>".
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from bendmap.errors import DataError
from bendmap.sweeps.table import Sweeps

if TYPE_CHECKING:
    from bendmap.planning.standard import PlannedPath
    from bendmap.robot import RobotDescription
    from bendmap.validation.result import ValidationResult
    from bendmap.validation.sections import SectionValidationResult

__all__ = ["RESULT_FIELDS", "OPTIONAL_FIELDS", "SectionsResults", "ReportInputs"]

#: The fields that each feed one section; ``None`` there needs a reason.
RESULT_FIELDS: tuple[str, ...] = ("sweeps", "onset_tables", "fit_rows", "inverse_ts_g",
                                  "validation", "plans")
#: Fields whose section is left out when they are ``None`` without a reason (inputs made
#: before the section existed); with a reason the report says why it was not computed.
OPTIONAL_FIELDS: tuple[str, ...] = ("sections",)


@dataclass(frozen=True, eq=False)
class SectionsResults:
    """The multi-section part of the report (``docs/multisection.md``).

    Attributes
    ----------
    description : RobotDescription
        The robot whose shape is drawn (the default: 4 sections of 3 units).
    tl_g, ts_g : tuple of float
        Its tensions per section [gf], distal first.
    theta_deg : array (J,)
        Every unit's angle there on the twin [deg], distal first.
    validation : tuple of SectionValidationResult
        ``composed`` and ``isolated`` runs for each number of sections.
    calibration : str
        How the composed maps were calibrated (shown beside the table).
    """

    description: RobotDescription
    tl_g: tuple[float, ...]
    ts_g: tuple[float, ...]
    theta_deg: np.ndarray
    validation: tuple[SectionValidationResult, ...]
    calibration: str = ""

    def __post_init__(self) -> None:
        theta = np.array(self.theta_deg, dtype=float)
        n = self.description.n_sections
        if len(self.tl_g) != n or len(self.ts_g) != n:
            raise DataError(f"sections results: {len(self.tl_g)} T_l and {len(self.ts_g)} T_s "
                            f"for a robot of {n} sections")
        if theta.shape != (sum(self.description.units_per_section),):
            raise DataError(f"sections results: {theta.shape} unit angles for a robot of "
                            f"{sum(self.description.units_per_section)} units")
        theta.setflags(write=False)
        object.__setattr__(self, "theta_deg", theta)
        object.__setattr__(self, "tl_g", tuple(map(float, self.tl_g)))
        object.__setattr__(self, "ts_g", tuple(map(float, self.ts_g)))
        object.__setattr__(self, "validation", tuple(self.validation))


@dataclass(frozen=True)
class ReportInputs:
    """Every computed result the report shows (``None``: not computed, see ``reasons``).

    Attributes
    ----------
    sweeps : Sweeps or None
        The sweep table (sweeps and loops figures, Figures 3-8).
    fits, onsets : mapping or None
        Overlays of the sweeps figures: ``{n_units: {unit: {tl_g: (theta_deg, ts_g)}}}`` and
        ``{n_units: {unit: {tl_g: (ts_onset_g, theta_after_deg)}}}``
        (:func:`bendmap.viz.data.fits_from_map`, :func:`bendmap.viz.data.onsets_from_map`);
        ``None`` draws the data alone.
    onset_tables : mapping or None
        ``{n_units: columns}`` as :func:`bendmap.published.onset_table` (Tables 1-3).
    fit_rows : sequence of mappings or None
        One row per fitted curve (:func:`bendmap.viz.data.fit_rows_from_map`).
    inverse_ts_g : mapping or None
        ``{n_units: T_s [gf]}`` at the paper's points of Tables 4-6.
    validation : tuple of ValidationResult or None
        The validation runs (:func:`bendmap.validation.runs.demo_validation`).
    validation_source : str
        What the validated methods were built from (shown beside the validation table).
    plans : tuple of PlannedPath or None
        The plans of the paper's arc (:func:`bendmap.planning.standard.standard_plans`).
    sections : SectionsResults or None
        The multi-section results (optional: without them and without a reason, the report
        has no multi-section section).
    reasons : mapping str -> str
        Why each ``None`` field of :data:`RESULT_FIELDS` (and of :data:`OPTIONAL_FIELDS`, when
        skipped) was not computed.
    """

    sweeps: Sweeps | None = None
    fits: Mapping[int, Mapping[str, Any]] | None = None
    onsets: Mapping[int, Mapping[str, Any]] | None = None
    onset_tables: Mapping[int, Mapping[str, np.ndarray]] | None = None
    fit_rows: Sequence[Mapping[str, Any]] | None = None
    inverse_ts_g: Mapping[int, np.ndarray] | None = None
    validation: tuple[ValidationResult, ...] | None = None
    validation_source: str = "the embedded reference data"
    plans: tuple[PlannedPath, ...] | None = None
    sections: SectionsResults | None = None
    reasons: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        for key in ("validation", "plans", "fit_rows"):
            value = getattr(self, key)
            if value is not None:
                object.__setattr__(self, key, tuple(value))
        unknown = sorted(set(self.reasons) - set(RESULT_FIELDS + OPTIONAL_FIELDS))
        if unknown:
            raise DataError(f"report inputs: reasons for unknown result(s) {', '.join(unknown)}; "
                            f"valid: {', '.join(RESULT_FIELDS + OPTIONAL_FIELDS)}")
        if self.sections is not None and self.reasons.get("sections"):
            raise DataError("report inputs: sections was computed, but reasons['sections'] "
                            f"says it was not ({self.reasons['sections']!r})")
        for key in RESULT_FIELDS:
            given, reason = getattr(self, key) is not None, self.reasons.get(key, "")
            if not given and not reason:
                raise DataError(f"report inputs: {key} was not computed; say why in "
                                f"reasons[{key!r}]")
            if given and reason:
                raise DataError(f"report inputs: {key} was computed, but reasons[{key!r}] says "
                                f"it was not ({reason!r})")
        object.__setattr__(self, "reasons", MappingProxyType(dict(self.reasons)))

    def reason(self, name: str) -> str:
        """Why the result ``name`` was not computed ('' when it was)."""
        return self.reasons.get(name, "")
