"""Multi-section planning (issue 13): every planner, planned and reached on the twin, against
the free-joint bound, with its planning time; and how planning time grows with the sections.

    python benchmarks/bench_plan_sections.py [--sections 4] [--paths transoral,arc60,arc100,s100]
    python benchmarks/bench_plan_sections.py --scaling 1,2,4,8 [--planners sections-ftl,...]

The maps are fitted from twin sweeps once and cached in ``bendmap plan``'s cache
(``BENDMAP_CACHE``, else ``XDG_CACHE_HOME``, else ``~/.cache``).
The default T_l levels stop at 5 kg (``robot.MAX_DEFAULT_LEVEL_G``), so 8 sections fit too. Planning
time is one run per planner and path: wall time and CPU time of this process (the planner
alone, single-threaded: run with ``OMP_NUM_THREADS=1``). "reached" is the twin's mean rss
with each approach of :func:`verify_sections_plan` (direct / auto / relax / relax-insert;
``--approaches`` a subset, "-" for the others); "own" is the one the planner planned for
(``plan.info["approach"]``, else auto: what ``bendmap plan`` reports). ``--refine-g G|off``,
``--step-g G``: the verification's ``refine_g`` and ``step_g`` (default: :data:`VERIFY_REFINE_G`,
:data:`VERIFY_STEP_G`); the last column is the CPU seconds of one verification.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))

from _bench import add_verification_args  # noqa: E402

from bendmap.planning.paths import arc_path, read_path_csv, s_curve_path  # noqa: E402
from bendmap.planning.sections_bound import sections_free_joint_bound  # noqa: E402
from bendmap.planning.sections_registry import (  # noqa: E402
    PLANNING_CALIBRATION_WRAP,
    SECTIONS_PLANNERS,
    cached_sections_release,
    default_cache_folder,
    get_sections_planner,
    needs_release,
    with_calibration_wrap,
)
from bendmap.planning.sections_verify import (  # noqa: E402
    APPROACHES,
    verify_sections_plan,
)
from bendmap.robot import default_robot  # noqa: E402

PATHS = {
    "transoral": lambda: read_path_csv(HERE.parent / "examples" / "transoral_path.csv"),
    "arc60": lambda: arc_path(60, 210),
    "arc100": lambda: arc_path(100, 126),
    "s100": lambda: s_curve_path(100, 62),
}
#: The scaling run's path: long enough for 24 units (454 mm), gentle enough for every robot.
SCALING_PATH = (200.0, 130.0)


def timed_plan(name, path, smap, desc, **options):
    """The plan and its CPU seconds (its ``plan_seconds`` is the wall time); ``smap`` is a
    :class:`SectionsRelease` (its ``smap`` is given to the map-only planners); ``options`` go
    to ``sections-history``."""
    c0 = time.process_time()
    kw = options if name == "sections-history" else {}
    plan = get_sections_planner(name)(path, smap if needs_release(name) else smap.smap, desc,
                                      **kw)
    return plan, time.process_time() - c0


def _mean(v):
    v = [x for x in v if math.isfinite(x)]
    return sum(v) / len(v) if v else math.nan


def depth_split(plan, first=24):
    """Mean reached rss [mm] over the steps with a unit outside up to step ``first`` and after."""
    rows = [(s.step, s.reached.rss_mm) for s in plan.steps if s.n_outside]
    return (_mean([r for k, r in rows if k <= first]), _mean([r for k, r in rows if k > first]))


def history_options(args):
    """The opt-in options of ``sections-history`` the command line sets."""
    out: dict[str, float | int | str] = ({"onset_shift": args.onset_shift,
                                          "shift_sides": args.shift_sides}
                                         if args.onset_shift else {})
    if args.n_sub:
        out["n_sub"] = args.n_sub
    if args.seed:
        out["seed"] = args.seed
    return out


def refine_label(refine_g):
    return "off" if refine_g is None else f"{refine_g:g} g"


def planners_table(args, cache):
    desc = default_robot(args.sections)
    smap = with_calibration_wrap(cached_sections_release(desc, cache),
                                     args.calibration_wrap == "on")
    print(f"{args.sections} sections, {len(desc.unit_names)} units"
          + f", calibration_wrap {args.calibration_wrap}"
          + (f", onset_shift {args.onset_shift:g} ({args.shift_sides})" if args.onset_shift
             else "")
          + (f", n_sub {args.n_sub}" if args.n_sub else "")
          + (f", seed {args.seed}" if args.seed else "")
          + f"; verification step_g {args.step_g:g} g, refine_g {refine_label(args.refine_g)}"
          + f"; load average {os.getloadavg()[0]:.1f}")
    wanted = APPROACHES if args.approaches == "all" else tuple(args.approaches.split(","))
    print("| path | planner | planned | reached " + " / ".join(APPROACHES)
          + " | reached (own) | own, steps 1-24 / 25-48 | free-joint bound | plan wall [s] | "
          "plan CPU [s] | verify CPU per approach [s] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for pname in args.paths.split(","):
        path = PATHS[pname]()
        bound = sections_free_joint_bound(path, desc)
        for name in args.planners.split(","):
            plan, cpu = timed_plan(name, path, smap, desc, **history_options(args))
            plan = plan.with_bound(list(bound))
            own = str(plan.info.get("approach", "auto"))
            c0 = time.process_time()
            verified = {a: verify_sections_plan(plan, path, desc, approach=a,
                                                step_g=args.step_g, refine_g=args.refine_g)
                        for a in APPROACHES if a in wanted or a == own}
            v_cpu = (time.process_time() - c0) / len(verified)
            reached = {a: v.summary()["reached_mean_rss_mm"] for a, v in verified.items()}
            sm = plan.summary()
            split = " / ".join(f"{v:.2f}" for v in depth_split(verified[own]))
            print(f"| {pname} | {name} | {sm['mean_rss_mm']:.2f} | "
                  + " / ".join(f"{reached[a]:.2f}" if a in reached else "-" for a in APPROACHES)
                  + f" | {reached[own]:.2f} ({own}) | {split} | {sm['bound_mean_rss_mm']:.2f} | "
                  f"{sm['plan_seconds']:.1f} | {cpu:.1f} | {v_cpu:.1f} |", flush=True)
    print(f"load average at the end {os.getloadavg()[0]:.1f}")


def scaling_table(args, cache):
    sizes = [int(v) for v in args.scaling.split(",")]
    path = arc_path(*SCALING_PATH)
    names = args.planners.split(",")
    cpu: dict[str, list[float]] = {n: [] for n in names}
    print(f"arc R = {SCALING_PATH[0]:g} mm, {SCALING_PATH[1]:g} deg; quarter-unit steps")
    print("| sections | units | steps | " + " | ".join(f"{n} planned / wall / CPU [s]"
                                                    for n in names) + " |")
    print("| --- | --- | --- | " + " | ".join("---" for _ in names) + " |")
    for s in sizes:
        desc = default_robot(s)
        smap = with_calibration_wrap(cached_sections_release(desc, cache),
                                     args.calibration_wrap == "on")
        cells = []
        for name in names:
            plan, c = timed_plan(name, path, smap, desc, **history_options(args))
            cpu[name].append(c)
            cells.append(f"{plan.summary()['mean_rss_mm']:.2f} / {plan.plan_seconds:.1f} / {c:.1f}")
        print(f"| {s} | {3 * s} | {len(plan.steps)} | " + " | ".join(cells) + " |", flush=True)
    for name in names:  # least-squares slope of log(CPU time) against log(sections)
        xs, ys = [math.log(v) for v in sizes], [math.log(v) for v in cpu[name]]
        mx, my = _mean(xs), _mean(ys)
        slope = sum((x - mx) * (y - my) for x, y in zip(xs, ys, strict=True)) / sum((x - mx) ** 2 for x in xs)
        print(f"{name}: CPU time ~ S^{slope:.2f} over S = {args.scaling}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sections", type=int, default=4)
    ap.add_argument("--paths", default=",".join(PATHS))
    ap.add_argument("--planners", default=",".join(p for p in SECTIONS_PLANNERS if p != "straight"))
    ap.add_argument("--scaling", default="", help="comma-separated section counts: time table")
    ap.add_argument("--calibration-wrap", choices=("on", "off"),
                    default="on" if PLANNING_CALIBRATION_WRAP else "off",
                    help="the composed map's calibration-wrap correction (statics.section_wrap; "
                    "default: bendmap plan's)")
    ap.add_argument("--onset-shift", type=float, default=0.0,
                    help="sections-history's opt-in onset_shift (deep steps scored at the map "
                    "with every joint slipping earlier and later by this fraction)")
    ap.add_argument("--shift-sides", choices=("both", "earlier"), default="both",
                    help="with --onset-shift: score on both shifted maps or only the earlier one")
    ap.add_argument("--seed", type=int, default=0,
                    help="sections-history's seed (its random moves and its sections-ftl seed)")
    ap.add_argument("--n-sub", type=int, default=0,
                    help="sections-history's sub-steps per ramp (default: the planner's, 8)")
    add_verification_args(ap)
    ap.add_argument("--approaches", default="all",
                    help="comma-separated approaches to verify with (the planner's own always; "
                    "default all)")
    args = ap.parse_args()
    cache = default_cache_folder()
    if args.scaling:
        scaling_table(args, cache)
    else:
        planners_table(args, cache)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
