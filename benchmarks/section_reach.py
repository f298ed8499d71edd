"""Is 1.5x the free-joint bound reachable (issue 13)? The bounds and the map's global floor per
path and per depth, beside 1.5x the free-joint bound.

    OMP_NUM_THREADS=1 python benchmarks/section_reach.py [--paths transoral,arc60,arc100,s100]
        [--samples 1024,8192,65536] [--refine 256] [--sides one,both] [--warm off,on] [--seed 0]
        [--json OUT.json]

Mean ``rss_mm`` [mm] over the steps with a unit outside, then over steps 1-24 | 25-48 (the first
and second half of the 48 quarter-unit steps). ``free-joint``: :func:`sections_free_joint_bound`;
``uniform``: :func:`sections_uniform_bound` (one angle per section); ``map floor N one|both``:
:func:`map_floor_from_path` with N scrambled Sobol samples per step, ``--refine`` of them
(half the best, half the best of each block of the sequence) refined by batched LM (``warm``:
the previous step's floor also tried), in the planners' box (``one``) or with both-sides bending (``both``);
``raw``: the best sample alone; ``envelope one|both``: the per-step lowest of the runs in that
box (the planners' box lies inside the both-sides one, so ``both`` takes the ``one`` runs too).
The map is the one ``bendmap plan --sections 4`` plans with
(fitted from twin sweeps once and cached, the calibration wrap on).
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
from bench_plan_sections import PATHS  # noqa: E402

from bendmap.planning.sections_bound import (  # noqa: E402
    sections_free_joint_bound,
    sections_uniform_bound,
)
from bendmap.planning.sections_insertion import sections_insertion_steps  # noqa: E402
from bendmap.planning.sections_map_floor import N_REFINE, map_floor_from_path  # noqa: E402
from bendmap.planning.sections_registry import (  # noqa: E402
    cached_sections_release,
    default_cache_folder,
    with_calibration_wrap,
)
from bendmap.robot import default_robot  # noqa: E402


def split(values: np.ndarray, out: np.ndarray) -> str:
    """``mean (first half | second half)`` over the steps with a unit outside."""
    h = len(values) // 2
    parts = [np.mean(values[sl][out[sl]]) for sl in (slice(None), slice(0, h), slice(h, None))]
    return f"{parts[0]:.2f} ({parts[1]:.2f} / {parts[2]:.2f})"


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--paths", default=",".join(PATHS))
    ap.add_argument("--samples", default="1024,8192,65536",
                    help="Sobol samples per step, powers of two, comma-separated")
    ap.add_argument("--refine", type=int, default=N_REFINE, help="best samples refined by LM")
    ap.add_argument("--sides", default="one,both", help="one (the planners' box), both")
    ap.add_argument("--warm", default="off",
                    help="off, on or off,on: also try the previous step's floor at every step")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--sections", type=int, default=4)
    ap.add_argument("--json", type=Path, help="also write every step's figures here")
    args = ap.parse_args()
    desc = default_robot(args.sections)
    cache = default_cache_folder()
    rel = with_calibration_wrap(cached_sections_release(desc, cache), True)
    counts = [int(v) for v in args.samples.split(",")]
    sides = args.sides.split(",")
    print(f"{args.sections} sections, {len(desc.unit_names)} units; Sobol seed {args.seed}; "
          f"refine {args.refine}; warm {args.warm}; "
          f"load average {os.getloadavg()[0]:.1f}")
    print("mean rss_mm (steps 1-24 / 25-48) [mm]")
    dump: dict[str, dict[str, list[float]]] = {}
    for pname in args.paths.split(","):
        path = PATHS[pname]()
        out = np.array([st.n_outside > 0 for st in sections_insertion_steps(path, desc)])
        bound = np.array(sections_free_joint_bound(path, desc))
        uniform = np.array(sections_uniform_bound(path, desc))
        dump[pname] = {"free-joint": bound.tolist(), "uniform": uniform.tolist()}
        print(f"| {pname} | free-joint | {split(bound, out)} | 1.5x {split(1.5 * bound, out)} |")
        print(f"| {pname} | uniform | {split(uniform, out)} | "
              f"{np.mean(uniform[out]) / np.mean(bound[out]):.2f}x |")
        runs: dict[str, list[np.ndarray]] = {side: [] for side in sides}
        for side in sides:
            for warm, n in ((w, n) for w in args.warm.split(",") for n in counts):
                c0 = time.process_time()
                f = map_floor_from_path(rel, path, desc, n_samples=n, n_refine=args.refine,
                                        both_sides=side == "both", seed=args.seed,
                                        warm=warm == "on")
                cpu = time.process_time() - c0
                runs[side].append(f.rss_mm)
                name = f"{n} {side}" + (" warm" if warm == "on" else "")
                dump[pname][f"map {name}"] = f.rss_mm.tolist()
                dump[pname][f"map {name} tensions"] = f.tensions_g.tolist()
                print(f"| {pname} | map floor {name} | {split(f.rss_mm, out)} | "
                      f"{f.mean_rss_mm / np.mean(bound[out]):.2f}x | raw "
                      f"{split(f.sample_rss_mm, out)} | CPU {cpu:.1f} s |", flush=True)
        # the per-step lowest of the runs: one-side runs are in the both-sides box too
        for side in sides:
            inside = [r for sd in sides if sd == side or side == "both" for r in runs[sd]]
            env = np.min(inside, axis=0)
            dump[pname][f"envelope {side}"] = env.tolist()
            print(f"| {pname} | map floor envelope {side} | {split(env, out)} | "
                  f"{np.mean(env[out]) / np.mean(bound[out]):.2f}x | the per-step lowest of "
                  f"{len(inside)} runs |", flush=True)
        if args.json:
            args.json.write_text(json.dumps(dump))
    print(f"load average at the end {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
