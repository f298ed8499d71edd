"""bendmap: inverse statics, digital twin and path planning for tendon-driven discrete continuum
robots (TDCRs) with ball-socket joints and Nitinol rods, after Kim & Wi, Robotics 2025, 14(7), 91.

The public names below are imported lazily (PEP 562), so ``import bendmap`` stays light and
pulls in neither matplotlib nor hardware drivers until they are used. Conventions (units, unit
names, directions, signs, frames) are in ``docs/conventions.md``.
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

#: public name -> module that defines it
_EXPORTS: dict[str, str] = {}


def _export(module: str, *names: str) -> None:
    for name in names:
        _EXPORTS[name] = module


_export("bendmap.errors", "BendmapError", "DataError", "DeviceError", "InfeasibleError",
        "MissingDependencyError")
_export("bendmap.naming", "DIRECTIONS", "unit_names")
_export("bendmap.sweeps.table", "Sweeps", "SweepKey", "concat_sweeps")
_export("bendmap.sweeps.columns", "sweeps_from_columns")
_export("bendmap.sweeps.io", "read_sweeps", "write_sweeps")
_export("bendmap.geometry", "UnitGeometry", "PAPER_UNIT")
_export("bendmap.sweeps.onset", "Onset", "OnsetSettings", "onset_from_sweep", "onset_table")
_export("bendmap.statics.fit_settings", "FitSettings")
_export("bendmap.statics.fitting", "fit_curve")
_export("bendmap.statics.curve", "CurveFit", "ts_from_curve")
_export("bendmap.statics.map", "StaticsMap", "UnitMap", "map_from_sweeps")
_export("bendmap.statics.modes", "Solution", "solve")
_export("bendmap.statics.io", "save_map", "load_map")
_export("bendmap.reference", "reference_sweeps", "reference_map")
_export("bendmap.robot", "Robot")
_export("bendmap.twin.params", "TwinParams", "shipped_twin_params", "load_twin_params")
_export("bendmap.twin.robot", "TwinRobot")
_export("bendmap.twin.generate", "sweeps_from_twin")
_export("bendmap.hysteresis.branchmap", "HysteresisMap", "hysteresis_map_from_sweeps")
_export("bendmap.hysteresis.commander", "Commander", "UnreachableError")
_export("bendmap.validation.settings", "ValidationSettings")
_export("bendmap.validation.result", "ValidationResult")
_export("bendmap.validation.protocol", "run_validation")
_export("bendmap.planning", "arc_path", "s_curve_path", "polyline_path", "spline_path",
        "read_path_csv", "algorithm1", "actuator_planner", "smooth_planner", "free_joint_bound",
        "get_planner", "planner_names", "verify_plan", "Plan", "PlanStep")
_export("bendmap.demo", "run_demo")

__all__ = ["__version__", *_EXPORTS]


def __getattr__(name: str) -> Any:
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'bendmap' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
