"""Path planning: reference paths, insertion, scoring, Algorithm 1 and better planners.

See ``docs/planning.md`` and the Table 7 convention in ``docs/conventions.md``.
"""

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
from bendmap.planning.result import Plan, PlanStep, Reached
from bendmap.planning.scoring import Scores, scores_from_theta

__all__ = [
    "ArcsPath", "ConfigTable", "InsertionStep", "Plan", "PlanStep", "PolylinePath", "Reached",
    "ReferencePath", "Scores", "SplinePath", "arc_path", "columns_from_theta", "insertion_steps",
    "plan_from_columns", "polyline_path", "read_config_csv", "read_path_csv", "s_curve_path",
    "scores_from_theta", "spline_path", "theta_columns", "theta_from_columns",
]
