"""The planning part of ``bendmap demo``: both planners on the paper's arc, as Table 7."""

from __future__ import annotations

from bendmap.planning.bound import free_joint_bound
from bendmap.planning.paths import arc_path
from bendmap.planning.registry import get_planner
from bendmap.planning.statics_api import StaticsLike

__all__ = ["planning_demo_text"]


def planning_demo_text(statics: StaticsLike, *, planners: tuple[str, ...] = ("algorithm1", "actuator"),
                       verify: bool = True) -> str:
    """Plan the R = 40 mm, 82.3 deg arc with each planner and return the Table 7 analogues.

    With ``verify`` (and the digital twin available) each plan is also run on a fresh twin
    and the reached angles are scored. Ends with the paper's figure and the free-joint bound.
    """
    arc = arc_path(40.0, 82.3)
    robot = None
    if verify:
        try:
            from bendmap.twin.robot import TwinRobot as robot
        except ImportError:
            robot = None
    parts = []
    for name in planners:
        plan = get_planner(name)(arc, statics)
        if robot is not None:
            from bendmap.planning.verify import verify_plan

            plan = verify_plan(plan, arc, robot)
        parts.append(f"Path plan, R = 40 mm arc, planner {name} (Table 7 analogue; rss_mm is the "
                     f"paper's figure)\n{plan.format_table()}")
    bound = free_joint_bound(arc).summary(4)
    parts.append(f"paper (Table 7): mean 6.29 mm over steps 4-12; free-joint bound (any outside "
                 f"angles 0..19.1 deg): mean {bound['rss_mean_mm']:.2f} mm")
    return "\n\n".join(parts)
