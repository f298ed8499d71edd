"""The history-aware commander for sections against the composed inverse, on the twin.

    python3 benchmarks/section_commander.py [--sections 2] [--tl 400]

The map and its releasing branches are fitted from noise-free twin sweeps (mu = 0.15, no
scatter) of ``default_robot(S)``; the same noise-free twin is then bent from rest by the
commander to a first target and sent to a second one, by the commander
(``statics.section_commander.command_from_state``) and by the composed inverse
(``SectionsMap.ts_from_section_bend``, which answers from rest; "refused" where it finds no
T_s). Printed: the route, the mean absolute section-bend error on the twin [deg] of both, and
the commander's time per command.
"""

from __future__ import annotations

import argparse
import time

import _bench  # noqa: F401  (puts this tree's src on sys.path)
import numpy as np

from bendmap.errors import InfeasibleError
from bendmap.robot import default_robot
from bendmap.statics.section_commander import SectionsState, command_from_state
from bendmap.statics.section_release import sections_release_from_sweeps
from bendmap.statics.sections import sections_map_from_sweeps
from bendmap.twin.noise import NOISE_FREE
from bendmap.twin.propagation import PropagationParams
from bendmap.twin.section_robot import MultiSectionTwin
from bendmap.twin.section_sweeps import section_sweeps_from_twin

#: (first target, second target) per row, section bends distal first [deg] (two sections;
#: a longer robot repeats the pattern).
PAIRS = (((30.0, 25.0), (20.0, 15.0)), ((30.0, 25.0), (20.0, 16.0)),
         ((25.0, 20.0), (15.0, 12.0)), ((30.0, 30.0), (25.0, 15.0)),
         ((20.0, 20.0), (-15.0, -10.0)))


def _fmt(values: object) -> str:
    return ", ".join(f"{v:g}" for v in np.asarray(values, float))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", type=int, default=2)
    ap.add_argument("--tl", type=float, default=400.0, help="T_l of every section [gf]")
    a = ap.parse_args()
    s = a.sections
    desc = default_robot(s)
    prop = PropagationParams(mu=0.15, mu_sd=0.0)
    sweeps = section_sweeps_from_twin(desc, propagation=prop, noise=NOISE_FREE)
    smap = sections_map_from_sweeps(sweeps, desc.hole_radius_mm)
    rel = sections_release_from_sweeps(sweeps, smap)
    tl = [a.tl] * s
    print("| bent to | then to | route | commander [deg] | composed inverse [deg] | ms |")
    print("| --- | --- | --- | ---: | ---: | ---: |")
    for first, second in PAIRS:
        first, second = (np.resize(v, s) for v in (first, second))
        c1 = command_from_state(rel, SectionsState.relaxed(rel), first, a.tl)
        t0 = time.perf_counter()
        try:
            c2 = command_from_state(rel, c1.state(), second, a.tl)
        except InfeasibleError as exc:
            print(f"| {_fmt(first)} | {_fmt(second)} | refused: {exc} | - | - | - |")
            continue
        ms = 1e3 * (time.perf_counter() - t0)
        try:  # the inverse answers from rest, on the bending branches
            inv = smap.ts_from_section_bend(second, tl)
        except InfeasibleError:
            inv = None
        err = {"inverse": float("nan")}
        for name in ("commander", "inverse")[:1 if inv is None else 2]:
            twin = MultiSectionTwin(desc, propagation=prop, noise=NOISE_FREE, seed=0)
            if c1.route == "relax_first":
                twin.apply(tl, tl)
            twin.apply(tl, list(c1.ts_g))
            if name == "commander" and c2.route == "relax_first":
                twin.apply(tl, tl)
            twin.apply(tl, list(c2.ts_g) if inv is None or name == "commander" else list(inv))
            err[name] = float(np.mean(np.abs(np.asarray(twin.section_bend_deg()) - second)))
        inv_text = "refused" if inv is None else f"{err['inverse']:.2f}"
        print(f"| {_fmt(first)} | {_fmt(second)} | {c2.route} | {err['commander']:.2f} "
              f"| {inv_text} | {ms:.0f} |")


if __name__ == "__main__":
    main()
