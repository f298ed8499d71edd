"""Fit break-loose friction into a twin calibration, from a parameter file, without the full run.

The full calibration (``scripts/calibrate_twin.py``) is too slow for a shared 2-core machine.
Break-loose friction (``breakaway_ratio``, docs/twin.md) touches the first slip of a trial
(onset and theta after bending, Tables 1-3) and, through the friction left for the later
slips, the stick-slip treads. By default this refits ``breakaway_ratio``, ``kinetic_ratio``
and ``friction_radius_mm`` (or ``--free NAME ...``) from a parameter file, every other value
kept. The start is ``--start-breakaway b0``, ``--start-kinetic k0`` and the file's friction
radius times its break-loose ratio over b0 (the same onset). The result is written as a
candidate beside the benchmarks, with its report, under the name of a variant of
:data:`bendmap.twin.calibrate.VARIANTS` (its AICc counts every free parameter of that
variant); the file's other selection rows are kept.

    python3 benchmarks/fit_breakaway.py --from benchmarks/data/twin_params_seating.json \\
        --variant as_built_wedging_seating_per_joint_breakaway --tag breakaway_seating \\
        --hold-breakaway --start-breakaway 1.3 --start-kinetic 0.85
    python3 benchmarks/fit_breakaway.py --from benchmarks/data/twin_params_previous.json \
        --variant as_built_wedging_breakaway --tag breakaway

``--hold-breakaway`` refits every other free parameter of the variant instead, with
``breakaway_ratio`` held at ``--start-breakaway``. ``--scan b1 b2 ...`` writes nothing: at each
fixed ``breakaway_ratio`` it refits the other ``--free`` (or, with ``--hold-breakaway``, every
other) parameters (started at kinetic ratio ``min(k_file * b, 0.98)``, the same first jump)
and prints the objective, Tables 1 and 4, the treads and the paper's method's validation
error (``benchmarks/twin_candidate.py``) per b: how well the tables and the validation error
identify b.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.twin.calibrate import (  # noqa: E402
    VARIANTS,
    Variant,
    error_table,
    fit_variant,
    result_from_fit,
    select_model,
)
from bendmap.twin.params import TwinParams, load_twin_params, shipped_twin_params  # noqa: E402
from bendmap.twin.report import CALIBRATION_STARTS, results_from_doc, write_calibration  # noqa: E402

DATA = Path(__file__).resolve().parent / "data"
SHIPPED = Path(__file__).resolve().parents[1] / "src" / "bendmap" / "data" / "twin_params.json"


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="source", default=None, metavar="FILE",
                    help="parameter file to start from (default: the shipped parameters, "
                    "the break-loose twin since issue 14 item 4)")
    ap.add_argument("--variant", required=True,
                    choices=[v.name for v in VARIANTS if "breakaway_ratio" in v.free])
    ap.add_argument("--free", nargs="+",
                    default=["breakaway_ratio", "kinetic_ratio", "friction_radius_mm"])
    ap.add_argument("--hold-breakaway", action="store_true",
                    help="refit every free parameter of the variant but breakaway_ratio, which "
                    "is held at --start-breakaway (instead of --free)")
    ap.add_argument("--start-breakaway", type=float, default=1.4)
    ap.add_argument("--start-kinetic", type=float, default=0.75)
    ap.add_argument("--tag", help="writes data/twin_params_TAG.json and "
                    "data/twin_calibration_TAG.md beside this script")
    ap.add_argument("--scan", type=float, nargs="+", metavar="B",
                    help="fixed break-loose ratios to scan (nothing is written)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4],
                    help="validation seeds of --scan")
    return ap


def main() -> int:
    ap = _parser()
    args = ap.parse_args()
    if (args.tag is None) == (args.scan is None):
        ap.error("give exactly one of --tag and --scan")
    path = SHIPPED if args.source is None else Path(args.source)
    base = shipped_twin_params() if args.source is None else load_twin_params(path)
    variant = next(v for v in VARIANTS if v.name == args.variant)
    if args.hold_breakaway:
        args.free = [f for f in variant.free if f != "breakaway_ratio"]
    bad = sorted(set(args.free) - set(variant.free))
    if bad:
        ap.error(f"--free {' '.join(bad)}: not free in {variant.name}")
    if args.scan:
        _scan(base, args)
        return 0
    b0 = args.start_breakaway
    start = base.with_values(breakaway_ratio=b0, kinetic_ratio=args.start_kinetic,
                             friction_radius_mm=base.friction_radius_mm
                             * base.breakaway_ratio / b0)
    t0 = time.perf_counter()
    sub = fit_variant(Variant("subset", "", tuple(args.free)), n_starts=0, base=start,
                      warm=start)
    print(f"fitted {', '.join(args.free)} in {time.perf_counter() - t0:.0f} s: rss {sub.rss:.6f}")
    result = result_from_fit(variant, replace(sub.params, variant=variant.name), sub.rss)
    doc = json.loads(path.read_text("utf-8"))
    rows = {r.variant.name: r for r in results_from_doc(doc, base, CALIBRATION_STARTS)}
    rows[variant.name] = result
    results = [rows[v.name] for v in VARIANTS if v.name in rows]
    before = tuple(doc.get("refit", ()))
    print(f"AICc {result.aicc:.1f}; the selection rule would keep "
          f"{select_model(results).variant.name}")
    for row in error_table(result.params):
        print(row["table"], row["ts_rel_rms_pct"], row.get("theta_after_rms_deg", ""))
    _write(results, result, (*before, variant.name), _note(args, path, base, before), args.tag)
    return 0


def _note(args: argparse.Namespace, path: Path, base: TwinParams, before: tuple[str, ...]
          ) -> str:
    """How the candidate was fitted, with the exact command (the report's refit note)."""
    b0 = args.start_breakaway
    cmd = " ".join(["python3 benchmarks/fit_breakaway.py",
                    *([] if args.source is None else ["--from", f"benchmarks/data/{path.name}"]),
                    "--variant", args.variant, "--tag", args.tag,
                    f"--start-breakaway {b0:g} --start-kinetic {args.start_kinetic:g}",
                    *(["--hold-breakaway"] if args.hold_breakaway else ["--free", *args.free])])
    return ((f"{', '.join(before)} as in {path.name}; " if before else "")
            + f"{args.variant}: "
            + ("every free parameter but breakaway_ratio" if args.hold_breakaway
               else f"only {', '.join(args.free)}")
            + " refitted (one least-squares run "
            f"started at breakaway_ratio {b0:g}, kinetic_ratio {args.start_kinetic:g}"
            + ("" if "breakaway_ratio" in args.free else
               f"; breakaway_ratio held at {b0:g}, chosen by the validation error: docs/twin.md")
            + f"), every other value from {path.name} ({base.variant}), `{cmd}`")


def _write(results: list, result: object, refit: tuple[str, ...], note: str, tag: str) -> None:
    """The candidate's parameter file and report, as data/twin_params_TAG.json and
    data/twin_calibration_TAG.md."""
    with tempfile.TemporaryDirectory() as tmp:
        pj, md = write_calibration(results, result, tmp, refit, note)
        for src, name in ((pj, "twin_params"), (md, "twin_calibration")):
            dst = DATA / f"{name}_{tag}{src.suffix}"
            dst.write_text(src.read_text("utf-8"), "utf-8")
            print(f"wrote {dst.relative_to(DATA.parents[1])}")


def _scan(base: TwinParams, args: argparse.Namespace) -> None:
    from twin_candidate import map_errors, treads_deg, validation_pct

    free = tuple(f for f in args.free if f != "breakaway_ratio")
    print(f"\nFixed breakaway_ratio, refitted {', '.join(free)} from {base.variant}; "
          f"validation seeds {args.seeds}\n")
    print("| b | kinetic_ratio | RSS | Table 1 / 4 T_s RMS [%] | theta after RMS 1 / 2 / 3 [deg] "
          "| mean tread [deg] | map Table 4 [%] | paper's method 1 / 2 / 3 units [%] |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for b in args.scan:
        start = base.with_values(breakaway_ratio=b,
                                 friction_radius_mm=base.friction_radius_mm
                                 * base.breakaway_ratio / b,
                                 kinetic_ratio=min(base.kinetic_ratio * b, 0.98))
        fit = fit_variant(Variant("scan", "", free), n_starts=0, base=start, warm=start)
        p = fit.params
        rows = {r["table"]: r for r in error_table(p)}
        rms, _, smap = map_errors(p)
        v = validation_pct(p, smap, [1, 2, 3], args.seeds)
        print(f"| {b:g} | {p.kinetic_ratio:.3f} | {fit.rss:.4f} | {rows[1]['ts_rel_rms_pct']:.2f} /"
              f" {rows[4]['ts_rel_rms_pct']:.2f} | "
              + " / ".join(f"{rows[t]['theta_after_rms_deg']:.2f}" for t in (1, 2, 3))
              + f" | {treads_deg(p).mean():.2f} | {rms[1]:.2f} | "
              + " / ".join(f"{np.mean(v[n]):.2f}" for n in (1, 2, 3)) + " |", flush=True)


if __name__ == "__main__":
    raise SystemExit(main())
