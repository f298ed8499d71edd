"""The planner registry: name -> planner, for ``bendmap plan --planner NAME``.

A planner is a callable ``planner(path, statics, *, n_units, step_mm, unit) -> Plan``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from bendmap.errors import DataError
from bendmap.geometry import UnitGeometry
from bendmap.planning.actuator import actuator_planner
from bendmap.planning.algorithm1 import algorithm1
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan
from bendmap.planning.smooth import smooth_planner
from bendmap.planning.statics_api import StaticsLike

__all__ = ["Planner", "PLANNERS", "planner_names", "get_planner", "SMOOTH_MAX_DTL_G",
           "SMOOTH_MAX_DTS_G"]

#: Tension-change bounds of the ``actuator-smooth`` planner, per step [gf].
SMOOTH_MAX_DTL_G = 100.0
SMOOTH_MAX_DTS_G = 600.0

PlannerFunc = Callable[..., Plan]


@dataclass(frozen=True)
class Planner:
    """A registered planner: its name, one-line description and function."""

    name: str
    description: str
    func: PlannerFunc

    def __call__(self, path: ReferencePath, statics: StaticsLike, *, n_units: int = 3,
                 step_mm: float | None = None, unit: UnitGeometry | None = None) -> Plan:
        kwargs: dict[str, object] = {"n_units": n_units, "step_mm": step_mm}
        if unit is not None:
            kwargs["unit"] = unit
        return self.func(path, statics, **kwargs)


PLANNERS: dict[str, Planner] = {p.name: p for p in (
    Planner("algorithm1", "the paper's Algorithm 1: grid over (theta_proximal, T_l), 17 x 17",
            algorithm1),
    Planner("actuator", "search (T_l, T_s) over every control mode, refine with Nelder-Mead; "
            "executed releasing T_s before unloading moves",
            actuator_planner),
    Planner("actuator-smooth", f"best whole schedule with |dT_l| <= {SMOOTH_MAX_DTL_G:g} g and "
            f"|dT_s| <= {SMOOTH_MAX_DTS_G:g} g per step (dynamic programming)",
            partial(smooth_planner, max_dtl_g=SMOOTH_MAX_DTL_G, max_dts_g=SMOOTH_MAX_DTS_G)),
    Planner("monotone", "best whole schedule with one T_l and T_s never decreasing: stays on "
            "the bending branch (hysteresis-safe)",
            partial(smooth_planner, monotone=True, max_dts_g=None, name="monotone")),
    Planner("actuator-greedy-smooth", "actuator, step by step, inside the same tension-change "
            "bounds", partial(actuator_planner, max_dtl_g=SMOOTH_MAX_DTL_G,
                              max_dts_g=SMOOTH_MAX_DTS_G, name="actuator-greedy-smooth")),
)}


def planner_names() -> tuple[str, ...]:
    """Registered planner names, in registration order."""
    return tuple(PLANNERS)


def get_planner(name: str) -> Planner:
    """The planner registered as ``name``; DataError listing the valid names otherwise."""
    try:
        return PLANNERS[name]
    except KeyError:
        raise DataError(f"unknown planner {name!r}; valid: {', '.join(PLANNERS)}") from None
