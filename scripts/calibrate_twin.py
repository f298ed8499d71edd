"""Rerun the twin calibration (every variant, model selection) and write its outputs.

    python3 scripts/calibrate_twin.py [--out DIR] [--check] [--refit VARIANT ...]
                                      [--progress] [-q | -v]

Writes DIR/twin_params.json and DIR/twin_calibration.md (default DIR: the package data folder,
i.e. it reproduces the shipped files). ``--check`` only compares the result with the shipped
parameters and exits 1 if they differ. The stages (fitting, selection, writing) and each fit as
a step go to stderr as the CLI's long commands show them (``bendmap._cli._progress``): on a
terminal, or with ``--progress``; ``-v`` prints them as log lines, ``-q`` shows errors only.
``--refit`` fits only the named variants, started from the shipped parameters, and keeps every
other variant's row of the shipped run (for a machine too slow for the full run; the report
says so).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import logging  # noqa: E402

from bendmap._cli._progress import add_progress, add_talk, logging_for  # noqa: E402
from bendmap.twin.calibrate import VARIANTS  # noqa: E402
from bendmap.twin.params import shipped_twin_params  # noqa: E402
from bendmap.twin.report import (  # noqa: E402
    CALIBRATION_STARTS,
    params_equal,
    refit_calibration,
    results_from_doc,
    run_calibration,
    write_calibration,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "src" / "bendmap" / "data"),
                    help="output folder (default: the package data folder)")
    ap.add_argument("--check", action="store_true",
                    help="only compare with the shipped parameters (exit 1 if they differ)")
    ap.add_argument("--refit", nargs="+", default=(), metavar="VARIANT",
                    help="fit only these variants, from the shipped parameters")
    add_progress(ap)
    add_talk(ap)
    args = ap.parse_args(argv)
    args.command = "calibrate_twin"
    with logging_for(args):
        return _run(args)


def _run(args: argparse.Namespace) -> int:
    log = logging.getLogger("bendmap.calibrate_twin")
    log.info("calibrating the twin: fitting %d model variants (up to %d starts each; "
             "minutes)", len(VARIANTS), CALIBRATION_STARTS)
    refit = tuple(args.refit)
    if refit:
        shipped = shipped_twin_params()
        doc = json.loads((ROOT / "src" / "bendmap" / "data" / "twin_params.json").read_text())
        previous = results_from_doc(doc, shipped, CALIBRATION_STARTS)
        results, chosen = refit_calibration(refit, previous, shipped)
    else:
        results, chosen = run_calibration()
    log.info("calibrated: %d fits, selected %s", len(results), chosen.variant.name)
    for r in results:
        print(f"{r.variant.name:12s} k={len(r.variant.free):2d} rss={r.rss:.4f} bic={r.bic:.1f}")
    print(f"selected: {chosen.variant.name}")
    if args.check:
        same = params_equal(chosen.params, shipped_twin_params(), rel=1e-4)
        print("reproduces the shipped parameters" if same else "DIFFERS from the shipped parameters")
        return 0 if same else 1
    log.info("writing the parameters and the report to %s", args.out)
    pj, md = write_calibration(results, chosen, args.out, refit)
    print(f"wrote {pj} and {md}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
