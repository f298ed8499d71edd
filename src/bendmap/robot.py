"""The robot interface (anything that takes tendon tensions and reports unit angles) and the
description of a multi-section robot (sections, units, tendon routing).

The digital twin (:mod:`bendmap.twin`) and a real bench (:mod:`bendmap.hardware`) both provide
it, so that validation, plan verification and acquisition run the same code on either.
Conventions (names, units, directions): ``docs/conventions.md``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.naming import MAX_SECTIONS, check_n_sections, check_n_units, section_unit_names

__all__ = ["Robot", "MultiSectionRobot", "Section", "RobotDescription", "HOLE_PITCH_MM",
           "HOLE_INSET_MM", "MAX_DEFAULT_LEVEL_G", "default_hole_radius_mm",
           "default_tl_levels_g", "default_robot"]


@runtime_checkable
class Robot(Protocol):
    """A tendon-driven robot of ``n_units`` serial units, driven quasi-statically.

    Implementations move between tension states slowly (quasi-statically), so the history of
    the applied tensions matters (friction, hysteresis), as it does on the real robot.
    """

    @property
    def n_units(self) -> int:
        """Number of serial units."""
        ...

    @property
    def unit_names(self) -> tuple[str, ...]:
        """Names of the units, distal first (``bendmap.naming.unit_names``)."""
        ...

    def relax(self) -> None:
        """Return to the defined start state: T_s = T_l, every unit straight and relaxed."""
        ...

    def apply(self, tl_g: float, ts_g: float) -> None:
        """Move the tensions from their present values to ``(tl_g, ts_g)`` [gf] slowly."""
        ...

    def measure_theta_deg(self, n_samples: int = 1) -> dict[str, float]:
        """The bending angle of every unit [deg], averaged over ``n_samples`` readings."""
        ...

    @property
    def tensions_g(self) -> tuple[float, float]:
        """The present ``(tl_g, ts_g)`` [gf]."""
        ...


@runtime_checkable
class MultiSectionRobot(Protocol):
    """A robot of several sections, each driven by its own tendon pair (``docs/multisection.md``).

    Tensions travel as sequences of one value per section, distal first.
    """

    @property
    def description(self) -> RobotDescription:
        """The robot's sections, units and tendon routing."""
        ...

    @property
    def unit_names(self) -> tuple[str, ...]:
        """Every unit's name, distal first (``s1.distal`` ..)."""
        ...

    def relax(self) -> None:
        """Every section at ``T_s = T_l`` (its present T_l), every unit straight and relaxed."""
        ...

    def apply(self, tl_g: Sequence[float], ts_g: Sequence[float]) -> None:
        """Move every section's tensions to ``(tl_g[j], ts_g[j])`` [gf] slowly, together."""
        ...

    def measure_theta_deg(self, n_samples: int = 1) -> dict[str, float]:
        """The bending angle of every unit [deg], averaged over ``n_samples`` readings."""
        ...


#: Centre-to-centre pitch of neighbouring tendon holes on the hole circle [mm]: a 1.2 mm hole
#: and a 0.3 mm web (the paper's unit: three 1.2 mm holes in each orientation).
HOLE_PITCH_MM = 1.5
#: Distance of the hole circle inside the unit's rim [mm] (8.5 mm arm of the 20 mm unit).
HOLE_INSET_MM = 1.5
_PAPER_LEVELS_G = (100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0)


def default_hole_radius_mm(index: int, unit: UnitGeometry = PAPER_UNIT) -> float:
    """The in-plane moment arm [mm] of the tendon pair of section ``index`` (0 = distal).

    The holes sit on one circle ``HOLE_INSET_MM`` inside the rim (8.5 mm for the paper's unit),
    at ``HOLE_PITCH_MM`` from each other: the distal section's tendons in the centre hole of
    each side (the paper's 8.5 mm arm), the next sections' alternately in the holes beside it.
    A hole ``q`` pitches off the bending plane has the arm ``R cos(q p / R)``: 8.5, 8.37, 8.37,
    7.98, 7.98 .. mm. The paper's unit has three holes per side: it fits three sections as
    built; a fourth needs two more holes per side at the same pitch.
    """
    r = unit.diameter_mm / 2 - HOLE_INSET_MM
    q = (int(index) + 1) // 2
    return float(r * math.cos(q * HOLE_PITCH_MM / r))


#: Highest default calibration level of a section [gf] (:func:`default_tl_levels_g`).
MAX_DEFAULT_LEVEL_G = 5000.0


def default_tl_levels_g(index: int) -> tuple[float, ...]:
    """Calibration T_l levels [gf] of section ``index`` (0 = distal).

    The paper's seven levels; a proximal section also carries the normal force of every tendon
    passing through it, so its levels go on to ``1000 (index + 1)`` g (1250, 1500, then every
    500 g) to keep the composed map inside its calibrated domain, up to
    :data:`MAX_DEFAULT_LEVEL_G` (a section at a higher level does not bend within the sweeps'
    T_s range: the eighth section of a 24-unit robot at 7 kg never does).
    """
    top = min(1000.0 * (int(index) + 1), MAX_DEFAULT_LEVEL_G)
    extra = [1250.0, *np.arange(1500.0, top + 1, 500.0)]
    return _PAPER_LEVELS_G + tuple(float(v) for v in extra if v <= top)


@dataclass(frozen=True)
class Section:
    """One section: ``n_units`` serial units driven by one antagonistic tendon pair.

    Attributes
    ----------
    n_units : int
        Units of the section (1 .. 12; the paper's section has 3).
    unit : UnitGeometry
        Geometry of the section's units.
    hole_radius_mm : float
        In-plane moment arm of the section's tendon pair about every joint it passes [mm],
        in (0, diameter / 2).
    tl_levels_g : tuple of float
        T_l levels of the section's calibration sweeps [gf], ascending, at least two.
    """

    n_units: int = 3
    unit: UnitGeometry = PAPER_UNIT
    hole_radius_mm: float = 8.5
    tl_levels_g: tuple[float, ...] = _PAPER_LEVELS_G

    def __post_init__(self) -> None:
        check_n_units(self.n_units)
        r, half = self.hole_radius_mm, self.unit.diameter_mm / 2
        if isinstance(r, bool) or not isinstance(r, (int, float)) or not 0 < r < half:
            raise DataError(f"hole_radius_mm = {r!r} is outside (0, {half:g}) mm")
        try:
            lv = tuple(float(v) for v in self.tl_levels_g)
        except (TypeError, ValueError):
            lv = ()
        if len(lv) < 2 or any(not 0 < v <= 20000 for v in lv) or list(lv) != sorted(set(lv)):
            raise DataError(f"tl_levels_g = {list(self.tl_levels_g)!r} must be at least two "
                            "distinct ascending tensions in (0, 20000] g")
        object.__setattr__(self, "hole_radius_mm", float(r))
        object.__setattr__(self, "tl_levels_g", lv)


@dataclass(frozen=True)
class RobotDescription:
    """A multi-section robot: sections listed distal first (``docs/multisection.md``).

    The tendons of section ``j`` are anchored in its distal unit and run through every unit of
    sections ``j .. S-1`` to the actuators at the base.
    """

    sections: tuple[Section, ...]
    name: str = "robot"

    def __post_init__(self) -> None:
        object.__setattr__(self, "sections", tuple(self.sections))
        if not self.sections:
            raise DataError(f"a robot needs 1..{MAX_SECTIONS} sections, got 0")
        check_n_sections(len(self.sections))
        if not all(isinstance(s, Section) for s in self.sections):
            raise DataError("RobotDescription.sections must be Section objects")

    @property
    def n_sections(self) -> int:
        return len(self.sections)

    @property
    def units_per_section(self) -> tuple[int, ...]:
        return tuple(s.n_units for s in self.sections)

    @property
    def hole_radius_mm(self) -> tuple[float, ...]:
        return tuple(s.hole_radius_mm for s in self.sections)

    @property
    def unit_names(self) -> tuple[str, ...]:
        """Every unit's name, distal first (:func:`bendmap.naming.section_unit_names`)."""
        return section_unit_names(self.units_per_section)


def default_robot(n_sections: int = 4, units_per_section: int = 3,
                  unit: UnitGeometry = PAPER_UNIT) -> RobotDescription:
    """``n_sections`` sections of ``units_per_section`` units (default: the 12-unit robot)."""
    n = check_n_sections(n_sections)
    return RobotDescription(tuple(
        Section(check_n_units(units_per_section), unit, default_hole_radius_mm(j, unit),
                default_tl_levels_g(j)) for j in range(n)), name=f"{n}x{units_per_section}")
