"""Benchmark: the full 12-step Algorithm 1 plan on the R = 40 mm arc.

Prints the time of the vectorised plan at M = N = 16 and M = N = 256, the literal nested-loop
Algorithm 1 (``bendmap.planning.algorithm1.algorithm1_loop``, one cell at a time with scalar
statics calls) and the ratio, and the better planners for comparison. Aims: < 50 ms (16) and
< 2 s (256). The loop at M = N = 256 would take minutes; it is timed at M = N = 32 and scaled by
the cell count (stated as an estimate). Run: ``python3 benchmarks/bench_plan.py``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.planning import arc_path  # noqa: E402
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


def main() -> None:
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
