"""Helpers shared by the benchmark scripts: timing and the result rows that run_all.py collects.

A benchmark script calls :func:`emit` with its rows; run as a script it prints them as a table,
and under ``run_all.py`` (environment variable ``BENDMAP_BENCH_JSON`` set to a file) it also
appends them there as JSON lines, so that one combined table can be printed.
"""

from __future__ import annotations

import json
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

SRC = Path(__file__).resolve().parents[1] / "src"
if str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))


def refine_g_arg(text: str) -> float | None:
    """An argparse ``type`` for the multi-section twin's ``--refine-g`` style options: a
    sub-increment > 0 [gf], or ``off`` / ``none`` (None: not refined)."""
    import argparse

    if text.lower() in ("off", "none"):
        return None
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0:
        raise argparse.ArgumentTypeError(f"refine_g must be > 0 or 'off', got {text!r}")
    return value


def add_verification_args(ap: Any) -> None:
    """``--refine-g G|off`` and ``--step-g G``: the multi-section twin's increments when a plan
    is verified (defaults: :data:`~bendmap.planning.sections_verify.VERIFY_REFINE_G` and
    :data:`~bendmap.planning.sections_verify.VERIFY_STEP_G`, the verifier's own)."""
    from bendmap.planning.sections_verify import VERIFY_REFINE_G, VERIFY_STEP_G

    ap.add_argument("--refine-g", type=refine_g_arg, default=VERIFY_REFINE_G,
                    help="verification's sub-increment for an increment in which a joint slips "
                    "[g], or off (verify_sections_plan's refine_g; default: its default)")
    ap.add_argument("--step-g", type=float, default=VERIFY_STEP_G,
                    help="verification's largest tension increment [g] (default: its default)")


def best_time_s(fn: Callable[[], object], *, repeat: int = 5, number: int = 1) -> float:
    """Best wall time of ``number`` calls of ``fn`` over ``repeat`` rounds, per call [s]."""
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        best = min(best, (time.perf_counter() - t0) / number)
    return best


def interleaved_times_s(fns: dict[str, Callable[[], object]], *, rounds: int = 7,
                        number: int = 1) -> dict[str, list[float]]:
    """Per-call wall time [s] of each function in each of ``rounds`` rounds, the functions
    interleaved within a round (so that a load change on a shared machine hits them all)."""
    out: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            for _ in range(number):
                fn()
            out[name].append((time.perf_counter() - t0) / number)
    return out


def median_ratio(times: dict[str, list[float]], num: str, den: str) -> float:
    """Median over the rounds of ``times[num] / times[den]`` (same-round ratios)."""
    r = sorted(a / b for a, b in zip(times[num], times[den], strict=True))
    k = len(r) // 2
    return r[k] if len(r) % 2 else 0.5 * (r[k - 1] + r[k])


def old_vs_new(old: Callable[[], object], new: Callable[[], object], repeat: int
               ) -> tuple[float, float, float]:
    """Median old time, median new time [s] and the median of the same-round ratios old/new,
    the two interleaved in each of ``repeat`` rounds (:func:`interleaved_times_s`)."""
    times = interleaved_times_s({"old": old, "new": new}, rounds=repeat)
    return median(times["old"]), median(times["new"]), median_ratio(times, "old", "new")


def median(values: list[float]) -> float:
    """Median of a list of timings."""
    r = sorted(values)
    k = len(r) // 2
    return r[k] if len(r) % 2 else 0.5 * (r[k - 1] + r[k])


def row(benchmark: str, case: str, value: float, unit: str, *, ratio: float | None = None,
        ratio_to: str = "") -> dict[str, object]:
    """One result: ``value`` in ``unit``; ``ratio`` = this / reference (named ``ratio_to``)."""
    return {"benchmark": benchmark, "case": case, "value": value, "unit": unit,
            "ratio": ratio, "ratio_to": ratio_to}


def format_rows(rows: list[dict[str, object]]) -> str:
    """Rows as an aligned text table."""
    head = ("benchmark", "case", "value", "unit", "ratio")
    cells = [head]
    for r in rows:
        ratio = "" if r["ratio"] is None else f"{r['ratio']:.2f}x {r['ratio_to']}"
        cells.append((str(r["benchmark"]), str(r["case"]), f"{r['value']:.4g}", str(r["unit"]),
                      ratio))
    widths = [max(len(c[i]) for c in cells) for i in range(len(head))]
    return "\n".join("  ".join(c[i].ljust(widths[i]) for i in range(len(head))).rstrip()
                     for c in cells)


def emit(rows: list[dict[str, object]]) -> None:
    """Print the rows; append them to ``$BENDMAP_BENCH_JSON`` when set (run_all.py)."""
    print(format_rows(rows))
    target = os.environ.get("BENDMAP_BENCH_JSON")
    if target:
        with open(target, "a", encoding="utf-8") as fh:
            for r in rows:
                fh.write(json.dumps(r) + "\n")
