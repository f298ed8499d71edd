"""The analogues of Tables 4-6 on the digital twin, both methods, bending and mixed protocol.

Writes Markdown to stdout (docs/validation_tables.md is this script's output):

    python3 benchmarks/validation_tables.py --seed 0 > docs/validation_tables.md
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.validation.runs import demo_report, demo_validation


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    t0 = time.perf_counter()
    results = demo_validation(seed=args.seed, approaches=("bend", "mixed", "sequence"))
    print("# Validation tables on the digital twin (generated)\n")
    print(f"Written by `python3 benchmarks/validation_tables.py --seed {args.seed}`: the "
          "paper's protocol (theta 8/12/16 deg x T_l 150/400/800 g) on the twin, a reassembled "
          "chain (default trial scatter and sensor noise plus the assembly scatter, "
          f"`REASSEMBLED_NOISE`; seed {args.seed}), maps from the embedded reference sweeps. "
          "`bend`: the paper's protocol; `mixed`: every point also "
          "approached by releasing from 3 deg above; `sequence`: 8, 12, 16, 12, 8 deg in one "
          "trial per unit and T_l. See docs/validation.md.\n")
    print(demo_report(results))
    print(f"\n(generated in {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
