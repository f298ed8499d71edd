"""Drive a robot through a sequence of targets with the direction-aware commander.

    python examples/commander.py

The commander knows both branches of every unit (bending and releasing, the hysteresis
loop): to reach a smaller angle it releases, to reach a larger one it bends, and where the
present state cannot reach the target directly it plans a detour (relax first, or bend past
the target and release). Here the robot is the digital twin (two units); a bench robot
(``bendmap.hardware``) takes the same ``apply`` / ``measure_theta_deg`` calls.
"""

from __future__ import annotations

from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.commander import Commander
from bendmap.reference import reference_sweeps
from bendmap.twin.robot import TwinRobot

#: The distal unit's angle, up, down, up. On the shipped twin (kinetic ratio 0.81) a release
#: from 14 deg holds the joint higher than the reference map's releasing branch says: 10 deg
#: lands at 11.4 and 11 at 13.1, so the way down goes to 9 deg (lands at 9.4).
TARGETS_DEG = (8.0, 14.0, 9.0, 12.0)


def main() -> list[tuple[float, float]]:
    hmap = hysteresis_map_from_sweeps(reference_sweeps())
    robot = TwinRobot(2)
    tl_g = 400.0
    cmdr = Commander(hmap, n_units=2)
    robot.relax()
    robot.apply(tl_g, tl_g)
    cmdr.reset(tl_g)
    out = []
    for theta_deg in TARGETS_DEG:
        c = cmdr.command("distal", theta_deg, tl_g)
        if c.relax_first:
            robot.relax()
            robot.apply(c.tl_g, c.tl_g)
        for tl, ts in c.steps:  # the tension path of the command: (T_l, T_s) [gf]
            robot.apply(tl, ts)
        measured = robot.measure_theta_deg()
        cmdr.commit(c, measured)
        print(f"target {theta_deg:5.2f} deg: {c.branch:7s} T_s {c.ts_g:7.1f} gf "
              f"({len(c.steps)} step{'s' if len(c.steps) != 1 else ''}) -> measured "
              f"{measured['distal']:5.2f} deg")
        out.append((theta_deg, measured["distal"]))
    return out


if __name__ == "__main__":
    main()
