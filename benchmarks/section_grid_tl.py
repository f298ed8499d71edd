"""The T_l of one grid target searched over several calibration draws' maps jointly.

The grid's rule (docs/multisection.md, the validation grid): a target's T_l per section is the
lowest-sum candidate that the composed map reaches at every S = 1..4 (a robot of S sections
takes the target's first S entries); ties go to the lower T_l on the more distal section.
Run on one map, a draw whose map does not reach the choice is left with a refused target.
This script applies the rule to every draw given at once: the first candidate (lowest sum)
that every draw's map reaches at every S. With ``--validate`` it then runs the validation
(``closest=True``, S = 1 and S = 4, the seeds given) on every draw with the present grid and
with the target's T_l replaced (the other targets, and their twins' seeds, unchanged), and
prints S = 4 / S = 1 beside each other.

    python3 benchmarks/section_grid_tl.py --target 4 --calibration-seeds 20250630 20250631 20250632
    python3 benchmarks/section_grid_tl.py --target 4 --validate --seeds 0 1 2
    python3 benchmarks/section_grid_tl.py --target 4 --validate --present-tl 1000 200 200 500
        # the old grid's row beside the re-chosen one (the eleventh pass's comparison)
"""

from __future__ import annotations

import argparse
import itertools
import time

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np

from bendmap.errors import InfeasibleError
from bendmap.robot import default_robot
from bendmap.statics.sections import SectionsMap
from bendmap.validation.section_calibration import calibrated_sections_map
from bendmap.validation.section_targets import SECTION_TARGETS, SectionTarget
from bendmap.validation.sections import COMMANDED, run_section_validation, ts_for_target

#: The documented search set per section [gf], distal first (s4 reaches further: it carries
#: every distal tendon).
LEVELS_G = ((200.0, 500.0, 1000.0, 1500.0), (200.0, 500.0, 1000.0), (200.0, 500.0, 1000.0),
            (200.0, 500.0, 1000.0, 1500.0, 2000.0, 3000.0))


def candidates(levels: tuple[tuple[float, ...], ...] = LEVELS_G) -> list[tuple[float, ...]]:
    """Every T_l combination, lowest sum first, ties to the lower T_l on the more distal
    section."""
    return sorted(itertools.product(*levels), key=lambda c: (sum(c),) + c)


def reaches(smap: SectionsMap, target: SectionTarget) -> bool:
    """Whether the composed inverse reaches ``target``'s first S entries on ``smap``."""
    try:
        ts_for_target(smap, "composed", target.first(smap.n_sections))
    except InfeasibleError:
        return False
    return True


def _ratio(maps: dict[int, SectionsMap], grid: tuple[SectionTarget, ...], index: int,
           seeds: list[int]) -> tuple[float, float, float, float]:
    """S = 1 and S = 4 composed mean abs. error [deg], their ratio and the target's S = 4
    error, over ``seeds``, refused targets at their closest."""
    out = {}
    for s, smap in maps.items():
        rows = [r for seed in seeds for r in run_section_validation(
            smap, "composed", description=default_robot(s), targets=[t.first(s) for t in grid],
            seed=seed, closest=True).rows if r.status in COMMANDED]
        out[s] = (float(np.mean([r.abs_error_deg for r in rows])),
                  float(np.mean([r.abs_error_deg for r in rows if r.target == index])))
    return out[1][0], out[4][0], out[4][0] / out[1][0], out[4][1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--target", type=int, default=4, help="index in the grid")
    ap.add_argument("--calibration-seeds", type=int, nargs="+",
                    default=[20250630, 20250631, 20250632])
    ap.add_argument("--validate", action="store_true",
                    help="validate the present and the re-chosen grid on every draw")
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--present-tl", type=float, nargs=4, metavar="TL_G",
                    help="the T_l [gf] (distal first) to start from and validate as 'present' "
                         "instead of the grid's (e.g. 1000 200 200 500, target 4's T_l before "
                         "the grid change)")
    args = ap.parse_args()
    base = SECTION_TARGETS[args.target]
    if args.present_tl is not None:
        base = SectionTarget(base.section_bend_deg, tuple(args.present_tl))
    present = tuple(base if i == args.target else t for i, t in enumerate(SECTION_TARGETS))
    t0 = time.perf_counter()
    maps = {(c, s): calibrated_sections_map(default_robot(s), c)
            for c in args.calibration_seeds for s in (1, 2, 3, 4)}
    print(f"target {args.target}: bends {list(base.section_bend_deg)} deg, present T_l "
          f"{list(base.tl_g)} g; {len(maps)} maps calibrated in {time.perf_counter() - t0:.0f} s")
    for c in args.calibration_seeds:
        print(f"  present T_l on draw {c}: reached at S = "
              f"{[s for s in (1, 2, 3, 4) if reaches(maps[c, s], base)]}")
    # the S = 4 maps first: they refuse most often, so a candidate fails fast
    order = sorted(maps, key=lambda k: (-k[1], k[0]))
    chosen, tried = None, 0
    for cand in candidates():
        tried += 1
        tgt = SectionTarget(base.section_bend_deg, cand)
        if all(reaches(maps[k], tgt) for k in order):
            chosen = tgt
            break
    if chosen is None:
        print(f"no candidate of {tried} reaches target {args.target} at every S on every draw "
              f"({time.perf_counter() - t0:.0f} s)")
        return
    print(f"lowest-sum T_l reached at S = 1..4 on every draw: {list(chosen.tl_g)} g (sum "
          f"{sum(chosen.tl_g):g}; candidate {tried} of {len(candidates())}; "
          f"{time.perf_counter() - t0:.0f} s)")
    if not args.validate:
        return
    grid = tuple(chosen if i == args.target else t for i, t in enumerate(SECTION_TARGETS))
    print("\n| calibration draw | grid | S = 1 [deg] | S = 4 [deg] | S = 4 / S = 1 | "
          f"target {args.target} at S = 4 [deg] |\n| --- | --- | ---: | ---: | ---: | ---: |")
    for c in args.calibration_seeds:
        by_s = {s: maps[c, s] for s in (1, 4)}
        for name, g in (("present", present), ("re-chosen", grid)):
            r1, r4, ratio, tgt4 = _ratio(by_s, g, args.target, args.seeds)
            print(f"| {c} | {name} | {r1:.2f} | {r4:.2f} | {ratio:.2f} | {tgt4:.2f} |",
                  flush=True)


if __name__ == "__main__":
    main()
