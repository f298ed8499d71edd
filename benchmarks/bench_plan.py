"""Benchmark: the full 12-step Algorithm 1 plan on the R = 40 mm arc.

Prints the time of the vectorised plan at M = N = 16 and M = N = 256, the literal nested-loop
Algorithm 1 (``bendmap.planning.algorithm1.algorithm1_loop``, one cell at a time with scalar
statics calls) and the ratio, and the better planners for comparison. Aims: < 50 ms (16) and
< 2 s (256). The loop at M = N = 256 would take minutes; it is timed at M = N = 32 and scaled by
the cell count (stated as an estimate). Run: ``python3 benchmarks/bench_plan.py``.

``python3 benchmarks/bench_plan.py --reached`` prints instead, on five 57.5 mm paths, every
planner's mean ``rss_mm`` over steps 4-12 planned / reached on the twin (its own execution,
``plan.info["approach"]``) and the free-joint bound (docs/planning.md, "Results").
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.planning import arc_path, s_curve_path  # noqa: E402
from bendmap.planning.algorithm1 import algorithm1, algorithm1_loop  # noqa: E402
from bendmap.planning.registry import get_planner, planner_names  # noqa: E402
from bendmap.reference import reference_map  # noqa: E402


def best_time(fn, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def _arc_57(radius_mm: float):
    """An arc of the 3-unit robot's 57.5 mm length."""
    return arc_path(radius_mm, math.degrees(57.5 / radius_mm))


#: The paths of the reached table (the paper's arc, and 57.5 mm arcs and an S-curve).
REACHED_PATHS = {"arc R = 40 mm, 82.3 deg": lambda: arc_path(40, 82.3),
                 "arc R = 25 mm": lambda: _arc_57(25), "arc R = 60 mm": lambda: _arc_57(60),
                 "arc R = 120 mm": lambda: _arc_57(120),
                 "S-curve R = 40 mm, +-41.2 deg": lambda: s_curve_path(40, 41.2)}
REACHED_PLANNERS = ("algorithm1", "actuator", "actuator-smooth", "monotone")


def reached_table() -> None:
    from bendmap.planning.bound import free_joint_bound
    from bendmap.planning.verify import verify_plan
    from bendmap.twin.robot import TwinRobot

    smap = reference_map()
    print("| path | " + " | ".join(REACHED_PLANNERS) + " | free-joint bound |")
    print("| --- |" + " --- |" * (len(REACHED_PLANNERS) + 1))
    for label, make in REACHED_PATHS.items():
        path = make()
        cells = []
        for name in REACHED_PLANNERS:
            plan = get_planner(name)(path, smap)
            reached = verify_plan(plan, path, TwinRobot).summary(4)["reached_rss_mean_mm"]
            cells.append(f"{plan.summary(4)['rss_mean_mm']:.2f} / {reached:.2f}")
        bound = free_joint_bound(path).summary(4)["rss_mean_mm"]
        print(f"| {label} | " + " | ".join(cells) + f" | {bound:.2f} |", flush=True)


def main() -> None:
    if "--reached" in sys.argv[1:]:
        reached_table()
        return
    t0 = time.perf_counter()
    smap = reference_map()
    print(f"reference map fit (once): {time.perf_counter() - t0:.2f} s")
    arc = arc_path(40, 82.3)
    t16 = best_time(lambda: algorithm1(arc, smap, m=16, n=16), 20)
    t256 = best_time(lambda: algorithm1(arc, smap, m=256, n=256), 3)
    loop16 = best_time(lambda: algorithm1_loop(arc, smap, m=16, n=16), 2)
    loop32 = best_time(lambda: algorithm1_loop(arc, smap, m=32, n=32), 1)
    loop256_est = loop32 * (257 * 257) / (33 * 33)
    print(f"algorithm1 vectorised, M = N = 16 : {1e3 * t16:8.1f} ms   (aim < 50 ms)")
    print(f"algorithm1 vectorised, M = N = 256: {1e3 * t256:8.1f} ms   (aim < 2000 ms)")
    print(f"algorithm1 nested loop, M = N = 16: {1e3 * loop16:8.1f} ms   ratio {loop16 / t16:6.0f}x")
    print(f"algorithm1 nested loop, M = N = 32: {1e3 * loop32:8.1f} ms")
    print(f"algorithm1 nested loop, M = N = 256 (estimated from 32 by cell count): "
          f"{loop256_est:.0f} s   ratio {loop256_est / t256:6.0f}x")
    for name in planner_names():
        planner = get_planner(name)
        t = best_time(lambda p=planner: p(arc, smap), 3)
        summ = planner(arc, smap).summary(4)
        print(f"planner {name:16s}: {1e3 * t:8.1f} ms, rss over steps 4-12 mean "
              f"{summ['rss_mean_mm']:.2f} mm, max {summ['rss_max_mm']:.2f} mm")


if __name__ == "__main__":
    main()
