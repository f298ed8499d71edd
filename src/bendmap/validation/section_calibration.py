"""The composed maps the multi-section validation commands with, calibrated once per robot from
simulated sweeps of the twin (default noise and scatter), cached within a run: the bending map
(:func:`calibrated_sections_map`), its releasing branches (:func:`calibrated_sections_release`)
and the sweeps they are fitted from (:func:`calibration_sweeps`). The validation is
:mod:`bendmap.validation.sections`.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

from bendmap.errors import DataError
from bendmap.robot import RobotDescription
from bendmap.statics.section_release import SectionsRelease, sections_release_from_sweeps
from bendmap.statics.sections import SectionsMap, sections_map_from_sweeps
from bendmap.sweeps.table import Sweeps

__all__ = ["CALIBRATION_REFINE_G", "calibrated_sections_map", "calibrated_sections_release",
           "calibration_sweeps"]


#: Sub-increment [gf] of the calibration sweeps' increments in which a joint slips
#: (``section_sweeps_from_twin(refine_g=)``; None: the sweeps' plain 2 g increments).
CALIBRATION_REFINE_G: float | None = None


def calibrated_sections_map(description: RobotDescription, seed: int | None = None,
                            n_sweeps: int = 1, refine_g: float | None = CALIBRATION_REFINE_G
                            ) -> SectionsMap:
    """The composed map of ``description``, calibrated from simulated sweeps of the twin
    (default noise and scatter; ``seed`` default: the reference dataset's; ``n_sweeps`` sweeps
    per level and ``refine_g``, :func:`calibration_sweeps`), cached."""
    return _calibrated(description, seed, n_sweeps, refine_g)[0]


def calibrated_sections_release(description: RobotDescription, seed: int | None = None,
                                n_sweeps: int = 1, refine_g: float | None = CALIBRATION_REFINE_G
                                ) -> SectionsRelease:
    """:func:`calibrated_sections_map` with the releasing branches of the same sweeps."""
    return _calibrated(description, seed, n_sweeps, refine_g)[1]


def calibration_sweeps(description: RobotDescription, seed: int | None = None,
                       n_sweeps: int = 1, refine_g: float | None = CALIBRATION_REFINE_G
                       ) -> Sweeps:
    """The calibration sweeps of ``description``: ``n_sweeps`` runs of both experiments
    (:func:`~bendmap.twin.section_sweeps.section_sweeps_from_twin`, seeds ``seed``,
    ``seed + 1``, ..., default the reference dataset's; its increments refined to ``refine_g``
    where a joint slips, None: not refined) in one table, every run's sweep ids after the
    previous run's, so that every T_l level holds ``n_sweeps`` sweeps."""
    from bendmap.sweeps.table import concat_sweeps
    from bendmap.twin.generate import REFERENCE_SEED
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    if isinstance(n_sweeps, bool) or not isinstance(n_sweeps, int) or not 1 <= n_sweeps <= 20:
        raise DataError(f"n_sweeps={n_sweeps!r}: sweeps per level must be an integer in 1..20")
    first = REFERENCE_SEED if seed is None else int(seed)
    parts, offset = [], 0
    for k in range(n_sweeps):
        sw = section_sweeps_from_twin(description, seed=first + k, refine_g=refine_g)
        ids = sw.sweep_id - sw.sweep_id.min() + offset
        offset = int(ids.max()) + 1
        parts.append(replace(sw, sweep_id=ids))
    return parts[0] if n_sweeps == 1 else concat_sweeps(parts, source=parts[0].source)


@lru_cache(maxsize=8)
def _calibrated(description: RobotDescription, seed: int | None, n_sweeps: int,
                refine_g: float | None) -> tuple[SectionsMap, SectionsRelease]:
    sweeps = calibration_sweeps(description, seed, n_sweeps, refine_g)
    smap = sections_map_from_sweeps(sweeps, description.hole_radius_mm)
    return smap, sections_release_from_sweeps(sweeps, smap)
