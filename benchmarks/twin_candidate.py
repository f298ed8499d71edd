"""A twin calibration measured against every number the paper gives for it (issue 14 item 4):
the shipped parameters beside candidate parameter files (``benchmarks/data/twin_params_*.json``;
``twin_params_previous.json`` is the twin shipped before the break-loose re-calibration).

For each parameter set (Markdown tables to stdout):

- Tables 1-7 on the twin: T_s relative RMS [%] (and theta after bending RMS for 1-3), as the
  calibration scores them (:func:`bendmap.twin.calibrate.error_table`);
- the stick-slip treads at the paper's 9 one-unit validation points (T_l 150 / 400 / 800 g x
  theta 8 / 12 / 16 deg): the height [deg] of the tread of the bending staircase (1 g ramp,
  noise free, event by event) that holds the angle;
- the map of the paper's method fitted to the set's own reference sweeps (the reference
  dataset regenerated from these parameters, seed 20250630): its Tables 4-6 T_s relative RMS
  [%] and the 1-unit error by T_l;
- the paper's method validated on the set's twin (bend protocol; by default the shipped
  arrangement: reference sweeps with the default noise, the calibrated assembly itself, and
  validation twins reassembled, :data:`~bendmap.twin.noise.REASSEMBLED_NOISE`): mean % error
  over ``--seeds`` per size, beside the published 2.7 / 6.6 / 5.3 %.

    python3 benchmarks/twin_candidate.py [--params FILE ...] [--seeds 0 1 2 3 4] [--sizes 1 2 3]
                                         [--no-shipped] [--no-validation] [--bendmap]
                                         [--noise-scales F ...] [--sweep-seeds S ...]
                                         [--noise FILE] [--reference-noise FILE] [--per-seed]
                                         [--assembly-scan SD ...]

``--bendmap`` adds bendmap's method (the CLI default: hysteresis map, re-centring) on the
bend, mixed and sequence protocols, built from the same regenerated sweeps: what shipping the
set would move elsewhere. ``--noise-scales`` validates the same map on twins whose trial
scatter and sensor noise are scaled (``NoiseModel.scaled``), the map kept;
``--sweep-seeds`` fits the map to other draws of the reference sweeps' scatter and noise.
``--noise FILE`` (a noise-model file, :func:`bendmap.twin.noise.load_noise`) is the scatter
and noise of the reference sweeps, of their other draws and of every validation twin;
``--reference-noise FILE`` sets the reference sweeps' apart. Without either, the reference
sweeps (and their other draws) have the default noise and the validation twins the
reassembled noise, as shipped; ``--noise benchmarks/data/twin_noise_default.json`` gives the
default noise everywhere (the previous shipped twin's validation); ``--per-seed``
prints each seed's error beside the means; ``--assembly-scan`` repeats the map and the
paper's method with the assembly scatter (``NoiseModel.assembly_clearance_sd_deg``) set to
each value given.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from bendmap import published  # noqa: E402
from bendmap.published import PUBLISHED_VALIDATION  # noqa: E402
from bendmap.twin.branch import bend_events  # noqa: E402
from bendmap.twin.calibrate import error_table  # noqa: E402
from bendmap.twin.joints import joint_set_from_params  # noqa: E402
from bendmap.twin.noise import DEFAULT_NOISE, REASSEMBLED_NOISE, NoiseModel, load_noise  # noqa: E402
from bendmap.twin.params import TwinParams, load_twin_params, shipped_twin_params  # noqa: E402

TL_G = (150.0, 400.0, 800.0)
THETA_DEG = (8.0, 12.0, 16.0)


def treads_deg(p: TwinParams) -> np.ndarray:
    """Tread heights [deg] (rows T_l 150 / 400 / 800 g, columns theta 8 / 12 / 16 deg): the
    jump of the slip that first lands the 1-unit staircase at or past theta."""
    js = joint_set_from_params(p, [1] * len(TL_G))
    ev = bend_events(js, np.asarray(TL_G), min_step_g=1.0)
    out = np.empty((len(TL_G), len(THETA_DEG)))
    for i in range(len(TL_G)):
        th = np.concatenate(([0.0], ev.theta_deg[i][np.isfinite(ev.theta_deg[i])]))
        for j, target in enumerate(THETA_DEG):
            k = int(np.argmax(th >= target))  # the first landing at or past the target
            out[i, j] = th[k] - th[k - 1]
    return out


def map_errors(p: TwinParams, seed: int | None = None, noise: NoiseModel = DEFAULT_NOISE
               ) -> tuple[dict[int, float], list[float], object]:
    """The paper's map fitted to ``p``'s reference sweeps drawn with ``noise`` (another draw
    of their scatter and noise with ``seed``; -1: noise free): Tables 4-6 T_s rel. RMS [%],
    the 1-unit mean rel. error [%] per T_l of :data:`TL_G`, and the map."""
    from bendmap.statics.map import map_from_sweeps
    from bendmap.twin.generate import REFERENCE_SEED, sweeps_from_twin
    from bendmap.twin.noise import NOISE_FREE

    if seed == -1:
        sweeps = sweeps_from_twin(p, noise=NOISE_FREE)
    else:
        sweeps = sweeps_from_twin(p, seed=REFERENCE_SEED if seed is None else seed, noise=noise)
    smap = map_from_sweeps(sweeps)
    rms, by_tl = table_errors(smap)
    return rms, by_tl, smap


def table_errors(smap: object) -> tuple[dict[int, float], list[float]]:
    """Tables 4-6 T_s rel. RMS [%] of statics map ``smap`` and its 1-unit mean rel. error [%]
    per T_l of :data:`TL_G`."""
    from bendmap.viz.data import inverse_at_paper_points

    rms, by_tl = {}, []
    for n, ts in inverse_at_paper_points(smap).items():
        pub = published.inverse_statics_table(n)
        rel = (ts - pub["ts_g"]) / pub["ts_g"]
        rms[n] = float(100 * np.sqrt(np.mean(np.where(np.isfinite(rel), rel, 1.0) ** 2)))
        if n == 1:
            by_tl = [float(100 * np.mean(rel[pub["tl_g"] == tl])) for tl in TL_G]
    return rms, by_tl


def validation_pct(p: TwinParams, smap: object, sizes: list[int], seeds: list[int],
                   noise_scale: float = 1.0, noise: NoiseModel = DEFAULT_NOISE
                   ) -> dict[int, list[float]]:
    """The paper's method (map ``smap``) on ``p``'s twin (scatter and sensor noise ``noise``
    times ``noise_scale``; every seed a new assembly): % error of each seed, per size."""
    from bendmap.hysteresis.methods import PaperMethod
    from bendmap.twin.robot import TwinRobot
    from bendmap.validation.protocol import run_validation
    from bendmap.validation.settings import ValidationSettings

    method = PaperMethod(smap)
    noise = noise.scaled(noise_scale)
    return {n: [float(run_validation(TwinRobot(n, p, noise=noise, seed=s), method,
                                     ValidationSettings(approach="bend"))
                      .summary()["mean_pct_error"]) for s in seeds] for n in sizes}


def _pct_text(v: list[float], per_seed: bool) -> str:
    return f"{np.mean(v):.2f}" + (" (" + ", ".join(f"{x:.2f}" for x in v) + ")"
                                   if per_seed else "")


def bendmap_pct(p: TwinParams, sizes: list[int], seeds: list[int],
                noise: NoiseModel = DEFAULT_NOISE, ref: NoiseModel | None = None
                ) -> dict[tuple[int, str], float]:
    """bendmap's method (hysteresis map and re-centring gains from ``p``'s reference sweeps,
    drawn with ``ref``, default ``noise``) on ``p``'s twin (scatter and noise ``noise``): mean
    % error over the seeds per (size, approach)."""
    from bendmap.twin.generate import sweeps_from_twin
    from bendmap.twin.robot import TwinRobot
    from bendmap.validation.protocol import run_validation
    from bendmap.validation.runs import methods_for_sweeps
    from bendmap.validation.settings import ValidationSettings

    method = methods_for_sweeps(sweeps_from_twin(p, noise=noise if ref is None else ref))[1]
    return {(n, ap): float(np.mean([run_validation(TwinRobot(n, p, noise=noise, seed=s),
                                                   method, ValidationSettings(approach=ap))
                                    .summary()["mean_pct_error"] for s in seeds]))
            for n in sizes for ap in ("bend", "mixed", "sequence")}


def _assembly_scan(p: TwinParams, noise: NoiseModel, ref: NoiseModel,
                   args: argparse.Namespace) -> None:
    """The paper's method with the assembly scatter set to each ``--assembly-scan`` sd (the
    reference sweeps redrawn with it and the map refitted when ``--noise`` is given without
    ``--reference-noise``; else their noise is fixed): one row per sd."""
    from dataclasses import replace

    print(f"\nAssembly scatter scan (paper's method, bend, seeds {args.seeds}; map from the "
          "reference sweeps drawn with the same noise, or with --reference-noise)\n")
    print("| assembly sd [deg] | map Tables 4 / 5 / 6 [%] | "
          + " | ".join(f"{n} unit{'s' * (n > 1)} [%]" for n in args.sizes) + " |")
    print("| ---: | ---: |" + " ---: |" * len(args.sizes))
    for sd in args.assembly_scan:
        nz = replace(noise, assembly_clearance_sd_deg=sd)
        fixed_ref = args.reference_noise or not args.noise  # the shipped: calibrated reference
        rms, _, smap = map_errors(p, noise=ref if fixed_ref else nz)
        v = validation_pct(p, smap, args.sizes, args.seeds, noise=nz)
        print(f"| {sd:g} | " + " / ".join(f"{rms[n]:.2f}" for n in sorted(rms)) + " | "
              + " | ".join(_pct_text(v[n], args.per_seed) for n in args.sizes) + " |",
              flush=True)


def _report(label: str, p: TwinParams, args: argparse.Namespace) -> None:
    t0 = time.perf_counter()
    print(f"\n## {label} (variant {p.variant}, kinetic_ratio {p.kinetic_ratio:.3f}, "
          f"breakaway_ratio {p.breakaway_ratio:.3f}, seat_ratio {p.seat_ratio:.3f})\n")
    rows = error_table(p)
    print("| table | " + " | ".join(str(r["table"]) for r in rows) + " |")
    print("| --- |" + " ---: |" * len(rows))
    print("| T_s rel. RMS [%] | " + " | ".join(f"{r['ts_rel_rms_pct']:.2f}" for r in rows) + " |")
    print("| theta after RMS [deg] | " + " | ".join(
        f"{r['theta_after_rms_deg']:.3f}" if "theta_after_rms_deg" in r else "" for r in rows)
        + " |")
    tr = treads_deg(p)
    print("\nTreads [deg] at the 9 points (rows T_l 150 / 400 / 800 g; theta 8 / 12 / 16 deg): "
          + "; ".join(", ".join(f"{v:.2f}" for v in r) for r in tr) + f"; mean {tr.mean():.2f}")
    noise = load_noise(args.noise) if args.noise else REASSEMBLED_NOISE
    ref = (load_noise(args.reference_noise) if args.reference_noise else
           noise if args.noise else DEFAULT_NOISE)
    print(f"\nNoise model of the validation twins: {noise}; of the reference sweeps: {ref}")
    rms, by_tl, smap = map_errors(p, noise=ref)
    if label == "shipped":
        from bendmap.reference import reference_map

        shipped, _ = table_errors(reference_map())
        print("\nThe shipped reference map (fitted to the CSV's rounded samples), Tables 4 / 5 "
              "/ 6 T_s rel. RMS: " + " / ".join(f"{shipped[n]:.2f}" for n in sorted(shipped))
              + " %")
    print("\nMap from its own reference sweeps, Tables 4 / 5 / 6 T_s rel. RMS: "
          + " / ".join(f"{rms[n]:.2f}" for n in sorted(rms)) + " %; 1 unit by T_l "
          + " / ".join(f"{t:g}" for t in TL_G) + " g: "
          + " / ".join(f"{v:+.1f}" for v in by_tl) + " %")
    if args.sweep_seeds:
        got = {sd: map_errors(p, sd, ref)[0] for sd in args.sweep_seeds}
        print("\nThe same map from other draws of the sweeps' scatter and noise (seed: Tables "
              "4 / 5 / 6 %; -1 noise free): " + "; ".join(
                  f"{sd}: " + " / ".join(f"{r[n]:.2f}" for n in sorted(r)) for sd, r in got.items())
              + "; mean of the noisy draws, Table 4: "
              + f"{np.mean([r[1] for sd, r in got.items() if sd != -1]):.2f}")
    if not args.no_validation:
        v = validation_pct(p, smap, args.sizes, args.seeds, noise=noise)
        print(f"\nPaper's method on this twin (bend, seeds {args.seeds}): "
              + " / ".join(_pct_text(v[n], args.per_seed) for n in args.sizes) + " % for "
              + " / ".join(str(n) for n in args.sizes) + " units (published "
              + " / ".join(str(PUBLISHED_VALIDATION[n]["mean_pct_error"]) for n in args.sizes)
              + " %)")
        for f in args.noise_scales:
            v = validation_pct(p, smap, args.sizes, args.seeds, f, noise)
            print(f"- validation twin's scatter and noise x {f:g} (same map): "
                  + " / ".join(_pct_text(v[n], args.per_seed) for n in args.sizes) + " %")
    if args.assembly_scan:
        _assembly_scan(p, noise, ref, args)
    if args.bendmap:
        b = bendmap_pct(p, args.sizes, args.seeds, noise, ref)
        print(f"\nbendmap's method on this twin (seeds {args.seeds}; bend / mixed / sequence): "
              + "; ".join(f"{n} units " + " / ".join(f"{b[n, ap]:.2f}" for ap in
                                                      ("bend", "mixed", "sequence"))
                          for n in args.sizes) + " %")
    print(f"\n({time.perf_counter() - t0:.0f} s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--params", nargs="*", default=[], metavar="FILE",
                    help="candidate parameter files (the shipped set is always measured first)")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3, 4])
    ap.add_argument("--sizes", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--no-shipped", action="store_true", help="skip the shipped set")
    ap.add_argument("--no-validation", action="store_true")
    ap.add_argument("--noise-scales", type=float, nargs="*", default=[], metavar="F",
                    help="also validate on twins with the scatter and noise scaled by F")
    ap.add_argument("--sweep-seeds", type=int, nargs="*", default=[], metavar="S",
                    help="also fit the map to other draws of the reference sweeps (-1: noise "
                    "free)")
    ap.add_argument("--noise", metavar="FILE", help="noise-model file of the reference sweeps "
                    "and the validation twins (default: default noise for the reference "
                    "sweeps, reassembled noise for the validation twins, as shipped)")
    ap.add_argument("--reference-noise", metavar="FILE", help="noise-model file of the "
                    "reference sweeps alone (default: --noise)")
    ap.add_argument("--per-seed", action="store_true", help="print every seed's error too")
    ap.add_argument("--assembly-scan", type=float, nargs="*", default=[], metavar="SD",
                    help="also the paper's method with the assembly scatter at each SD [deg]")
    ap.add_argument("--bendmap", action="store_true",
                    help="also bendmap's method on the three protocols (slower)")
    args = ap.parse_args()
    sets = [] if args.no_shipped else [("shipped", shipped_twin_params())]
    sets += [(Path(f).name, load_twin_params(f)) for f in args.params]
    for label, p in sets:
        _report(label, p, args)


if __name__ == "__main__":
    main()
