"""``bendmap plot``, ``bendmap report`` and ``bendmap export``: figures, the report and the
embedded C export."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from bendmap._cli._common import add_map, add_out, add_units, floats_from_text, map_from_args
from bendmap._cli.plan import PLANNER_NAMES
from bendmap.errors import DataError

PLOT_KINDS = ("sweeps", "loops", "validation", "plan", "shape", "sections")


def register(sub: Any) -> None:
    """Add the ``plot``, ``report`` and ``export`` subcommands."""
    p = sub.add_parser("plot", help="draw a figure to a PNG, SVG or PDF file",
                       description="Draw a figure. KIND: sweeps (T_s vs theta per T_l level, "
                       "Figures 3-5), loops (bending-releasing, Figures 6-8), validation "
                       "(target vs measured angle), plan (insertion steps, Figure 11), shape "
                       "(the robot's shape for given tensions), sections (a multi-section "
                       "robot's shape for given tensions per section, each section coloured, "
                       "and/or the composed-vs-isolated section-bend error of `bendmap "
                       "validate --sections S --json` outputs).")
    p.add_argument("kind", choices=PLOT_KINDS, metavar="KIND", help=", ".join(PLOT_KINDS))
    add_map(p, "statics map (default: built from the sweeps); sections: a multi-section map "
            "(default: the cached twin-fitted map of --sections, as `plan --sections`)",
            old_option=True, type=Path)
    p.add_argument("--sweeps", type=Path, metavar="SWEEPS.csv",
                   help="sweep CSV (default: embedded reference sweeps)")
    add_units(p, "robot size, number of units (default 1)", default=1)
    p.add_argument("--unit", metavar="NAME", help="one unit only (sweeps; default: every unit)")
    p.add_argument("--direction", default="bend", choices=("bend", "release"),
                   help="branch (sweeps; default bend)")
    p.add_argument("--no-fits", action="store_true", help="sweeps: do not overlay fits/onsets")
    p.add_argument("--tl", default=None, metavar="G,G,..",
                   help="T_l levels [g], comma separated (sweeps: those levels only, default "
                   "all; loops: default 100,500,1000; shape: one value; sections: one per "
                   "section, distal first, or one for all)")
    p.add_argument("--ts", metavar="G,G,..",
                   help="T_s [g], comma separated (shape: several shapes; sections: one per "
                   "section, distal first)")
    p.add_argument("--sections", type=int, default=None, metavar="S",
                   help="sections: the default robot of S sections of 3 units (without MAP.json)")
    p.add_argument("--robot-file", metavar="ROBOT.toml",
                   help="sections: the robot (docs/multisection.md) drawn, and fitted without "
                   "MAP.json")
    p.add_argument("--validation", action="append", metavar="RESULT.json",
                   help="sections: a `bendmap validate --sections S --json` output (repeat for "
                   "each method and S); adds the composed-vs-isolated error panel")
    p.add_argument("--arc-radius", type=float, default=40.0, metavar="MM",
                   help="plan: arc radius [mm] (default 40)")
    p.add_argument("--arc-angle", type=float, default=82.3, metavar="DEG",
                   help="plan: arc angle [deg] (default 82.3)")
    p.add_argument("--planner", default="algorithm1", metavar="NAME", choices=PLANNER_NAMES,
                   help=f"plan: planner, one of {', '.join(PLANNER_NAMES)} (default algorithm1)")
    p.add_argument("--seed", type=int, default=0, metavar="N",
                   help="validation: twin seed (default 0)")
    add_out(p, "FIG.png", "the figure file: .png, .svg or .pdf", required=True, type=Path)
    p.set_defaults(func=_plot)

    r = sub.add_parser("report", help="write the HTML + Markdown report",
                       description="Write report.html (self-contained), report.md and "
                       "figures/*.png, from the embedded reference data or the given sweeps.")
    add_map(r, "statics map (default: built from the sweeps)", old_option=True, type=Path)
    r.add_argument("--sweeps", type=Path, metavar="SWEEPS.csv",
                   help="sweep CSV (default: embedded reference sweeps)")
    add_out(r, "DIR", "output folder (default bendmap-report)", old=(),
            default=Path("bendmap-report"), type=Path)
    r.add_argument("--skip", default="", metavar="NAME,..", help="comma-separated sections not to compute: "
                   "validation, plans, sections (the report says they were skipped)")
    from bendmap._cli._progress import add_progress

    add_progress(r)
    r.set_defaults(func=_report)

    from bendmap._cli._viz_export import register_export

    register_export(sub)


def _load(args: argparse.Namespace, *, need_sweeps: bool = True,
          need_map: bool = False) -> tuple[Any, Any]:
    """The sweeps (``--sweeps`` or the embedded ones) and the map (``--map`` or built)."""
    from bendmap.pipeline import map_or_built, sweeps_or_reference
    from bendmap.statics.io import load_map
    from bendmap.sweeps.io import read_sweeps

    sweeps = read_sweeps(args.sweeps) if getattr(args, "sweeps", None) else None
    map_path = map_from_args(args)
    statics_map = load_map(map_path) if map_path else None
    if need_sweeps or statics_map is None:
        sweeps = sweeps_or_reference(sweeps)
        if need_map:
            statics_map = map_or_built(statics_map, sweeps)
    return sweeps, statics_map


def _plot(args: argparse.Namespace) -> int:
    from bendmap.viz import sweeps as plots
    from bendmap.viz.common import FIGURE_FORMATS

    suffix = args.out.suffix.lower()
    if suffix.lstrip(".") not in FIGURE_FORMATS:
        raise DataError(f"{args.out}: unknown figure file type {suffix!r}; valid: "
                        f"{', '.join('.' + f for f in FIGURE_FORMATS)}")
    given = [o for o, v in (("--sections", args.sections), ("--robot-file", args.robot_file),
                            ("--validation", args.validation)) if v is not None]
    if given and args.kind != "sections":
        raise DataError(f"plot {args.kind}: {', '.join(given)} only apply to plot sections")
    if args.kind == "sweeps":
        ax = _plot_sweeps(args)
    elif args.kind == "loops":
        sweeps, _ = _load(args)
        ax = plots.plot_loops_grid(sweeps, args.units,
                                   tl_levels_g=floats_from_text(args.tl or "100,500,1000",
                                                                "--tl"))[0]
    elif args.kind == "sections":
        from bendmap._cli._plot_sections import plot_sections

        ax = plot_sections(args)
    else:
        from bendmap._cli._viz_results import plot_result

        ax = plot_result(args, _load)
    fig: Any = ax.figure
    plots.save_figure(fig, args.out)
    print(f"wrote {args.out}")
    return 0


def _levels_only(by_unit: Any, levels: tuple[float, ...]) -> Any:
    """``{unit: {tl_g: value}}`` restricted to ``levels``."""
    if by_unit is None:
        return None
    return {u: {tl: v for tl, v in d.items() if tl in levels} for u, d in by_unit.items()}


def _plot_sweeps(args: argparse.Namespace) -> Any:
    """``plot sweeps``: every unit (or ``--unit``), at every T_l level or those of ``--tl``."""
    from bendmap.viz import sweeps as plots

    sweeps, statics_map = _load(args, need_map=not args.no_fits)
    fits = onsets = None
    if statics_map is not None:
        from bendmap.viz.data import fits_from_map, onsets_from_map

        fits = fits_from_map(statics_map, direction=args.direction).get(args.units)
        onsets = onsets_from_map(statics_map).get(args.units) if args.direction == "bend" \
            else None
    if args.tl is not None:
        levels = floats_from_text(args.tl, "--tl")
        have = sorted(set(sweeps.tl_g[sweeps.mask(n_units=args.units)].tolist()))
        missing = [t for t in levels if t not in have]
        if missing or not levels:
            raise DataError(f"--tl {args.tl}: no {args.units}-unit sweeps at T_l "
                            f"{', '.join(f'{t:g}' for t in missing) or '(none given)'} g; "
                            f"levels: {', '.join(f'{t:g}' for t in have)} g")
        sweeps = sweeps.take(np.isin(sweeps.tl_g, levels))
        fits, onsets = _levels_only(fits, levels), _levels_only(onsets, levels)
    if args.unit:
        return plots.plot_sweeps(sweeps, args.units, args.unit, direction=args.direction,
                                 fits=(fits or {}).get(args.unit),
                                 onsets=(onsets or {}).get(args.unit))
    return plots.plot_sweeps_grid(sweeps, args.units, direction=args.direction,
                                  fits=fits, onsets=onsets)[0]


def _report(args: argparse.Namespace) -> int:
    from bendmap.pipeline import report_inputs
    from bendmap.report.build import build_sections
    from bendmap.report.document import write_report
    from bendmap.statics.io import load_map
    from bendmap.sweeps.io import read_sweeps

    sweeps = read_sweeps(args.sweeps) if args.sweeps else None
    map_path = map_from_args(args)
    statics_map = load_map(map_path) if map_path else None
    skip = tuple(v.strip() for v in args.skip.split(",") if v.strip())
    inputs = report_inputs(sweeps, statics_map, skip=skip)  # compute, then render
    paths = write_report(args.out, build_sections(inputs))
    print(f"wrote {paths.html}")
    print(f"wrote {paths.markdown} and {len(paths.figures)} figure(s) in {paths.html.parent / 'figures'}")
    return 0
