"""What closed-loop control did for one target (``docs/control.md``).

:class:`TargetResult` holds the angles measured at the end, the commands used and, when the
target was not reached, why (:data:`REASONS`). The settings that decide it are in
:mod:`bendmap.control.settings`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType

from bendmap.errors import DataError

__all__ = ["TargetResult", "REASONS"]

#: Why a target ends: reached, or the reason it was not.
REASONS: tuple[str, ...] = (
    "reached",        # |error| <= the dead band
    "budget",         # max_commands spent, error still above the dead band
    "noise_floor",    # the remaining error cannot be told from sensor noise
    "step_floor",     # the target lies inside a stick-slip step: a correction would land
                      # farther away than the present angle
    "tension_limit",  # the correction needs T_s beyond ts_max_g or past the stop
    "release_limit",  # the correction needs T_s below T_l (the relaxed state)
    "above_max",      # target beyond the calibrated maximum (the stop)
    "below_onset",    # target below every angle the unit can hold at this T_l
    "tl_range",       # T_l outside the calibrated levels
    "infeasible",     # any other reason the map gives
)


@dataclass(frozen=True)
class TargetResult:
    """What closed-loop control did for one target of one unit.

    Attributes
    ----------
    unit : str
        The driving unit (its angle is controlled; the others are reported).
    theta_target_deg, tl_g : float
        The target [deg] and T_l [gf].
    ts_g : float
        T_s applied at the end [gf] (NaN when nothing was commanded).
    theta_deg : mapping
        Every unit's measured angle at the end [deg] (empty when nothing was commanded).
    commands : int
        T_s set-points sent (the feed-forward's steps included).
    reason : str
        ``"reached"`` or why not (:data:`REASONS`).
    message : str
        One line for a person.
    history : tuple of (float, float)
        ``(ts_g, theta_deg of the driving unit)`` after each measured command.
    """

    unit: str
    theta_target_deg: float
    tl_g: float
    ts_g: float
    theta_deg: Mapping[str, float]
    commands: int
    reason: str
    message: str = ""
    history: tuple[tuple[float, float], ...] = ()
    branch: str = ""
    meta: Mapping[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.reason not in REASONS:
            raise DataError(f"TargetResult.reason {self.reason!r}; valid: {', '.join(REASONS)}")
        object.__setattr__(self, "theta_deg", MappingProxyType(dict(self.theta_deg)))

    @property
    def reached(self) -> bool:
        """True when the target was reached within the dead band."""
        return self.reason == "reached"

    @property
    def error_deg(self) -> float:
        """measured - target of the driving unit [deg] (NaN when nothing was measured)."""
        if self.unit not in self.theta_deg:
            return math.nan
        return float(self.theta_deg[self.unit]) - self.theta_target_deg
