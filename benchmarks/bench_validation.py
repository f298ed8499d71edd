"""One validation run on the digital twin: the paper's protocol (Section 3.1 grid: theta 8, 12,
16 deg x T_l 150, 400, 800 g, every unit) per robot size, with each method.

    python3 benchmarks/bench_validation.py

Times the run (commanding, ramping the twin quasi-statically and measuring) after the methods
are built (built once from the embedded reference data, timed separately).
"""

from __future__ import annotations

import time

import _bench  # noqa: F401  (puts src on sys.path)
from _bench import emit, row

from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import methods_for_sweeps, robot_for
from bendmap.validation.settings import ValidationSettings


def main() -> None:
    t0 = time.perf_counter()
    methods = methods_for_sweeps(None)
    t_build = time.perf_counter() - t0
    rows = [row("validation run", "build both methods (reference data)", t_build, "s")]
    for n in (1, 2, 3):
        for method in methods:
            robot = robot_for("twin", n, seed=0)
            t0 = time.perf_counter()
            res = run_validation(robot, method, ValidationSettings(), robot_name="twin")
            took = time.perf_counter() - t0
            trials = len(res.rows)
            rows.append(row("validation run", f"{n} unit(s), {method.name}, {trials} trials",
                            took, "s"))
            rows.append(row("validation run", f"{n} unit(s), {method.name}, per trial",
                            1e3 * took / trials, "ms"))
    emit(rows)


if __name__ == "__main__":
    main()
