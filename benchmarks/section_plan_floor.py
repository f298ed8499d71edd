"""How close can ANY open-loop tension schedule come on the twin (issue 13)? The twin-in-the-loop
floor (:mod:`bendmap.planning.sections_oracle`, a diagnostic) per path, beside the free-joint
bound and ``sections-history``'s planned and reached figures.

    OMP_NUM_THREADS=1 python benchmarks/section_plan_floor.py [--paths transoral,arc60,arc100,s100]
        [--variants history,rest,static] [--start sections-history] [--scales 400,200,...]
        [--refine-g G|off] [--step-g G] [--n-global N] [--extra none|map|map-both] [--beam B]

Mean ``rss_mm`` over the steps with a unit outside [mm]. ``floor history``: per step the best
command the search finds on copies of the verification twin, from the state the chosen schedule
left, executed ``relax-insert`` (it equals :func:`verify_sections_plan` of that schedule);
``floor rest``: each step's best from the relaxed robot (no history); ``floor static``: the same
search also started from 64 points spread over the tension box; ``start from rest``: the start
plan's own commands from rest; ``uniform-section bound``: the free-joint bound with one angle per
section (:func:`sections_uniform_bound`); ``floor global``: ``history`` plus, at every step,
``--n-global`` scrambled Sobol commands over the whole box and a pattern search from the best of
them (never above ``history``, which it computes too: ``floor global`` alone is the cheaper run),
with ``--extra map`` also the map's global floor's tensions of that step
(:func:`map_floor_from_path`, ``--map-samples`` samples, the planners' box; ``map-both`` also its both-sides
floor); ``--beam B`` carries the B schedules of lowest summed score from step to step in the
``history`` and ``global`` floors (1: greedy). Every floor's split over steps 1-24 / 25-48 is
printed below the table. The maps are fitted from twin sweeps once and cached.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
import _bench  # noqa: E402,F401  (puts this tree's src first)
from _bench import refine_g_arg  # noqa: E402
from bench_plan_sections import PATHS, refine_label  # noqa: E402

from bendmap.planning.sections_bound import (  # noqa: E402
    sections_free_joint_bound,
    sections_uniform_bound,
)
from bendmap.planning.sections_map_floor import map_floor_from_path  # noqa: E402
from bendmap.planning.sections_oracle import (  # noqa: E402
    N_GLOBAL,
    ORACLE_VARIANTS,
    SCALES_G,
    floor_from_plan,
)
from bendmap.planning.sections_registry import (  # noqa: E402
    PLANNING_CALIBRATION_WRAP,
    cached_sections_release,
    default_cache_folder,
    get_sections_planner,
    needs_release,
    with_calibration_wrap,
)
from bendmap.planning.sections_verify import (  # noqa: E402
    VERIFY_REFINE_G,
    VERIFY_STEP_G,
    verify_sections_plan,
)
from bendmap.robot import default_robot  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--paths", default=",".join(PATHS))
    ap.add_argument("--variants", default="history,rest",
                    help=f"of {','.join(ORACLE_VARIANTS)} (static: about 1.5x the CPU)")
    ap.add_argument("--start", default="sections-history")
    ap.add_argument("--sections", type=int, default=4)
    ap.add_argument("--json", type=Path, help="also write every step's figures here")
    ap.add_argument("--calibration-wrap", choices=("on", "off"),
                    default="on" if PLANNING_CALIBRATION_WRAP else "off",
                    help="the start plan's map: the calibration-wrap correction "
                    "(default: bendmap plan's)")
    ap.add_argument("--scales", default="", help="the search's move sizes [g], comma-separated "
                    "(default: sections_oracle.SCALES_G)")
    ap.add_argument("--refine-g", type=refine_g_arg, default=VERIFY_REFINE_G,
                    help="the verifier's refine_g [g] or off (the floor's re-runs and carried "
                    "state, and the start plan's reached; default: verify_sections_plan's)")
    ap.add_argument("--step-g", type=float, default=VERIFY_STEP_G,
                    help="the verifier's step_g [g] (also the batched search's increment)")
    ap.add_argument("--n-global", type=int, default=N_GLOBAL,
                    help="the global variant's Sobol commands per step")
    ap.add_argument("--extra", choices=("none", "map", "map-both"), default="none",
                    help="the global variant also scores the map floor's tensions")
    ap.add_argument("--beam", type=int, default=1,
                    help="schedules carried per step by the history and global floors")
    ap.add_argument("--map-samples", type=int, default=65536,
                    help="Sobol samples per step of the map floor given with --extra")
    args = ap.parse_args()
    dump: dict[str, dict[str, list[float]]] = {}
    cache = default_cache_folder()
    desc = default_robot(args.sections)
    rel = with_calibration_wrap(cached_sections_release(desc, cache),
                                args.calibration_wrap == "on")
    variants = args.variants.split(",")
    scales = (tuple(float(v) for v in args.scales.split(",")) if args.scales else SCALES_G)
    print(f"{args.sections} sections, {len(desc.unit_names)} units; start plan {args.start}; "
          f"search scales {', '.join(f'{v:g}' for v in scales)} g; "
          f"verification step_g {args.step_g:g} g, refine_g {refine_label(args.refine_g)}; "
          f"global: {args.n_global} Sobol per step, extra {args.extra}; beam {args.beam}; "
          f"load average {os.getloadavg()[0]:.1f}")
    head = ["bound", "uniform-section bound", "planned", "reached (relax-insert)"]
    for v in variants:
        head += [f"floor {v}", "start from rest"] if v == "rest" else [f"floor {v}"]
    head += ["floor / bound", "CPU [s]"]
    print("| path | " + " | ".join(head) + " |")
    print("| --- " * (len(head) + 1) + "|")
    for pname in args.paths.split(","):
        path = PATHS[pname]()
        plan = get_sections_planner(args.start)(path, rel if needs_release(args.start)
                                                else rel.smap, desc)
        plan = plan.with_bound(list(sections_free_joint_bound(path, desc)))
        sm = plan.summary()
        ver = verify_sections_plan(plan, path, desc, approach="relax-insert",
                                   step_g=args.step_g, refine_g=args.refine_g)
        reached = ver.summary()
        out = [s.n_outside > 0 for s in plan.steps]
        uniform = [u for u, o in zip(sections_uniform_bound(path, desc), out, strict=True) if o]
        cells = [sm["bound_mean_rss_mm"], sum(uniform) / len(uniform), sm["mean_rss_mm"],
                 reached["reached_mean_rss_mm"]]
        dump[pname] = {"bound": [s.bound_rss_mm for s in plan.steps], "uniform": uniform,
                       "planned": [s.rss_mm for s in plan.steps],
                       "reached": [s.reached.rss_mm for s in ver.steps if s.reached]}
        extra = None
        if "global" in variants and args.extra != "none":
            sides = [False] + ([True] if args.extra == "map-both" else [])
            extra = [map_floor_from_path(rel, path, desc, n_samples=args.map_samples,
                                         both_sides=b).tensions_g for b in sides]
        c0 = time.process_time()
        floors = {}
        for v in variants:
            floors[v], _ = floor_from_plan(plan, path, desc, variant=v, scales_g=scales,
                                           step_g=args.step_g, refine_g=args.refine_g,
                                           n_global=args.n_global, extra_g=extra,
                                           beam=args.beam if v in ("history", "global")
                                           else 1)
            cells.append(floors[v].mean_rss_mm)
            dump[pname][v] = floors[v].rss_mm.tolist()
            dump[pname][f"{v} tensions"] = floors[v].tensions_g.tolist()
            if v == "rest":
                cells.append(floors[v].start_mean_rss_mm)
                dump[pname]["start from rest"] = floors[v].start_rss_mm.tolist()
        best = min(f.mean_rss_mm for f in floors.values())
        cells += [best / sm["bound_mean_rss_mm"], time.process_time() - c0]
        fell = [v for v, f in floors.items() if f.fell_back]
        print(f"| {pname} | " + " | ".join(f"{c:.2f}" for c in cells) + " |"
              + (f" (fell back: {', '.join(fell)})" if fell else ""), flush=True)
        h = len(out) // 2
        got = np.array([s.reached.rss_mm if s.reached and o else np.nan
                        for s, o in zip(ver.steps, out, strict=True)])
        print(f"  {pname} reached: steps 1-{h} / {h + 1}-{len(out)} {np.nanmean(got[:h]):.2f}"
              f" / {np.nanmean(got[h:]):.2f}", flush=True)
        for v, f in floors.items():
            halves = [np.mean(f.rss_mm[sl][np.array(out[sl])]) for sl in (slice(0, h),
                                                                           slice(h, None))]
            local = (f"; history floor inside {f.local_mean_rss_mm:.2f}"
                     if v == "global" else "")
            print(f"  {pname} floor {v}: steps 1-{h} / {h + 1}-{len(out)} "
                  f"{halves[0]:.2f} / {halves[1]:.2f}{local}; {f.n_ramps} ramps", flush=True)
        if args.json:
            args.json.write_text(json.dumps(dump))
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
