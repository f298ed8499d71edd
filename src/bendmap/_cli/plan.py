"""``bendmap plan``: path planning along a reference path, and scoring a given plan.

Forms (the positional operands come together, before or after the options)::

    bendmap plan [MAP.json] (--arc-radius MM [--arc-angle DEG] | --path PATH.csv) [options]
    bendmap plan evaluate CONFIG.csv (--arc-radius MM [--arc-angle DEG] | --path PATH.csv)
    bendmap plan --list-planners

The one-section plan's verification on the twin and its output are in
:mod:`bendmap._cli._plan_output`; the multi-section form in :mod:`bendmap._cli._plan_sections`.
"""

from __future__ import annotations

import argparse
from typing import Any

from bendmap._cli._common import OneLineParser, add_out, add_units, statics_map_from_arg
from bendmap._cli._plan_output import emit, verified
from bendmap.errors import DataError

USAGE = """bendmap plan [MAP.json] (--arc-radius MM [--arc-angle DEG] | --path PATH.csv) [options]
       bendmap plan evaluate CONFIG.csv (--arc-radius MM [--arc-angle DEG] | --path PATH.csv) [options]
       bendmap plan --list-planners
       bendmap plan --sections S (--arc-radius MM [--arc-angle DEG] | --path PATH.csv) [options]"""

EVALUATE_USAGE = ("bendmap plan evaluate CONFIG.csv (--arc-radius MM [--arc-angle DEG] | --path "
                  "PATH.csv) [options]")

#: How the twin approaches each step's tensions (bendmap.planning.verify.APPROACHES, and
#: for ``--sections`` also bendmap.planning.sections_verify's ``relax-insert``).
APPROACHES = ("direct", "relax", "auto", "relax-insert")

#: Planner names of bendmap.planning.registry (one section) and of
#: bendmap.planning.sections_registry (``--sections``), kept here so that building the parser
#: does not import planning (a test checks they equal the registries).
PLANNER_NAMES = ("algorithm1", "actuator", "actuator-smooth", "monotone",
                 "actuator-greedy-smooth")
SECTIONS_PLANNER_NAMES = ("sections-algorithm1", "sections-warm", "sections-warm-smooth",
                          "sections-ftl", "sections-ftl-smooth", "sections-history", "straight")

#: The paper's reference arc angle [deg] (Figure 11), the default of --arc-angle.
PAPER_ARC_ANGLE_DEG = 82.3


class _PlanParser(OneLineParser):
    """``plan``'s parser: ``evaluate`` among its operands hands the rest to the ``plan
    evaluate`` parser (its own options and ``--help``); otherwise the planning parser runs."""

    evaluate: argparse.ArgumentParser

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        argv = list(args or ())
        for i, tok in enumerate(argv):
            if tok == "--":
                break
            if tok == "evaluate" and not self._takes_value(argv[i - 1] if i else ""):
                ns, rest = self.evaluate.parse_known_args(argv[:i] + argv[i + 1:], namespace)
                ns.evaluate = True
                return ns, rest
        return super().parse_known_args(argv, namespace)

    def _takes_value(self, token: str) -> bool:
        action = self._option_string_actions.get(token)
        return action is not None and action.nargs != 0


def _add_path_args(p: argparse.ArgumentParser) -> None:
    src = p.add_argument_group("reference path (one of)")
    src.add_argument("--arc-radius", type=float, metavar="MM", help="arc radius [mm]")
    src.add_argument("--arc-angle", type=float, metavar="DEG", default=PAPER_ARC_ANGLE_DEG,
                     help=f"arc angle [deg] (default {PAPER_ARC_ANGLE_DEG})")
    src.add_argument("--path", metavar="PATH.csv",
                     help="points x_mm, y_mm [mm] from the insertion point")
    src.add_argument("--path-kind", choices=("polyline", "spline"), default="polyline",
                     help="how to join the points of --path (default polyline)")
    add_units(p, "robot size, number of units (default 3, the robot of Table 7)", default=3)
    p.add_argument("--step-mm", type=float, default=None, metavar="MM",
                   help="insertion increment [mm] (default a quarter unit height, 4.375)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    add_out(p, "PLAN.csv", "write the plan as CSV")
    p.add_argument("--figure", metavar="FIG.png",
                   help="draw the insertion steps, four per panel (Figure 11); with --sections "
                   "every fourth step and the tensions per section")


def register(subparsers: Any) -> None:
    """Add the ``plan`` parser (and ``plan evaluate``)."""
    old, subparsers._parser_class = subparsers._parser_class, _PlanParser
    try:
        p = subparsers.add_parser(
            "plan", usage=USAGE, help="plan tensions along a reference path (Algorithm 1 and "
            "others)", description="Plan (T_l, T_s) per insertion step along a reference path, "
            "or score a given plan (`plan evaluate CONFIG.csv`, see `bendmap plan evaluate "
            "--help`). Without MAP.json the map of the embedded reference data is used.")
    finally:
        subparsers._parser_class = old
    p.add_argument("operands", nargs="*", metavar="MAP.json",
                   help="a statics map (default: the map of the embedded reference data)")
    _add_path_args(p)
    p.add_argument("--planner", default=None, metavar="NAME",
                   choices=PLANNER_NAMES + SECTIONS_PLANNER_NAMES,
                   help=f"planner: {', '.join(PLANNER_NAMES)} (default algorithm1); with "
                   f"--sections: {', '.join(SECTIONS_PLANNER_NAMES)} (default sections-history, "
                   "sections-ftl with a MAP.json); "
                   "see --list-planners")
    p.add_argument("--list-planners", action="store_true", help="print the planner names and exit")
    p.add_argument("--sections", type=int, default=None, metavar="S",
                   help="plan for the default multi-section robot of S sections of 3 units "
                   "(map fitted from twin sweeps, cached; see --list-planners)")
    p.add_argument("--no-twin", action="store_true",
                   help="do not verify the plan on the digital twin (no `reached` scores)")
    p.add_argument("--approach", choices=APPROACHES, default=None,
                   help="on the twin: go from step to step directly, release T_s to T_l before "
                   "each step, or only before moves that unload the bend; with --sections also "
                   "relax-insert: every section relaxed before the robot advances (default: the "
                   "planner's own: direct for algorithm1, auto for actuator)")
    p.add_argument("--calibration-wrap", choices=("on", "off"), default=None,
                   help="with --sections: take every joint's load at its section's calibration "
                   "wrap in the composed map (default: on for the map fitted from twin sweeps, "
                   "the MAP.json's own setting otherwise)")
    p.add_argument("--execute", choices=("open-loop", "closed-loop"), default="open-loop",
                   help="how the twin executes the plan for the `reached` scores: the planned "
                   "tensions as they are, or closed on the measured angles "
                   "(bendmap.control; default open-loop)")
    p.set_defaults(func=run, evaluate=False)
    e = OneLineParser(
        prog="bendmap plan evaluate", usage=EVALUATE_USAGE,
        description="Score a given configuration (columns step, theta_<unit>_deg [deg]) "
        "against a reference path: the position differences per insertion step, as Table 7.")
    e.add_argument("configs", nargs="*", metavar="CONFIG.csv",
                   help="the configuration file (columns step, theta_<unit>_deg)")
    _add_path_args(e)
    e.add_argument("--planner", help=argparse.SUPPRESS)  # refused with a message
    e.set_defaults(func=run, sections=None, list_planners=False, no_twin=True, approach=None,
                   execute="open-loop", calibration_wrap=None)
    p.evaluate = e


def _reference_path(args: argparse.Namespace) -> Any:
    from bendmap.planning.paths import arc_path, read_path_csv

    if (args.arc_radius is None) == (args.path is None):
        raise DataError("give exactly one reference path: --arc-radius MM [--arc-angle DEG] or "
                        "--path PATH.csv")
    if args.path is not None:
        path: Any = read_path_csv(args.path, kind=args.path_kind)
        what = f"{args.path}: the path"
    else:
        path = arc_path(args.arc_radius, args.arc_angle)
        what = f"--arc-radius {args.arc_radius:g} --arc-angle {args.arc_angle:g}: the arc"
    if args.sections is None:
        _check_long_enough(path.length_mm, what, args)
    return path


def _check_long_enough(length_mm: float, what: str, args: argparse.Namespace) -> None:
    """The path must be as long as the robot: every unit is inserted along it."""
    import math

    from bendmap.geometry import PAPER_UNIT, POSITION_TOL_MM

    n = args.units
    if not 1 <= n:
        return  # check_n_units reports it where the size is used
    robot_mm = n * PAPER_UNIT.height_mm
    if length_mm >= robot_mm - POSITION_TOL_MM:
        return
    hint = ""
    if args.path is None:
        radius = robot_mm / math.radians(args.arc_angle) if args.arc_angle > 0 else math.inf
        hint = (f"; give a longer arc (radius x angle), e.g. --arc-radius {math.ceil(radius):g} "
                f"at {args.arc_angle:g} deg")
    raise DataError(f"{what} is {length_mm:.4g} mm long, shorter than the {n}-unit robot "
                    f"({n} x {PAPER_UNIT.height_mm:g} = {robot_mm:g} mm) that is inserted along "
                    f"it{hint}")


def _check_map_sizes(statics: Any, map_name: str, n_units: int) -> None:
    """Insertion needs a map for every number of units outside the channel: 1..n."""
    sizes = getattr(statics, "sizes", None)
    if sizes is None:
        return
    have = set(sizes())
    missing = [k for k in range(1, n_units + 1) if k not in have]
    if missing:
        raise DataError(
            f"{map_name}: a map of {', '.join(f'{k}-unit' for k in sorted(have)) or 'no'} "
            f"robots; planning for --units {n_units} needs a map for every number of units "
            f"outside the channel during insertion (1..{n_units}); missing: "
            f"{', '.join(map(str, missing))} (fit it from sweeps of robots of 1..{n_units} "
            "units)")


def run(args: argparse.Namespace) -> int:
    """Run ``bendmap plan`` or ``bendmap plan evaluate``."""
    from bendmap.planning.registry import get_planner, planner_names

    if args.approach == "relax-insert" and args.sections is None:
        raise DataError("--approach relax-insert relaxes the sections of a multi-section robot "
                        "before it advances: give --sections S, or one of direct, relax, auto")
    if getattr(args, "calibration_wrap", None) is not None and args.sections is None:
        raise DataError("--calibration-wrap sets the composed map of a multi-section robot: "
                        "give --sections S")
    if args.evaluate:
        return _evaluate(args)
    ops = list(args.operands)
    if args.sections is not None:
        from bendmap._cli._plan_sections import run_sections

        return run_sections(args, ops, None if args.list_planners else _reference_path(args))
    if args.list_planners:
        if ops:
            raise DataError("--list-planners takes no MAP.json or evaluate operands")
        print("\n".join(planner_names()))
        return 0
    if len(ops) > 1:
        raise DataError(f"expected at most one MAP.json (or `evaluate CONFIG.csv`), got "
                        f"{' '.join(ops)}")
    if args.planner in SECTIONS_PLANNER_NAMES:
        raise DataError(f"--planner {args.planner} plans a multi-section robot: give --sections "
                        f"S, or one of {', '.join(PLANNER_NAMES)}")
    planner = get_planner(args.planner or "algorithm1")
    path = _reference_path(args)
    statics = statics_map_from_arg(ops[0] if ops else None, sections_hint="plan it with --sections {n}")
    _check_map_sizes(statics, ops[0] if ops else "the reference map", args.units)
    plan = planner(path, statics, n_units=args.units, step_mm=args.step_mm)
    plan, note = verified(plan, path, args)
    emit(plan, args, path, evaluate=False, note=note)
    return 0


def _evaluate(args: argparse.Namespace) -> int:
    """``bendmap plan evaluate CONFIG.csv``: score a given configuration."""
    if len(args.configs) != 1:
        raise DataError("usage: bendmap plan evaluate CONFIG.csv (--arc-radius MM | --path "
                        "PATH.csv); give exactly one CONFIG.csv")
    if args.planner is not None:
        raise DataError("plan evaluate scores a given configuration; --planner does not apply")
    from bendmap.geometry import PAPER_UNIT
    from bendmap.planning.evaluate import plan_from_columns, read_config_csv

    path = _reference_path(args)
    config = read_config_csv(args.configs[0], n_units=args.units)
    step_mm = PAPER_UNIT.height_mm / 4 if args.step_mm is None else args.step_mm
    emit(plan_from_columns(config, path, n_units=args.units, step_mm=step_mm), args, path,
         evaluate=True)
    return 0
