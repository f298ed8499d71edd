"""Does issue 12's validation converge as the twin's increments shrink (``refine_g``)?

Two studies on one calibration draw, seeds 0-9, refused targets at their closest (issue 12's
thirteenth pass, docs/multisection.md):

- ``trials``: the validation's map calibrated once (``--calibration-refine-g``, default: the
  plain 2 g sweeps), the composed trials run at every ``--refine`` value (``off``: the twin's
  plain 2 g increments); prints the mean abs. section-bend error, the CPU seconds and the rows
  more than 0.3 deg from the last (finest) value.
- ``sweeps``: the calibration sweeps simulated at every ``--refine`` value, each fitted, the
  composed trials run at ``--trial-refine-g`` on each map; prints the mean, the sweeps' CPU
  seconds, the grid's composed ``T_s`` and, against the last value, their largest and mean
  change and the rows more than 0.3 deg off.

    python3 benchmarks/section_refine.py trials --sections 1 --refine off 1 0.5 0.25 0.125 \\
        0.0625 0.03125 0.015625
    python3 benchmarks/section_refine.py trials --sections 4 --refine off 0.25 0.125 0.0625 \\
        0.03125
    python3 benchmarks/section_refine.py sweeps --sections 4 --refine off 0.25 0.125 0.0625 \\
        --trial-refine-g 0.03125
"""

from __future__ import annotations

import argparse
import os
import time

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np
from _bench import refine_g_arg

from bendmap.errors import InfeasibleError
from bendmap.robot import default_robot
from bendmap.statics.sections import SectionsMap, sections_map_from_sweeps
from bendmap.twin.generate import REFERENCE_SEED
from bendmap.twin.section_sweeps import section_sweeps_from_twin
from bendmap.validation.section_calibration import calibrated_sections_map
from bendmap.validation.section_targets import targets_for
from bendmap.validation.sections import COMMANDED, run_section_validation, ts_for_target

#: A row counts as off when it is further than this from the finest stepping's [deg].
OFF_DEG = 0.3



def _trials(smap: SectionsMap, n_sections: int, seeds: list[int], refine_g: float | None
            ) -> tuple[np.ndarray, float, float]:
    """Every row's measured bend, the mean abs. error of the commanded rows, CPU seconds."""
    t0 = time.process_time()
    rows = [r for seed in seeds for r in run_section_validation(
        smap, "composed", description=default_robot(n_sections), seed=seed, closest=True,
        refine_g=refine_g).rows]
    mean = float(np.mean([r.abs_error_deg for r in rows if r.status in COMMANDED]))
    return np.array([r.bend_measured_deg for r in rows]), mean, time.process_time() - t0


def _grid_ts(smap: SectionsMap, n_sections: int) -> np.ndarray:
    """The composed T_s of every grid target (a refused one at its closest) [gf]."""
    out = []
    for tgt in targets_for(n_sections):
        try:
            out.append(ts_for_target(smap, "composed", tgt))
        except InfeasibleError as exc:
            out.append(np.asarray((exc.closest or {}).get("ts_g", [np.nan] * n_sections)))
    return np.concatenate(out)


def _off(bends: np.ndarray, ref: np.ndarray) -> str:
    """Rows off by more than OFF_DEG, the largest difference, and how many rows have no angle
    on either side (a target neither commanded nor at a closest point), never a silent NaN."""
    d = np.abs(bends - ref)
    ok = np.isfinite(d)
    big = f"{np.max(d[ok]):.2f}" if ok.any() else "-"
    return (f"{int((d[ok] > OFF_DEG).sum())} of {int(ok.sum())} rows off > {OFF_DEG} deg, max "
            f"{big}" + (f" ({int((~ok).sum())} rows without an angle)" if not ok.all() else ""))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("study", choices=("trials", "sweeps"))
    ap.add_argument("--sections", type=int, default=1)
    ap.add_argument("--refine", type=refine_g_arg, nargs="+", required=True,
                    help="refine_g values [gf] or 'off', the finest last (the reference)")
    ap.add_argument("--calibration-seed", type=int, default=REFERENCE_SEED)
    ap.add_argument("--calibration-refine-g", type=refine_g_arg, default=None,
                    help="trials: the calibration sweeps' refine_g (default off)")
    ap.add_argument("--trial-refine-g", type=refine_g_arg, default=None,
                    help="sweeps: the trials' refine_g (default off)")
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    args = ap.parse_args()
    s, seeds = args.sections, args.seeds
    print(f"{args.study}, S = {s}, draw {args.calibration_seed}, seeds {seeds}; load "
          f"{' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    bends, ts = {}, {}
    for r in args.refine:
        if args.study == "trials":
            smap = calibrated_sections_map(default_robot(s), args.calibration_seed, 1,
                                           args.calibration_refine_g)
            bends[r], mean, cpu = _trials(smap, s, seeds, r)
            print(f"trials refine_g {r}: mean abs. {mean:.3f} deg, {cpu:.1f} s CPU", flush=True)
            continue
        t0 = time.process_time()
        sweeps = section_sweeps_from_twin(default_robot(s), seed=args.calibration_seed,
                                          refine_g=r)
        cpu_sweeps = time.process_time() - t0
        smap = sections_map_from_sweeps(sweeps, default_robot(s).hole_radius_mm)
        ts[r] = _grid_ts(smap, s)
        bends[r], mean, cpu = _trials(smap, s, seeds, args.trial_refine_g)
        print(f"sweeps refine_g {r}: sweeps {cpu_sweeps:.1f} s CPU; trials ({args.trial_refine_g})"
              f" mean abs. {mean:.3f} deg, {cpu:.1f} s CPU; T_s "
              f"{np.round(ts[r]).astype(int).tolist()}", flush=True)
    ref = args.refine[-1]
    for r in args.refine[:-1]:
        line = f"  {r} against {ref}: {_off(bends[r], bends[ref])}"
        if ts:
            d = np.abs(ts[r] - ts[ref])
            ok = np.isfinite(d)
            line += (f"; T_s max {np.max(d[ok]):.1f} g, mean {np.mean(d[ok]):.1f} g"
                     if ok.any() else "; T_s: none to compare") + \
                ("" if ok.all() else f" ({int((~ok).sum())} without a T_s)")
        print(line)


if __name__ == "__main__":
    main()
