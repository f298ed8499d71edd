"""Path planning: reference paths, insertion, scoring, Algorithm 1 and better planners.

See ``docs/planning.md`` and the Table 7 convention in ``docs/conventions.md``.
"""

from bendmap.planning.actuator import actuator_planner
from bendmap.planning.algorithm1 import algorithm1, algorithm1_loop, theta_nominal_deg_from_path
from bendmap.planning.bound import free_joint_bound
from bendmap.planning.evaluate import ConfigTable, plan_from_columns, read_config_csv
from bendmap.planning.insertion import (
    InsertionStep,
    columns_from_theta,
    insertion_steps,
    theta_columns,
    theta_from_columns,
)
from bendmap.planning.paths import (
    ArcsPath,
    PolylinePath,
    ReferencePath,
    SplinePath,
    arc_path,
    polyline_path,
    read_path_csv,
    s_curve_path,
    spline_path,
)
from bendmap.planning.registry import PLANNERS, Planner, get_planner, planner_names
from bendmap.planning.result import Plan, PlanStep, Reached
from bendmap.planning.scoring import Scores, scores_from_theta
from bendmap.planning.smooth import smooth_planner
from bendmap.planning.statics_api import StaticsLike
from bendmap.planning.verify import APPROACHES, verify_plan

__all__ = [
    "APPROACHES", "PLANNERS", "ArcsPath", "ConfigTable", "InsertionStep", "Plan", "PlanStep",
    "Planner", "PolylinePath", "Reached", "ReferencePath", "Scores", "SplinePath", "StaticsLike",
    "actuator_planner", "algorithm1", "algorithm1_loop", "arc_path", "columns_from_theta",
    "free_joint_bound", "get_planner", "insertion_steps", "plan_from_columns", "planner_names",
    "polyline_path", "read_config_csv", "read_path_csv", "s_curve_path", "scores_from_theta",
    "smooth_planner", "spline_path", "theta_columns", "theta_from_columns",
    "theta_nominal_deg_from_path", "verify_plan",
]
