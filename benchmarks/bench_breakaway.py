"""The cost of break-loose friction in the twin: its smaller treads mean more slip events.

The shipped twin (the break-loose + seating fit, ``benchmarks/data/twin_params_breakaway_seating.json``,
docs/twin.md) against the same parameters with break-loose friction switched off
(``breakaway_ratio = 1``: the same joints, the treads of ``kinetic_ratio`` alone) and against the
twin shipped before (``benchmarks/data/twin_params_previous.json``), side by side
(interleaved rounds, median of the same-round ratios), on the numpy path of the batched twin
and on the compiled one (numba), plus a validation run.

    python3 benchmarks/bench_breakaway.py [--repeat 7]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from _bench import emit, old_vs_new, row
from bench_seating import ramps_call

from bendmap.twin.params import load_twin_params, shipped_twin_params
from bendmap.twin.robot import TwinRobot
from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import methods_for_sweeps
from bendmap.validation.settings import ValidationSettings


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    cand = shipped_twin_params()
    prev = load_twin_params(Path(__file__).parent / "data" / "twin_params_previous.json")
    sets = {"previous": prev, "break-loose off": cand.with_values(breakaway_ratio=1.0)}
    chains = [3] * 64
    paper = methods_for_sweeps(None)[0]
    rows = []
    for kernel in ("numpy", "numba"):
        os.environ["BENDMAP_KERNEL"] = kernel
        for name, ref in sets.items():
            t_ref, t_c, r = old_vs_new(ramps_call(ref, chains), ramps_call(cand, chains), args.repeat)
            rows += [row("break-loose", f"64 3-unit bending ramps, {kernel}: {name}", t_ref, "s"),
                     row("break-loose", f"64 3-unit bending ramps, {kernel}: shipped", t_c, "s",
                         ratio=1.0 / r, ratio_to=name)]

        def run(p):
            return lambda: run_validation(TwinRobot(3, p, seed=0), paper, ValidationSettings())

        ref = sets["previous"]
        t_ref, t_c, r = old_vs_new(run(ref), run(cand), max(3, args.repeat // 2))
        rows += [row("break-loose", f"validation, 3 units, bend, paper method, {kernel}: "
                     "previous", t_ref, "s"),
                 row("break-loose", f"validation, 3 units, bend, paper method, {kernel}: "
                     "shipped", t_c, "s", ratio=1.0 / r, ratio_to="previous")]
    emit(rows)


if __name__ == "__main__":
    main()
