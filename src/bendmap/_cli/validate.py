"""``bendmap validate``: the validation protocol of Section 3.1 against the digital twin or a
bench (``--robot bench --config BENCH.toml [--sim]``), open loop or ``--method closed-loop``."""

from __future__ import annotations

import argparse
from typing import Any

from bendmap._cli._common import add_map, add_out, add_units, floats_from_text
from bendmap._cli._progress import add_progress
from bendmap.errors import DataError

#: Robots ``validate`` runs on (bendmap.validation.runs.robot_for).
ROBOTS = ("twin", "bench")
#: Methods of a multi-section robot (bendmap.validation.sections.SECTION_METHODS).
SECTION_METHODS = ("composed", "isolated")

HELP_GRID = ("target grid as THETAS x T_LS, e.g. 8,12,16x150,400,800 ([deg] x [g]; the paper's "
             "grid is the default)")


def _floats(text: str, what: str) -> tuple[float, ...]:
    try:
        return floats_from_text(text, what)
    except DataError:
        raise DataError(f"--grid: {what} list {text!r} is not a comma-separated list of "
                        "numbers") from None


def grid_from_text(text: str) -> tuple[tuple[float, ...], tuple[float, ...]]:
    """Parse ``"8,12,16x150,400,800"`` into ``(theta_deg, tl_g)``."""
    parts = text.lower().split("x")
    if len(parts) != 2:
        raise DataError(f"--grid must look like THETAS x T_LS, e.g. 8,12,16x150,400,800; "
                        f"got {text!r}")
    return _floats(parts[0], "theta"), _floats(parts[1], "T_l")


def register(subparsers: Any) -> None:
    """Add the ``validate`` subcommand."""
    from bendmap.hysteresis.methods import METHODS
    from bendmap.validation.settings import APPROACHES

    p = subparsers.add_parser(
        "validate", help="run the validation protocol (Tables 4-6) on the digital twin or a "
        "bench",
        description="Bring the robot to the relaxed start state, apply T_l, command T_s for "
        "each target (theta, T_l) with the chosen method, measure theta and tabulate the "
        "errors, as in Section 3.1 of the paper. MAP.json: a statics map (bendmap fit; the "
        "paper method, and the bendmap method, which builds its releasing branches from "
        "--sweeps: give the sweeps the map was fitted from, or the embedded reference sweeps "
        "are used) or a hysteresis map (bendmap method); without it both are built from "
        "--sweeps or the embedded reference sweeps. --sections/--robot-file: the multi-section "
        "validation, which takes --method composed|isolated, --seed, --noise-free, "
        "--window-samples, --section-grid, --json and -o.")
    add_map(p, "statics or hysteresis map (default: both built from the sweeps; with a "
            "statics map the bendmap method still reads --sweeps)")
    p.add_argument("--robot", default="twin", choices=ROBOTS,
                   help="robot to validate against: twin, or bench (with --config; default twin)")
    p.add_argument("--config", metavar="BENCH.toml", help="--robot bench: bench configuration")
    p.add_argument("--sim", action="store_true",
                   help="--robot bench: the simulated bench of --config (hardware/sim devices)")
    p.add_argument("--tolerance-deg", type=float, default=0.1, metavar="DEG",
                   help="closed-loop: a target is reached within this [deg] (default 0.1)")
    p.add_argument("--max-commands", type=int, default=8, metavar="N",
                   help="closed-loop: command budget per target (default 8)")
    add_units(p, "robot size, number of units (one section; required unless --sections)")
    p.add_argument("--sections", type=int, metavar="S",
                   help="multi-section robot of S sections of three units: section-bend "
                   "validation, methods composed|isolated (docs/multisection.md)")
    p.add_argument("--robot-file", metavar="ROBOT.toml",
                   help="multi-section robot description (instead of --sections)")
    p.add_argument("--unit", action="append", metavar="NAME",
                   help="validate only this unit (repeatable; default: every unit)")
    p.add_argument("--grid", metavar="DEG,..xG,..", help=HELP_GRID)
    p.add_argument("--section-grid", metavar="GRID.csv",
                   help="with --sections/--robot-file: the section-bend targets, columns "
                   "target,section,section_bend_deg,tl_g, sections 1..S distal first (default: "
                   "the documented grid, each section's bends scaled by its reach; "
                   "docs/multisection.md)")
    p.add_argument("--approach", default="bend", choices=APPROACHES,
                   help="how targets are approached (default bend)")
    p.add_argument("--method", default=None, choices=METHODS + SECTION_METHODS,
                   help=f"inverse statics: {', '.join(METHODS)} (default bendmap); with "
                   f"--sections: {', '.join(SECTION_METHODS)} (default composed)")
    p.add_argument("--sweeps", metavar="SWEEPS.csv",
                   help="sweeps to build the maps from, and with a statics MAP.json the "
                   "bendmap method's releasing branches (default: the embedded reference)")
    p.add_argument("--no-recentre", action="store_true",
                   help="bendmap method: do not re-centre commands on the offset measured in "
                   "the present trial")
    p.add_argument("--seed", type=int, default=0, metavar="N",
                   help="twin scatter/noise seed (default 0)")
    p.add_argument("--noise-free", action="store_true",
                   help="twin without trial scatter and sensor noise (the model-error floor)")
    p.add_argument("--noise-scale", type=float, default=1.0, metavar="X",
                   help="multiply the twin's default scatter and sensor noise (default 1)")
    p.add_argument("--repetitions", type=int, default=1, metavar="N",
                   help="trials per point (default 1)")
    p.add_argument("--overshoot-deg", type=float, default=3.0, metavar="DEG",
                   help="release approach: bend this far past the target first [deg] (default 3)")
    p.add_argument("--settle-s", type=float, default=0.0, metavar="SEC",
                   help="wait before measuring [s] (default 0)")
    p.add_argument("--settle-samples", type=int, default=5, metavar="N",
                   help="readings discarded before measuring (default 5)")
    p.add_argument("--window-samples", type=int, default=20, metavar="N",
                   help="readings averaged into the measured angle (default 20)")
    p.add_argument("--json", action="store_true", help="machine-readable output")
    add_out(p, "DIR", "write CSV, JSON and Markdown here")
    add_progress(p)
    from bendmap._cli._validate_sections import unused_options

    p.set_defaults(func=run, unused_options=unused_options(p))


def run(args: argparse.Namespace) -> int:
    """Run ``bendmap validate``."""
    from bendmap.hysteresis.methods import check_method
    from bendmap.naming import check_n_units, check_unit
    from bendmap.validation.runs import method_for, robot_for
    from bendmap.validation.settings import ValidationSettings, check_approach

    if args.sections is not None or args.robot_file is not None:
        from bendmap._cli._validate_sections import run_sections

        return run_sections(args)
    if args.units is None:
        raise DataError("validate: give --units N (one section) or --sections S")
    if args.section_grid is not None:
        raise DataError("--section-grid: section-bend targets need --sections S or --robot-file "
                        "ROBOT.toml; a one-section robot takes --grid THETAS x T_LS")
    method_name = check_method("bendmap" if args.method is None else args.method)
    check_approach(args.approach)
    n_units = check_n_units(args.units)
    for unit in args.unit or ():
        check_unit(n_units, unit)
    grid: dict[str, Any] = {}
    if args.grid is not None:
        grid["theta_deg"], grid["tl_g"] = grid_from_text(args.grid)
    settings = ValidationSettings(
        **grid, units=tuple(args.unit) if args.unit else None, repetitions=args.repetitions,
        approach=args.approach, overshoot_deg=args.overshoot_deg, settle_s=args.settle_s,
        settle_samples=args.settle_samples, window_samples=args.window_samples)
    from bendmap.control.settings import ControlSettings

    control = ControlSettings(tolerance_deg=args.tolerance_deg, max_commands=args.max_commands,
                              settle_samples=args.settle_samples,
                              window_samples=args.window_samples)
    method = method_for(method_name, map_path=args.map, sweeps_path=args.sweeps,
                        recentre=not args.no_recentre, control=control)
    robot = robot_for(args.robot, args.units, seed=args.seed, noise_free=args.noise_free,
                      noise_scale=args.noise_scale, config=args.config, sim=args.sim)
    try:
        return _run(args, settings, robot, method, method_name)
    finally:
        close = getattr(robot, "close", None)
        if close is not None:
            close()


def _run(args: argparse.Namespace, settings: Any, robot: Any, method: Any,
         method_name: str) -> int:
    from bendmap._cli._common import print_json
    from bendmap.validation.io import paper_comparison, render_markdown, write_result
    from bendmap.validation.protocol import run_validation

    meta = {"seed": args.seed, "noise_free": bool(args.noise_free),
            "noise_scale": args.noise_scale, "map": args.map, "sweeps": args.sweeps,
            "recentre": method_name != "paper" and not args.no_recentre,
            "config": args.config, "sim": bool(args.sim)}
    if method_name == "closed-loop":
        meta.update(tolerance_deg=args.tolerance_deg, max_commands=args.max_commands)
    result = run_validation(robot, method, settings, robot_name=args.robot, meta=meta)
    if args.out:
        write_result(result, args.out)
    if args.json:
        from bendmap.validation.io import result_to_dict

        doc = result_to_dict(result)
        print_json({"summary": doc["summary"], "unit_summaries": doc["unit_summaries"],
                    "approach_summaries": doc["approach_summaries"],
                    "n_units": result.n_units, "method": result.method,
                    "approach": settings.approach, "meta": doc["meta"], "rows": doc["rows"]})
    else:
        print(render_markdown(result))
        print(paper_comparison([result]))
    return 0
