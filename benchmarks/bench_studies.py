"""Benchmark of ``bendmap study montecarlo --units 3``: robots per second on a LocalCluster of
1 and 2 worker processes, the speed-up between them, and the per-robot cost by stage.

    python3 benchmarks/bench_studies.py [--robots K] [--repeat N] [--protocol paper|reduced]

Every repeat runs the same K robots (same seed) on 1 worker and on 2 workers, alternating
(interleaved repeats); the speed-up is the median of the per-repeat ratios ``t_1 / t_2``. The
rows of the two runs are checked identical (the study's determinism) before the timing is
reported. The time of 1000 robots is extrapolated from the 2-worker rate (cluster start-up
included once). The stage breakdown (sweeps, fit, validation, plan) is the median over robots
of the times each robot records (``time_<stage>_s`` in rows.csv).
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time

import _bench  # noqa: F401  (puts src on sys.path)
from _bench import emit, row

from bendmap.studies.montecarlo import STAGES, MonteCarloConfig
from bendmap.studies.protocol import PAPER_PROTOCOL, REDUCED_PROTOCOL
from bendmap.studies.study import montecarlo_study


def _run(config: MonteCarloConfig, workers: int) -> tuple[float, dict]:
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        doc = montecarlo_study(config, d, workers=workers, progress=False, figures=False)
        dt = time.perf_counter() - t0
        with open(f"{d}/rows.csv", encoding="utf-8") as fh:
            rows = [line.split(",") for line in fh.read().splitlines()]
    head = rows[0]
    keep = [i for i, c in enumerate(head) if not c.startswith("time_")]
    doc["_rows"] = [[r[i] for i in keep] for r in rows[1:]]
    doc["_times"] = {s: [float(r[head.index(f"time_{s}_s")]) for r in rows[1:]] for s in STAGES}
    return dt, doc


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=12)
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--protocol", choices=("paper", "reduced"), default="paper")
    a = ap.parse_args()
    proto = PAPER_PROTOCOL if a.protocol == "paper" else REDUCED_PROTOCOL
    config = MonteCarloConfig(n_units=3, robots=a.robots, seed=1, protocol=proto)
    t1s, t2s, ratios, times = [], [], [], {s: [] for s in STAGES}
    for _ in range(a.repeat):
        t1, d1 = _run(config, 1)
        t2, d2 = _run(config, 2)
        if d1["_rows"] != d2["_rows"]:
            raise SystemExit("1 and 2 workers gave different rows: the study is not deterministic")
        t1s.append(t1)
        t2s.append(t2)
        ratios.append(t1 / t2)
        for s in STAGES:
            times[s] += [v for v in d1["_times"][s] + d2["_times"][s] if math.isfinite(v)]
    t1, t2 = statistics.median(t1s), statistics.median(t2s)
    name = f"study montecarlo --units 3 ({a.protocol}, {a.robots} robots)"
    rows = [row(name, "1 worker", t1, "s"),
            row(name, "2 workers", t2, "s", ratio=statistics.median(ratios),
                ratio_to="speed-up over 1 worker"),
            row(name, "robots per minute, 1 worker", 60 * a.robots / t1, "robots/min"),
            row(name, "robots per minute, 2 workers", 60 * a.robots / t2, "robots/min"),
            row(name, "1000 robots on 2 workers (extrapolated)", 1000 * t2 / a.robots / 60, "min"),
            row(name, "ok robots", d1["summary"]["ok"], "robots")]
    for s in STAGES:
        if times[s]:
            rows.append(row(name, f"per robot: {s} (median)", statistics.median(times[s]), "s"))
    emit(rows)


if __name__ == "__main__":
    main()
