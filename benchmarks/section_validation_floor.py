"""The open-loop floor of the section validation (issue 12): per target, the best single command.

For every S of ``--sections`` the composed map is calibrated as the validation calibrates it
(``--calibration-seed``), its command per target taken as the validation takes it
(``closest=True``), then a pattern search (:func:`bendmap.validation.section_floor.
floor_from_target`) over the S tensions ``T_s`` scores candidates on the validation's own trial
twins of ``--search-seeds`` (common random numbers). Both commands are then scored on the
trials of ``--report-seeds`` (other seeds than the search's), on the twin's 2 g increments and,
with ``--report-refine-g G``, also on trials refined to G where a joint slips. Prints per target
and section the composed and the floor's mean abs. section-bend error, the commands, the means,
the ratios floor(S=4) / composed(S=1) and floor(S=4) / floor(S=1), and the scatter (mean abs.
deviation from each (target, section) cell's median over the report seeds). ``--perturb G``:
a second search from the composed command plus a normal offset of G [gf] per section.
``--scan HALF STEP``: at S = 1 (one tension, so a scan is cheap) every ``T_s`` within +-HALF of
the composed command in steps of STEP [gf] is scored first, and the search starts from the
best of them. ``--start-from FILE.json ..``: the commands of earlier ``--out`` files join the
start (the search starts from the best of them on the search seeds). ``--out FILE.json``: the
commands and figures; ``--commands FILE.json``: no search, the commands of an earlier
``--out`` (its search figures are reused).

    python3 benchmarks/section_validation_floor.py --sections 1 4
    python3 benchmarks/section_validation_floor.py --sections 4 --search-seeds $(seq 1000 1039) \
        --report-seeds $(seq 0 99) --perturb 100 --out floor.json
    python3 benchmarks/section_validation_floor.py --sections 1 4 --commands floor.json \
        --report-refine-g 0.03125
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from _bench import refine_g_arg

from bendmap.robot import default_robot
from bendmap.validation.section_calibration import calibrated_sections_map
from bendmap.validation.section_floor import (
    MAX_ROUNDS,
    N_RANDOM,
    SCALES_G,
    floor_from_target,
    section_bends_from_commands,
)
from bendmap.validation.section_targets import targets_for_robot
from bendmap.validation.sections import run_section_validation, trial_seed_from_seed


def _signed(desc, tgt, i, ts, seeds, refine_g):
    """Signed section-bend errors (Q, N, S) of the commands ``ts`` (Q, S)."""
    trial = [trial_seed_from_seed(s, i) for s in seeds]
    return section_bends_from_commands(desc, tgt.tl_g, np.asarray(ts), trial,
                                       refine_g=refine_g) - np.array(tgt.section_bend_deg)


def _scatter(err: np.ndarray) -> float:
    """Mean abs. deviation of (N, S) signed errors from each section's median over N."""
    return float(np.abs(err - np.median(err, axis=0)).mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sections", type=int, nargs="+", default=[1, 4])
    ap.add_argument("--search-seeds", type=int, nargs="+", default=list(range(1000, 1040)))
    ap.add_argument("--report-seeds", type=int, nargs="+", default=list(range(100)))
    ap.add_argument("--calibration-seed", type=int, default=None)
    ap.add_argument("--targets", type=int, nargs="+", default=None, help="grid indices")
    ap.add_argument("--scales", type=float, nargs="+", default=list(SCALES_G))
    ap.add_argument("--n-random", type=int, default=N_RANDOM)
    ap.add_argument("--max-rounds", type=int, default=MAX_ROUNDS)
    ap.add_argument("--rng-seed", type=int, default=0)
    ap.add_argument("--perturb", type=float, default=None,
                    help="also a search from the composed command + N(0, G) per section [gf]")
    ap.add_argument("--scan", type=float, nargs=2, default=None, metavar=("HALF", "STEP"),
                    help="at S = 1: first every T_s within +-HALF of the composed command in "
                         "steps of STEP [gf], the search then started from the best")
    ap.add_argument("--start-from", type=Path, nargs="+", default=[],
                    help="earlier --out files: their commands join the start candidates, the "
                         "search starts from the best of them on the search seeds")
    ap.add_argument("--report-refine-g", type=refine_g_arg, default=None,
                    help="also report on trials refined to G where a joint slips [gf]")
    ap.add_argument("--commands", type=Path, default=None, help="an earlier --out: no search")
    ap.add_argument("--out", type=Path, default=None)
    args = ap.parse_args()
    if set(args.search_seeds) & set(args.report_seeds):
        ap.error("--search-seeds and --report-seeds must not share seeds")
    old = json.loads(args.commands.read_text()) if args.commands else {}
    print(f"search seeds {args.search_seeds[0]}..{args.search_seeds[-1]} "
          f"({len(args.search_seeds)}), report seeds {args.report_seeds[0]}.."
          f"{args.report_seeds[-1]} ({len(args.report_seeds)}), calibration seed "
          f"{args.calibration_seed}, scales {args.scales}, n_random {args.n_random}, "
          f"max_rounds {args.max_rounds}, report refine_g {args.report_refine_g}\n")
    out: dict[str, dict] = {}
    twins = [None] + ([args.report_refine_g] if args.report_refine_g else [])
    for s in args.sections:
        desc = default_robot(s)
        smap = calibrated_sections_map(desc, args.calibration_seed)
        grid = targets_for_robot(desc)
        comp = run_section_validation(smap, "composed", description=desc, seed=0, closest=True)
        idx = args.targets if args.targets is not None else list(range(len(grid)))
        rec: dict[str, dict] = {}
        for i in idx:
            tgt = grid[i]
            c_ts = [r.ts_g for r in comp.rows if r.target == i]
            prev = old.get(str(s), {}).get(str(i))
            t0 = time.process_time()
            if prev is None:
                start = np.array(c_ts)
                if args.scan and s == 1:
                    half, step = args.scan
                    grid_ts = np.append(np.clip(c_ts[0] + np.arange(-half, half + step / 2, step),
                                                10, None), c_ts[0])  # the command among them
                    seeds = [trial_seed_from_seed(v, i) for v in args.search_seeds]
                    e = np.abs(section_bends_from_commands(desc, tgt.tl_g, grid_ts[:, None],
                                                           seeds) - tgt.section_bend_deg[0])
                    start = grid_ts[[int(np.argmin(e.mean(axis=(1, 2))))]]
                extra = [json.loads(f.read_text()).get(str(s), {}).get(str(i), {})
                         for f in args.start_from]
                starts = np.array([start] + [e[k] for e in extra
                                             for k in ("floor_ts_g", "perturbed_ts_g") if k in e])
                if len(starts) > 1:
                    seeds = [trial_seed_from_seed(v, i) for v in args.search_seeds]
                    e = np.abs(section_bends_from_commands(desc, tgt.tl_g, starts, seeds)
                               - np.array(tgt.section_bend_deg)).mean(axis=(1, 2))
                    start = starts[int(np.argmin(e))]
                fl = floor_from_target(desc, tgt, start, args.search_seeds, i,
                                       scales_g=args.scales, n_random=args.n_random,
                                       max_rounds=args.max_rounds, rng_seed=args.rng_seed)
                c_err = float(np.abs(_signed(desc, tgt, i, [c_ts], args.search_seeds, None))
                              .mean())
                prev = {"composed_ts_g": list(c_ts), "floor_ts_g": list(fl.ts_g),
                        "search_composed_deg": c_err,
                        "search_floor_deg": fl.error_deg, "n_candidates": fl.n_candidates}
                if args.perturb:
                    rng = np.random.default_rng(args.rng_seed + 1)
                    start = np.clip(np.array(c_ts) + rng.normal(0, args.perturb, s), 10, None)
                    f2 = floor_from_target(desc, tgt, start, args.search_seeds, i,
                                           scales_g=args.scales, n_random=args.n_random,
                                           max_rounds=args.max_rounds,
                                           rng_seed=args.rng_seed + 2)
                    prev.update(perturbed_start_ts_g=list(f2.start_ts_g),
                                perturbed_ts_g=list(f2.ts_g),
                                search_perturbed_deg=f2.error_deg)
            t_search = time.process_time() - t0
            cmds = [prev["composed_ts_g"], prev["floor_ts_g"]] + (
                [prev["perturbed_ts_g"]] if "perturbed_ts_g" in prev else [])
            for g in twins:
                e = _signed(desc, tgt, i, cmds, args.report_seeds, g)
                key = "" if g is None else f"_refine_{g:g}"
                prev["report" + key] = {
                    "composed_deg": float(np.abs(e[0]).mean()),
                    "floor_deg": float(np.abs(e[1]).mean()),
                    "composed_sections_deg": np.abs(e[0]).mean(axis=0).tolist(),
                    "floor_sections_deg": np.abs(e[1]).mean(axis=0).tolist(),
                    "composed_signed": e[0].tolist(), "floor_signed": e[1].tolist()}
                if len(cmds) > 2:
                    prev["report" + key]["perturbed_deg"] = float(np.abs(e[2]).mean())
            if args.commands is None:
                prev["search_cpu_s"] = t_search
            rec[str(i)] = prev
            rep = prev["report"]
            print(f"S={s} target {i}: composed {np.round(prev['composed_ts_g'], 1).tolist()} "
                  f"-> floor {np.round(prev['floor_ts_g'], 1).tolist()} g; search "
                  f"{prev['search_composed_deg']:.3f} -> {prev['search_floor_deg']:.3f}"
                  + (f" (perturbed start {prev['search_perturbed_deg']:.3f}, report "
                     f"{rep['perturbed_deg']:.3f}; "
                     f"{np.round(prev['perturbed_ts_g'], 1).tolist()})"
                     if "perturbed_ts_g" in prev else "")
                  + f"; report {rep['composed_deg']:.3f} -> {rep['floor_deg']:.3f} deg; "
                  f"{prev.get('n_candidates', 0)} candidates, {time.process_time() - t0:.1f} s "
                  "CPU", flush=True)
        out[str(s)] = rec
    for g in twins:
        key = "report" + ("" if g is None else f"_refine_{g:g}")
        print(f"\n## {'2 g trials' if g is None else f'trials refined to {g:g} g'}\n")
        print("| S | target | section | composed [deg] | floor [deg] |")
        print("| ---: | ---: | ---: | ---: | ---: |")
        means: dict[int, dict[str, float]] = {}
        for s, rec in out.items():
            c_all, f_all = [], []
            for i, r in rec.items():
                rep = r[key]
                for j, (c, f) in enumerate(zip(rep["composed_sections_deg"],
                                               rep["floor_sections_deg"], strict=True)):
                    print(f"| {s} | {i} | s{j + 1} | {c:.3f} | {f:.3f} |")
                c_all.append(np.array(rep["composed_signed"]))
                f_all.append(np.array(rep["floor_signed"]))
            means[int(s)] = {
                "composed": float(np.mean([np.abs(e).mean() for e in c_all])),
                "floor": float(np.mean([np.abs(e).mean() for e in f_all])),
                "scatter_composed": float(np.mean([_scatter(e) for e in c_all])),
                "scatter_floor": float(np.mean([_scatter(e) for e in f_all]))}
        print("\n| S | composed [deg] | floor [deg] | scatter at composed | scatter at floor |")
        print("| ---: | ---: | ---: | ---: | ---: |")
        for s, m in means.items():
            print(f"| {s} | {m['composed']:.3f} | {m['floor']:.3f} | "
                  f"{m['scatter_composed']:.3f} | {m['scatter_floor']:.3f} |")
        if 1 in means and 4 in means:
            m1, m4 = means[1], means[4]
            print(f"\ncomposed(4) / composed(1) {m4['composed'] / m1['composed']:.2f}; "
                  f"floor(4) / composed(1) {m4['floor'] / m1['composed']:.2f}; "
                  f"floor(4) / floor(1) {m4['floor'] / m1['floor']:.2f}; "
                  f"scatter at floor(4) / composed(1) "
                  f"{m4['scatter_floor'] / m1['composed']:.2f}, / floor(1) "
                  f"{m4['scatter_floor'] / m1['floor']:.2f} (target 1.5)")
    if args.out:
        args.out.write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
