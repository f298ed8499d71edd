"""``bendmap simulate`` (sweeps from the digital twin) and ``bendmap twin`` (one load case).

    bendmap simulate -o SWEEPS.csv [--units 1,2,3] [--seed S] [--noise default|none]
    bendmap simulate -o SWEEPS.csv --sections S | --robot-file ROBOT.toml [--seed S]
    bendmap twin --units N --tl G --ts G [--history TL:TS,...] [--step-load] [--json]
"""

from __future__ import annotations

import argparse
from typing import Any

from bendmap._cli._common import add_out, add_units, floats_from_text, print_json, sizes_from_text
from bendmap.errors import DataError


def _record_every(text: str) -> float:
    """``--record-every G``: T_s travel between samples, a number in 1..500 g (an argparse
    ``type``; it was checked deep in the twin, as the increment ``step_g``, or not at all)."""
    import math

    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and 1.0 <= v <= 500.0):
        raise argparse.ArgumentTypeError(f"T_s travel between samples must be a number in "
                                         f"1..500 g, got {text!r}")
    return v

def register(subparsers: Any) -> None:
    """Add the ``simulate`` and ``twin`` parsers."""
    s = subparsers.add_parser(
        "simulate", help="simulate the paper's bending-releasing sweeps on the digital twin",
        description="Run the paper's experiment on the digital twin: for every robot size and "
        "T_l level, T_s rises from T_l until every unit is at the stop, then falls back. "
        "Writes a sweep CSV (bendmap.sweeps.table format).")
    add_out(s, "SWEEPS.csv", "the sweep file to write", required=True)
    s.add_argument("--units", default=None, metavar="N,N,..",
                   help="robot sizes, comma separated (default 1,2,3; a multi-section robot "
                   "has its own)")
    s.add_argument("--tl", default=None, metavar="G,G,..",
                   help="T_l levels [g] (default the paper's 100,200,300,500,700,900,1000)")
    s.add_argument("--seed", type=int, default=None, metavar="N",
                   help="random seed (default: the reference dataset's seed)")
    s.add_argument("--noise", default="default", choices=("default", "reassembled", "none"),
                   help="trial scatter and sensor noise; reassembled adds the assembly "
                   "scatter of the validation twins (default: default)")
    s.add_argument("--noise-scale", type=float, default=1.0, metavar="X",
                   help="multiply every noise level (default 1)")
    s.add_argument("--record-every", type=_record_every, default=6.0, metavar="G",
                   help="T_s travel between samples [g], 1..500 (default 6)")
    s.add_argument("--params", metavar="PARAMS.json",
                   help="twin parameters (default: shipped; one section only)")
    s.add_argument("--sections", type=int, default=None, metavar="S",
                   help="a multi-section robot of S sections of three paper units: per-section "
                   "and coupling sweeps (docs/multisection.md)")
    s.add_argument("--robot-file", default=None, metavar="ROBOT.toml",
                   help="a multi-section robot described in TOML (docs/multisection.md)")
    from bendmap._cli._progress import add_progress

    add_progress(s)
    s.set_defaults(func=run_simulate)

    t = subparsers.add_parser(
        "twin", help="angles and friction regimes of the digital twin under one load case",
        description="Load the digital twin from the relaxed state (T_s = T_l, straight): by "
        "default T_s is ramped slowly from T_l to --ts (noise-free). --history gives a "
        "sequence of TL:TS points followed slowly instead; --step-load applies T_s at once "
        "(dynamic, undamped, as the paper's Ansys Motion run).")
    add_units(t, "robot size, number of units", required=True)
    t.add_argument("--tl", type=float, default=None, metavar="G", help="T_l [g]")
    t.add_argument("--ts", type=float, default=None, metavar="G", help="T_s [g]")
    t.add_argument("--history", default=None, metavar="TL:TS,...",
                   help="loading points TL:TS [g] followed in order (then --tl/--ts if given)")
    t.add_argument("--step-load", action="store_true", help="apply T_s as a step load")
    t.add_argument("--params", metavar="PARAMS.json", help="twin parameters (default: shipped)")
    t.add_argument("--json", action="store_true", help="machine-readable output")
    t.set_defaults(func=run_twin)


def _params(path: str | None) -> Any:
    from bendmap.twin.params import load_twin_params, shipped_twin_params

    return shipped_twin_params() if path is None else load_twin_params(path)


def _refuse_for_sections(args: argparse.Namespace) -> None:
    """``--units`` and ``--params`` with --sections/--robot-file, which ignored them."""
    if args.units is not None:
        raise DataError(f"--units {args.units}: a multi-section robot's units are per section: "
                        "--sections S (three paper units each) or units_per_section / units in "
                        "--robot-file; leave --units out")
    if args.params is not None:
        raise DataError(f"--params {args.params}: the multi-section sweeps run the shipped twin "
                        "parameters; leave --params out")


def run_simulate(args: argparse.Namespace) -> int:
    from bendmap.sweeps.io import write_sweeps
    from bendmap.twin.generate import PAPER_TL_LEVELS_G, REFERENCE_SEED, sweeps_from_twin
    from bendmap.twin.noise import noise_from_name

    if args.sections is not None or args.robot_file is not None:
        from bendmap._cli._sections import run_simulate_sections

        _refuse_for_sections(args)
        return run_simulate_sections(args)
    sizes = sizes_from_text("1,2,3" if args.units is None else args.units, "--units")
    levels = PAPER_TL_LEVELS_G if args.tl is None else tuple(floats_from_text(args.tl, "--tl"))
    seed = REFERENCE_SEED if args.seed is None else args.seed
    sw = sweeps_from_twin(_params(args.params), sizes=sizes, tl_levels_g=levels,
                          noise=noise_from_name(args.noise, args.noise_scale), seed=seed,
                          record_every_g=args.record_every)
    write_sweeps(args.out, sw, comments=(
        f"bendmap simulate: sizes {','.join(map(str, sizes))}, seed {seed}, noise {args.noise} "
        f"x{args.noise_scale:g}",))
    print(f"wrote {len(sw)} rows ({len(sw.keys())} curves) to {args.out}")
    return 0


def _history(args: argparse.Namespace) -> list[tuple[float, float]]:
    points: list[tuple[float, float]] = []
    if args.history:
        for item in args.history.split(","):
            parts = item.split(":")
            if len(parts) != 2:
                raise DataError(f"--history: point {item!r} is not TL:TS [g]")
            try:
                points.append((float(parts[0]), float(parts[1])))
            except ValueError:
                raise DataError(f"--history: point {item!r} is not TL:TS [g]") from None
    if args.tl is not None or args.ts is not None:
        if args.tl is None or args.ts is None:
            raise DataError("give both --tl and --ts (or use --history)")
        points.append((args.tl, args.ts))
    if not points:
        raise DataError("give --tl G --ts G, or --history TL:TS,...")
    return points


def run_twin(args: argparse.Namespace) -> int:
    from bendmap.twin.chain import step_load_theta_deg
    from bendmap.twin.model import regimes_from_state
    from bendmap.twin.robot import TwinRobot

    points = _history(args)
    robot = TwinRobot(args.units, _params(args.params))
    if args.step_load:
        if len(points) != 1:
            raise DataError("--step-load takes one load case (--tl and --ts), not a history")
        tl, ts = points[0]
        st = step_load_theta_deg(robot.joint_set, tl, ts)
        theta = dict(zip(robot.unit_names, (float(v) for v in st.theta_deg), strict=True))
        regime = dict(zip(robot.unit_names, regimes_from_state(
            robot.joint_set, st.theta_deg, st.m_t, st.normal_n, st.slipped), strict=True))
    else:
        robot.apply(points[0][0], points[0][0])
        robot.relax()
        for tl, ts in points:
            robot.apply(tl, ts)
        theta, regime = robot.true_theta_deg(), robot.regimes()
    tl, ts = points[-1]
    if args.json:
        print_json({"n_units": args.units, "tl_g": tl, "ts_g": ts,
                    "loading": "step" if args.step_load else "slow",
                    "theta_deg": theta, "regime": regime})
        return 0
    print(f"n_units={args.units}  T_l={tl:g} g  T_s={ts:g} g  "
          f"({'step load' if args.step_load else 'slow ramp from the relaxed state'})")
    for u in robot.unit_names:
        print(f"  {u:9s} theta = {theta[u]:7.3f} deg   {regime[u]}")
    return 0
