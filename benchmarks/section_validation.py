"""Section-bend validation on the multi-section twin: ``composed`` vs ``isolated``, S = 1..4.

For every S the composed map is calibrated once from simulated sweeps of the default robot
(S sections of three paper units, the twin's default noise and tendon-friction scatter), then
both methods run the documented grid (:data:`bendmap.validation.section_targets.SECTION_TARGETS`) on
fresh seeded twins (the same seeds for both). Prints the mean errors per S and method (averaged
over the seeds' commanded rows) and the issue-12 ratios: composed(S=4) / composed(S=1) (target
<= 1.5) and isolated / composed at S = 4 (target >= 2), then the composed mean per target
and the composed error of every section bend (signed: measured - target, mean over the seeds).
With ``--ramp`` also ``composed, ramp``: the composed map's T_s from the ramp-aware commander
from rest (``run_section_validation(..., release=calibrated_sections_release(desc))``); with
``--stuck-tendons`` also ``composed, ramp, stuck``: the same commander predicting with the
tendons' stuck tensions along the ramp (``stuck_tendons=True``).

    python3 benchmarks/section_validation.py                  # S = 1..4, seeds 0 1 2
    python3 benchmarks/section_validation.py --sections 2 4 --seeds 0 --ramp
    python3 benchmarks/section_validation.py --sections 1 4 --calibration-seed 20250631
    python3 benchmarks/section_validation.py --sections 1 4 --sweeps-per-level 3
    python3 benchmarks/section_validation.py --sections 1 4 --ramp --stuck-tendons
    python3 benchmarks/section_validation.py --ramp --closest

``--closest``: a target a method refuses is commanded at the best T_s it found (status
``closest``, counted in the means), so every target of the grid weighs in at every S.

``--breakdown`` (with S = 1 among ``--sections``): for every larger S and composed run, where
its error goes against 1.5 x S = 1 (:func:`bendmap.validation.section_breakdown.
ratio_breakdown_from_results`): the excess, every (target, section) cell, the ratio without
each target and the largest trials with their seeds.

    python3 benchmarks/section_validation.py --sections 1 4 --seeds 0 1 2 3 4 5 6 7 8 9 \
        --closest --breakdown

``--refine-g G`` / ``--calibration-refine-g G`` (``off``: not refined): the trial twin's and
the calibration sweeps' increments in which a joint slips redone in sub-increments of at most
G [gf] (``run_section_validation(refine_g=)``, ``calibrated_sections_map(refine_g=)``; defaults
``TRIAL_REFINE_G`` and ``CALIBRATION_REFINE_G``, ``docs/multisection.md``, "The twin's
increments"). ``calibration [s]``: the map's calibration (sweeps and fit, cached within a
run: the first method of each S pays it); ``time [s]``: each method's trials over the seeds.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from _bench import refine_g_arg

from bendmap.robot import default_robot
from bendmap.validation.section_breakdown import RatioBreakdown, ratio_breakdown_from_results
from bendmap.validation.section_calibration import (
    CALIBRATION_REFINE_G,
    calibrated_sections_map,
    calibrated_sections_release,
)
from bendmap.validation.sections import COMMANDED, TRIAL_REFINE_G, run_section_validation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sections", type=int, nargs="+", default=[1, 2, 3, 4])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--ramp", action="store_true", help="also the ramp-aware commander")
    ap.add_argument("--stuck-tendons", action="store_true",
                    help="also the ramp-aware commander with the tendons' stuck tensions")
    ap.add_argument("--calibration-seed", type=int, default=None,
                    help="seed of the calibration sweeps (default: the reference dataset's)")
    ap.add_argument("--closest", action="store_true",
                    help="command a refused target at the best T_s found (counted)")
    ap.add_argument("--sweeps-per-level", type=int, default=1,
                    help="calibration sweeps per T_l level (seeds from --calibration-seed on)")
    ap.add_argument("--breakdown", action="store_true",
                    help="where the composed error goes against 1.5 x S = 1 (needs S = 1)")
    ap.add_argument("--refine-g", type=refine_g_arg, default=TRIAL_REFINE_G,
                    help="trial twin's sub-increment where a joint slips [gf] or 'off' "
                         f"(default {TRIAL_REFINE_G})")
    ap.add_argument("--calibration-refine-g", type=refine_g_arg, default=CALIBRATION_REFINE_G,
                    help="calibration sweeps' sub-increment where a joint slips [gf] or 'off' "
                         f"(default {CALIBRATION_REFINE_G})")
    args = ap.parse_args()
    print(f"trial refine_g {args.refine_g}, calibration refine_g {args.calibration_refine_g}\n")
    table: dict[tuple[int, str], dict[str, float]] = {}
    by_seed: dict[tuple[int, str], list] = {}
    per_target: dict[str, dict[int, list]] = {}
    print("| S | method | mean abs. error [deg] | mean % error | max [deg] | points | not "
          "commanded | mu fitted | calibration [s] | time [s] |")
    print("| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    for s in args.sections:
        desc = default_robot(s)
        t0 = time.perf_counter()
        cal = (args.calibration_seed, args.sweeps_per_level, args.calibration_refine_g)
        smap = calibrated_sections_map(desc, *cal)
        runs = [("composed", "composed", None, False), ("isolated", "isolated", None, False)]
        rel = calibrated_sections_release(desc, *cal)
        t_cal = time.perf_counter() - t0
        if args.ramp:
            runs.append(("composed, ramp", "composed", rel, False))
        if args.stuck_tendons:
            runs.append(("composed, ramp, stuck", "composed", rel, True))
        for name, method, release, stuck in runs:
            t1 = time.perf_counter()
            by_seed[s, name] = [run_section_validation(
                smap, method, description=desc, seed=seed, release=release,
                stuck_tendons=stuck, closest=args.closest, refine_g=args.refine_g)
                for seed in args.seeds]
            rows = [r for res in by_seed[s, name] for r in res.rows]
            ok = [r for r in rows if r.status in COMMANDED]
            n_closest = sum(r.status == "closest" for r in rows)
            a = np.array([r.abs_error_deg for r in ok])
            p = np.array([r.pct_error for r in ok])
            table[s, name] = {"abs": float(a.mean()), "pct": float(p.mean()),
                              "left": float(len(rows) - len(ok))}
            if name != "isolated":
                per_target.setdefault(name, {})[s] = rows
            print(f"| {s} | {name} | {a.mean():.2f} | {p.mean():.1f} | {a.max():.2f} | "
                  f"{len(ok)}{f' ({n_closest} closest)' if n_closest else ''} | "
                  f"{len(rows) - len(ok)} | {smap.mu:.3f} | {t_cal:.1f} | "
                  f"{time.perf_counter() - t1:.1f} |", flush=True)
    for name in per_target:
        if (1, name) in table and (4, name) in table:
            r1 = table[4, name]["abs"] / table[1, name]["abs"]
            r2 = table[4, "isolated"]["abs"] / table[4, name]["abs"]
            left = table[4, name]["left"] + table[1, name]["left"]
            print(f"\n{name}: S=4 / S=1: {r1:.2f} (target <= 1.5); isolated / {name} at S=4: "
                  f"{r2:.2f} (target >= 2)" + (f"; {left:.0f} rows not commanded, so over the "
                                               "commanded rows only" if left else ""))
    for name, rows_of in per_target.items():
        print(f"\n{name}, per target:")
        _print_per_target(rows_of)
    if args.breakdown and 1 not in args.sections:
        print("\n--breakdown: no S = 1 run to compare with (add 1 to --sections)")
    if args.breakdown:
        for (s, name), results in by_seed.items():
            if s > 1 and name != "isolated" and (1, name) in by_seed:
                _print_breakdown(name, ratio_breakdown_from_results(by_seed[1, name], results))


def _print_breakdown(name: str, b: RatioBreakdown) -> None:
    """The breakdown of one run: the excess, every cell, the ratio without each target and
    the largest trials."""
    print(f"\n{name}, S = {b.n_sections} against S = 1: ratio {b.ratio:.2f} (target <= "
          f"{b.target_ratio}); mean {b.mean_deg:.3f} deg, allowed {b.allowed_mean_deg:.3f} deg; "
          f"excess {b.excess_deg:+.1f} deg over {sum(c.n_trials for c in b.cells)} rows; "
          f"scatter about each cell's median {b.scatter_mean_deg:.3f} deg, "
          f"{b.scatter_ratio:.2f} x S = 1")
    print("\n| target | section | trials | mean abs. | signed | sd | max (seed) | excess [deg] |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | --- | ---: |")
    for c in b.cells:
        print(f"| {c.target} | s{c.section} | {c.n_trials} | {c.mean_abs_deg:.2f} | "
              f"{c.signed_mean_deg:+.2f} | {c.sd_deg:.2f} | {c.max_abs_deg:.2f} ({c.seed_of_max}) "
              f"| {c.excess_deg:+.1f} |")
    print("\nratio without one target (both sizes): " + ", ".join(
        f"{t}: {r:.2f}" for t, r in b.ratio_without_target))
    print("largest trials (target, section, seed: measured - target [deg]): " + "; ".join(
        f"{t.target}, s{t.section}, {t.seed}: {t.signed_error_deg:+.1f}"
        for t in b.largest_trials))


def _print_per_target(per_target: dict[int, list]) -> None:
    """Mean abs. error per target, the signed error of every section bend, then the mean abs.
    error of every section bend (target by target, s1 / s2 / ...)."""
    n_t = max((r.target for rows in per_target.values() for r in rows), default=-1) + 1
    print("\n| S | " + " | ".join(str(t) for t in range(n_t)) + " | signed per section [deg] |")
    print("| ---: |" + " ---: |" * n_t + " --- |")
    for s, rows in per_target.items():
        cells, signed = [], []
        for t in range(n_t):
            ok = [r for r in rows if r.target == t and r.status in COMMANDED]
            cells.append(f"{np.mean([r.abs_error_deg for r in ok]):.2f}" if ok else "-")
            errs = [np.mean([r.bend_measured_deg - r.bend_target_deg for r in ok
                             if r.section == j]) for j in range(1, s + 1)] if ok else []
            signed.append(" / ".join(f"{e:+.1f}" for e in errs))
        print(f"| {s} | " + " | ".join(cells) + " | " + "; ".join(signed) + " |")
    print("\n| S | " + " | ".join(f"{t}: abs per section" for t in range(n_t)) + " |")
    print("| ---: |" + " --- |" * n_t)
    for s, rows in per_target.items():
        cells = []
        for t in range(n_t):
            ok = [r for r in rows if r.target == t and r.status in COMMANDED]
            cells.append(" / ".join(f"{np.mean([r.abs_error_deg for r in ok if r.section == j]):.2f}"
                                    for j in range(1, s + 1)) if ok else "-")
        print(f"| {s} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
