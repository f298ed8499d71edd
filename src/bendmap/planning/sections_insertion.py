"""Insertion of a multi-section robot along a planar path (``docs/planning.md``).

The conventions of :mod:`bendmap.planning.insertion` hold unchanged: insertion point at the
origin, insertion along +x, four sample points per unit, only points beyond the origin scored,
each against the path point at the same arc length. Sections are listed distal first, so the
distal section leaves the channel first. At a step, a section is *active* when at least one of
its units is outside (its base joint at or beyond the origin); the sections still inside stay
relaxed (``T_s = T_l``) and every joint inside the channel is held straight by it.

The configuration at a step is the composed forward statics (:class:`SectionsMap.forward`) at
the tensions of every section, with the joints inside the channel set to 0 (the channel
holds them; the map's wrap of those joints is the only thing this approximation keeps).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError
from bendmap.geometry import POSITION_TOL_MM, UnitGeometry, n_outside_from_depth, sample_s_mm_from_depth
from bendmap.planning.insertion import InsertionStep
from bendmap.planning.paths import ReferencePath
from bendmap.planning.scoring import rss_from_outside_theta, scores_from_theta
from bendmap.planning.sections_result import SectionsPlanStep
from bendmap.robot import RobotDescription

__all__ = ["SectionsStep", "sections_insertion_steps", "theta_from_tensions", "rss_from_tensions",
           "sections_plan_step", "sections_plan_steps", "unit_of", "STEPS_PER_UNIT", "REST_TL_G",
           "TENSION_LIMIT_G"]

#: Insertion steps per unit height (quarter-unit steps: 48 for 12 units).
STEPS_PER_UNIT = 4
#: T_l = T_s of a relaxed section (still inside, or just out of the channel) [gf].
REST_TL_G = 200.0
#: Largest tension a planner may command: the bench's 6 kg [gf].
TENSION_LIMIT_G = 6000.0


@dataclass(frozen=True)
class SectionsStep:
    """One insertion step of a multi-section robot.

    Attributes
    ----------
    insertion : InsertionStep
        Depth, outside units, sample points and reference points (all units, distal first).
    n_active : int
        Sections with at least one unit outside (the distal ``n_active`` sections).
    outside : ndarray of bool, shape (J,)
        Which joints are at or beyond the origin (free to bend), distal first.
    """

    insertion: InsertionStep
    n_active: int
    outside: np.ndarray

    @property
    def step(self) -> int:
        return self.insertion.step

    @property
    def n_outside(self) -> int:
        return self.insertion.n_outside

    @property
    def origin_section(self) -> int:
        """0-based index of the section whose unit is at the origin (-1 when none is out)."""
        return self.n_active - 1


def unit_of(desc: RobotDescription) -> UnitGeometry:
    units = {s.unit for s in desc.sections}
    if len(units) != 1:
        raise DataError("multi-section planning needs one unit geometry for every section")
    return units.pop()


def sections_insertion_steps(path: ReferencePath, desc: RobotDescription, *,
                             step_mm: float | None = None) -> tuple[SectionsStep, ...]:
    """Every insertion step of ``desc`` along ``path`` (default quarter-unit steps [mm]).

    Raises :class:`DataError` when the path is shorter than the robot or ``step_mm`` is not in
    (0, robot length].
    """
    unit = unit_of(desc)
    n = sum(desc.units_per_section)
    robot_mm = n * unit.height_mm
    step_mm = unit.height_mm / STEPS_PER_UNIT if step_mm is None else float(step_mm)
    if not (math.isfinite(step_mm) and 0 < step_mm <= robot_mm):
        raise DataError(f"step_mm must be in (0, {robot_mm:g}] mm (the robot length), got {step_mm!r}")
    if path.length_mm < robot_mm - POSITION_TOL_MM:
        raise DataError(f"the reference path is {path.length_mm:.4g} mm long; inserting the "
                        f"{n}-unit robot ({desc.n_sections} sections) needs at least {robot_mm:g} mm")
    section_of = np.repeat(np.arange(desc.n_sections), desc.units_per_section)
    out = []
    for k in range(1, int(math.floor(robot_mm / step_mm + 1e-9)) + 1):
        depth = k * step_mm
        s = sample_s_mm_from_depth(depth, n, unit=unit)
        counts = s > POSITION_TOL_MM
        ref = path.xy_from_s(np.minimum(s[counts], path.length_mm))
        n_out = n_outside_from_depth(depth, n, unit=unit)
        outside = np.arange(n) < n_out
        for arr in (s, counts, ref, outside):
            arr.setflags(write=False)
        n_active = int(section_of[n_out - 1]) + 1 if n_out else 0
        out.append(SectionsStep(InsertionStep(k, depth, n_out, s, counts, ref), n_active, outside))
    return tuple(out)


def theta_from_tensions(smap: object, step: SectionsStep, tl_g: np.ndarray,
                        ts_g: np.ndarray) -> np.ndarray:
    """Every unit's angle ``(..., J)`` [deg] at tensions ``(..., S)`` [gf] at ``step``.

    ``smap`` is a :class:`bendmap.statics.sections.SectionsMap`. Joints inside the channel are
    0; NaN where the map has no answer (outside its calibrated T_l levels).
    """
    theta = smap.forward(tl_g, ts_g, errors="nan").theta_deg  # type: ignore[attr-defined]
    return np.where(step.outside, theta, 0.0)


def rss_from_tensions(smap: object, step: SectionsStep, tl_g: np.ndarray, ts_g: np.ndarray,
                      unit: UnitGeometry) -> np.ndarray:
    """``rss_mm`` ``(...)`` of tensions ``(..., S)`` [gf] at ``step``; inf where the map has no
    answer for an outside joint."""
    theta = theta_from_tensions(smap, step, tl_g, ts_g)[..., :step.n_outside]
    bad = ~np.isfinite(theta).all(axis=-1)
    rss = rss_from_outside_theta(np.nan_to_num(theta), step.insertion, unit=unit)
    return np.where(bad, np.inf, rss)


def sections_plan_step(smap: object, step: SectionsStep, tl_g: np.ndarray, ts_g: np.ndarray,
                       unit: UnitGeometry, theta_deg: np.ndarray | None = None) -> SectionsPlanStep:
    """The plan row of one step at tensions ``(S,)`` [gf] (angles from the map, unless the
    map's ``theta_deg`` ``(J,)`` at these tensions is given)."""
    if theta_deg is None:
        theta_deg = smap.forward(tl_g, ts_g, errors="nan").theta_deg  # type: ignore[attr-defined]
    theta = np.nan_to_num(np.where(step.outside, theta_deg, 0.0))
    sc = scores_from_theta(theta, step.insertion, unit=unit).as_dict()
    return SectionsPlanStep(step=step.step, depth_mm=step.insertion.depth_mm,
                            n_outside=step.n_outside, n_active=step.n_active,
                            theta_deg=tuple(theta.tolist()),
                            tl_g=tuple(float(v) for v in tl_g), ts_g=tuple(float(v) for v in ts_g),
                            rss_mm=sc["rss_mm"], mean_mm=sc["mean_mm"], max_mm=sc["max_mm"],
                            mean_pct=sc["mean_pct"], max_pct=sc["max_pct"])


def sections_plan_steps(smap: object, steps: tuple[SectionsStep, ...], tl_g: np.ndarray,
                        ts_g: np.ndarray, unit: UnitGeometry) -> tuple[SectionsPlanStep, ...]:
    """The plan rows of every step at tensions ``(K, S)`` [gf], with one forward call."""
    theta = smap.forward(tl_g, ts_g, errors="nan").theta_deg  # type: ignore[attr-defined]
    return tuple(sections_plan_step(smap, st, a, b, unit, th)
                 for st, a, b, th in zip(steps, tl_g, ts_g, theta, strict=True))
