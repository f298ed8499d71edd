"""Validation accuracy on the digital twin: both methods, both protocols, several seeds.

Prints (Markdown) the mean abs. and % errors of the paper's and bendmap's method for 1, 2 and
3 units on the bending and the mixed-direction protocol, averaged over seeds, beside the
published averages, plus the model-error floor (noise-free twin, maps from noise-free sweeps),
and, with ``--scales``, how the paper method's error grows with the twin's scatter/noise scale
(maps rebuilt from sweeps simulated at the same scale). The validation twins are reassembled
chains (:data:`~bendmap.twin.noise.REASSEMBLED_NOISE`, what ``bendmap validate --robot twin``
draws); the sweeps have the default noise (the calibrated assembly itself).

    python3 benchmarks/validation_accuracy.py                 # embedded reference, 5 seeds
    python3 benchmarks/validation_accuracy.py --seeds 0 1 2 --scales 0.5 1 2 3
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap.published import PUBLISHED_VALIDATION
from bendmap.validation.protocol import run_validation
from bendmap.validation.runs import methods_for_sweeps
from bendmap.validation.settings import ValidationSettings


def _run(methods, sizes, approaches, seeds, noise):
    from bendmap.twin.robot import TwinRobot

    out = {}
    for n in sizes:
        for ap in approaches:
            for m in methods:
                summ = []
                for seed in seeds:
                    r = run_validation(TwinRobot(n, noise=noise, seed=seed), m,
                                       ValidationSettings(approach=ap))
                    summ.append(r.summary())
                out[(n, ap, m.name)] = {
                    k: float(np.mean([s[k] for s in summ]))
                    for k in ("mean_abs_error_deg", "mean_pct_error", "std_pct_error")}
                out[(n, ap, m.name)]["sd_over_seeds_pct"] = float(
                    np.std([s["mean_pct_error"] for s in summ], ddof=1)) if len(summ) > 1 else 0.0
    return out


def _table(title, res):
    print(f"\n### {title}\n")
    print("| n | approach | method | mean abs. error [deg] | mean % error | std % error "
          "| sd of mean % over seeds | published abs. [deg] / % |")
    print("| ---: | --- | --- | ---: | ---: | ---: | ---: | ---: |")
    for (n, ap, name), v in sorted(res.items()):
        pub = PUBLISHED_VALIDATION[n]
        print(f"| {n} | {ap} | {name} | {v['mean_abs_error_deg']:.2f} | "
              f"{v['mean_pct_error']:.1f} | {v['std_pct_error']:.1f} | "
              f"{v['sd_over_seeds_pct']:.1f} | {pub['mean_abs_error_deg']} / "
              f"{pub['mean_pct_error']} |")


def main() -> None:
    from bendmap.twin.generate import sweeps_from_twin
    from bendmap.twin.noise import DEFAULT_NOISE, NOISE_FREE, REASSEMBLED_NOISE

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--scales", type=float, nargs="*", default=[])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--only-scales", action="store_true",
                    help="skip the reference and floor tables")
    args = ap.parse_args()
    t0 = time.perf_counter()
    for scale in args.scales:
        sweeps = sweeps_from_twin(noise=DEFAULT_NOISE.scaled(scale), sizes=tuple(args.sizes))
        ms = methods_for_sweeps(sweeps)
        _table(f"Scatter and noise x {scale:g} (sweeps and twin), seeds {args.seeds}",
               _run(ms, args.sizes, ("bend",), args.seeds, REASSEMBLED_NOISE.scaled(scale)))
    if args.only_scales:
        return
    methods = methods_for_sweeps(None)
    _table(f"Embedded reference maps, reassembled validation twins, seeds {args.seeds}",
           _run(methods, args.sizes, ("bend", "mixed", "sequence"), args.seeds,
                REASSEMBLED_NOISE))
    _, plain = methods_for_sweeps(None, recentre=False)
    _table(f"bendmap without re-centring, reassembled validation twins, seeds {args.seeds}",
           {(n, ap, "bendmap (no re-centring)"): v for (n, ap, _), v in _run(
               (plain,), args.sizes, ("mixed", "sequence"), args.seeds,
               REASSEMBLED_NOISE).items()})
    clean = methods_for_sweeps(sweeps_from_twin(noise=NOISE_FREE, sizes=tuple(args.sizes)))
    _table("Model-error floor: noise-free twin, maps from noise-free sweeps",
           _run(clean, args.sizes, ("bend", "mixed"), [0], NOISE_FREE))
    _table("Embedded reference maps (noisy sweeps), noise-free twin",
           _run(methods, args.sizes, ("bend", "mixed"), [0], NOISE_FREE))
    print(f"\n(total {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
