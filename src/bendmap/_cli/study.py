"""``bendmap study montecarlo`` and ``bendmap study design``: studies on Dask.

    bendmap study montecarlo --units N --robots R [--seed S] [--scheduler ADDRESS] [-o DIR] [--json]
    bendmap study design --param NAME=LO:HI[:COUNT] ... [--samples K] [--scheduler ADDRESS] [-o DIR] [--json]
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from bendmap._cli._common import add_out, add_units
from bendmap.errors import DataError


def _common(p: argparse.ArgumentParser, default_dir: str) -> None:
    p.add_argument("--seed", type=int, default=0, metavar="N", help="study seed (default 0)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler, e.g. tcp://HOST:8786 (default: a local "
                   "cluster on this machine)")
    p.add_argument("--workers", type=int, metavar="N", help="local cluster: worker processes (default: "
                   "one per core)")
    p.add_argument("--reduced", action="store_true",
                   help="a reduced protocol (fewer T_l levels, one validation point): quick looks")
    p.add_argument("--fresh", action="store_true",
                   help="start over instead of resuming what DIR holds")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    add_out(p, "DIR", f"study folder: rows.csv, summary.json, figures (default {default_dir})",
            old=(), default=default_dir)
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def register(subparsers: Any) -> None:
    """Add ``study`` with its ``montecarlo`` and ``design`` subcommands."""
    s = subparsers.add_parser(
        "study", help="Monte-Carlo and design studies on the digital twin (Dask)",
        description="Many virtual robots or designs, each calibrated, validated and planned "
        "on the twin, run on Dask (a local cluster, or --scheduler). Rows are written as they "
        "complete; running the same study into the same folder resumes it.")
    s.set_defaults(func=_kind_missing)
    sub = s.add_subparsers(dest="study", metavar="KIND", required=True)
    m = sub.add_parser("montecarlo", help="robots drawn from the as-built scatter model",
                       description="N-unit robots drawn from the as-built scatter model "
                       "(bendmap.studies.scatter): sweeps, map, validation (both methods, bend "
                       "and mixed) and the R = 40 mm plan as reached, per robot.")
    add_units(m, "robot size, number of units", required=True)
    m.add_argument("--robots", type=int, required=True, metavar="R", help="number of robots")
    m.add_argument("--fit", choices=("fast", "exact"), default="fast",
                   help="each robot's statics fit: fast (two-piece fits screened, their breakpoint "
                   "refined by one parabola step; bounded drift, docs/studies.md) or exact "
                   "(as bendmap fit); default fast")
    _common(m, "study_montecarlo")
    m.set_defaults(func=run_montecarlo)
    d = sub.add_parser("design", help="a grid or Latin hypercube over design parameters",
                       description="Per design: bending onset, T_s at the stop, hysteresis "
                       "width, validation error and the R = 40 mm plan error. Parameters: "
                       "rod_k_nmm_per_deg, clearance_deg, friction_radius_mm, mu_static, "
                       "arm_mm, unit_height_mm, n_units.")
    d.add_argument("--param", action="append", required=True, metavar="NAME=LO:HI[:COUNT]",
                   help="a design parameter range (repeatable); COUNT grid points")
    d.add_argument("--samples", type=int, default=0, metavar="K",
                   help="a Latin hypercube of K designs instead of the grid")
    _common(d, "study_design")
    d.set_defaults(func=run_design)


def _kind_missing(args: argparse.Namespace) -> int:
    raise DataError("bendmap study: give the kind of study: montecarlo or design")


def _protocol(args: argparse.Namespace) -> Any:
    from bendmap.studies.protocol import PAPER_PROTOCOL, REDUCED_PROTOCOL

    return REDUCED_PROTOCOL if args.reduced else PAPER_PROTOCOL


def _finish(args: argparse.Namespace, doc: dict[str, Any], text: str) -> int:
    from bendmap._cli._common import print_json

    if args.json:
        print_json(doc)
    else:
        print(text)
    return 0


def run_montecarlo(args: argparse.Namespace) -> int:
    """Run ``bendmap study montecarlo``."""
    from bendmap.studies.montecarlo import MonteCarloConfig
    from bendmap.studies.study import montecarlo_study

    if args.robots < 1:
        raise DataError(f"--robots must be at least 1, got {args.robots}")
    config = MonteCarloConfig(n_units=args.units, robots=args.robots, seed=args.seed,
                              protocol=_protocol(args), fit=args.fit)
    doc = montecarlo_study(config, args.out, scheduler=args.scheduler, workers=args.workers,
                           fresh=args.fresh, progress=not (args.no_progress or args.quiet))
    s = doc["summary"]
    v, p = s["validation_mean_pct_error"], s["plan_reached_mean_rss_mm"]
    text = (f"{s['robots']} robots ({s['ok']} ok; {doc['resumed']} resumed) -> {args.out}\n"
            f"validation mean % error p5/p50/p95: {v['p5']:.2f} / {v['p50']:.2f} / "
            f"{v['p95']:.2f}\nplan reached rss mean [mm] p5/p50/p95: {p['p5']:.2f} / "
            f"{p['p50']:.2f} / {p['p95']:.2f}")
    return _finish(args, doc, text)


def run_design(args: argparse.Namespace) -> int:
    """Run ``bendmap study design``."""
    from bendmap.studies.design import DesignSpace, param_from_text
    from bendmap.studies.study import design_study

    space = DesignSpace(tuple(param_from_text(t) for t in args.param), samples=args.samples,
                        seed=args.seed, protocol=_protocol(args))
    doc = design_study(space, args.out, scheduler=args.scheduler, workers=args.workers,
                       fresh=args.fresh, progress=not (args.no_progress or args.quiet))
    lines = [f"{doc['summary']['designs']} designs ({doc['summary']['ok']} ok) -> {args.out}"]
    for row in doc["designs"]:
        lines.append("  " + ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}"
                                      for k, v in row.items()))
    print(f"table: {args.out}/rows.csv", file=sys.stderr)
    return _finish(args, doc, "\n".join(lines))
