"""The cost of rod seating in the batched twin: the rod-seating candidate calibration
(``benchmarks/data/twin_params_seating.json``, docs/twin.md) against the same parameters with
seating switched off, side by side (interleaved rounds, median of ratios).

    python3 benchmarks/bench_seating.py [--repeat 7]

Seating adds one ``exp`` over the window of loads per stick test and a factor on every rod
moment (``bendmap.twin.model.seat_factor``); with ``seat_ratio = 0`` none of it runs.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from _bench import emit, old_vs_new, row

from bendmap.twin.batch import theta_from_ramps
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import load_twin_params
from bendmap.twin.robot import TwinRobot
from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import methods_for_sweeps
from bendmap.validation.settings import ValidationSettings


def ramps_call(p, chains):
    """A call that runs one bending ramp per chain (T_l 150 .. 800 g) on the batched twin."""
    js = joint_set_from_params(p, chains)
    tl = np.linspace(150.0, 800.0, len(chains))
    start = np.column_stack([tl, tl])
    end = np.column_stack([tl, 2.2 * tl + 1500.0])
    return lambda: theta_from_ramps(js, chains, np.zeros(len(js)), start, end)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args()
    seated = load_twin_params(Path(__file__).parent / "data" / "twin_params_seating.json")
    plain = seated.with_values(seat_ratio=0.0)
    chains = [3] * 64
    t_off, t_on, r = old_vs_new(ramps_call(plain, chains), ramps_call(seated, chains), args.repeat)
    rows = [row("rod seating", "64 3-unit chains, one bending ramp each (no seating)", t_off, "s"),
            row("rod seating", "64 3-unit chains, one bending ramp each (seated)", t_on, "s",
                ratio=1.0 / r, ratio_to="no seating")]
    paper = methods_for_sweeps(None)[0]

    def run(p):
        return lambda: run_validation(TwinRobot(3, p, seed=0), paper, ValidationSettings())

    t_off, t_on, r = old_vs_new(run(plain), run(seated), max(3, args.repeat // 2))
    rows += [row("rod seating", "validation, 3 units, bend, paper method (no seating)", t_off, "s"),
             row("rod seating", "validation, 3 units, bend, paper method (seated)", t_on, "s",
                 ratio=1.0 / r, ratio_to="no seating")]
    emit(rows)


if __name__ == "__main__":
    main()
