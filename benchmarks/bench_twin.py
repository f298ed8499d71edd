"""Benchmark of the digital twin: full reference dataset generation (target < 5 s).

    python3 benchmarks/bench_twin.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.twin.calibrate import error_table  # noqa: E402
from bendmap.twin.generate import reference_sweeps_text, sweeps_from_twin  # noqa: E402
from bendmap.twin.params import shipped_twin_params  # noqa: E402


def _best(fn, repeat=3):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    p = shipped_twin_params()
    t_sim, sw = _best(lambda: sweeps_from_twin(p))
    t_txt, text = _best(reference_sweeps_text)
    t_err, _ = _best(lambda: error_table(p))
    print(f"reference dataset: {len(sw)} rows, {len(text.encode()) / 1e6:.2f} MB")
    print(f"simulate (21 sweeps, 1 g steps):       {t_sim:6.3f} s")
    print(f"simulate + CSV text (shipped file):    {t_txt:6.3f} s   (target < 5 s: "
          f"{'ok' if t_txt < 5 else 'TOO SLOW'}, {5 / t_txt:.1f}x margin)")
    print(f"calibration error table (Tables 1-6):  {t_err * 1e3:6.1f} ms")


if __name__ == "__main__":
    main()
