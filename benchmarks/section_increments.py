"""Does the multi-section twin's end state depend on the size of its tension increments?

    python3 benchmarks/section_increments.py [--plan PLAN.json] [--only table|scan]

The noise-free twin (``default_robot(S)``, mu = 0.15 without scatter, seed 0) follows a
tension path (legs of straight lines, every section together) from rest. Each leg is applied
as one ``move_sections`` (one ``MultiSectionTwin.apply``) with the twin's internal increment
``step_g`` (at most ``step_g`` in every tension per increment: 2 g is the twin's default,
10 g the planners' verification), or as N applies of equal parts at ``step_g`` = 2 g. Every
end state is compared with the same path at ``--ref-step`` g (default 1/16 g).

``table``: per schedule and stepping, the largest increment actually taken [g], the largest
per-joint difference from the reference at the path's end and at the end of any of its legs
(the plan: after any of its steps) [deg], how many legs end with a joint more than 0.3 deg
off, the per-joint differences at the end (distal first) and
the run's time [s] (load-dependent). The opt-in ``refine_g`` of ``move_sections`` (an
increment where a joint slips is redone in sub-increments of at most ``refine_g``) is run
at ``step_g`` 10 and 2 g.
Schedules: ``ramp`` (two sections, T_l 400 g, rest -> T_s 850 / 500 g: the notes' path),
``release`` (two sections, rest -> 1200 / 1000 -> 700 / 600 g), and with ``--plan`` the
tension schedule of a four-section plan (``bendmap plan --sections 4 --path
examples/transoral_path.csv --json --no-twin``), applied step by step without the channel's
clamps.

``scan``: the ``ramp`` path with s2's end T_s at 300..700 g every 5 g (81 paths); per
increment, how many end states differ from the reference by more than 0.3 deg at some joint
(a unit landed on another stair), the mean and largest difference, and the lowest end T_s
of s2 at which s2's distal unit has broken loose (> 1 deg); also with ``refine_g``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import _bench  # noqa: F401  (puts this tree's src on sys.path)
import numpy as np

from bendmap.robot import default_robot
from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state
from bendmap.twin.noise import NOISE_FREE
from bendmap.twin.propagation import PropagationParams

STEPS_G = (10.0, 4.0, 2.0, 1.0, 0.5, 0.25, 0.125)
APPLIES = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
REFINED = ((10.0, 0.25), (10.0, 0.125), (10.0, 0.0625), (2.0, 0.125), (2.0, 0.0625))
STAIR_DEG = 0.3


def end_theta_deg(n_sections: int, legs: np.ndarray, *, n_applies: int = 1,
                  step_g: float = 2.0, refine_g: float | None = None
                  ) -> tuple[np.ndarray, float]:
    """Angles (L - 1, J) [deg] at the end of every leg of the path ``legs`` (L, S, 2) from
    rest at ``legs[0]``, each leg in ``n_applies`` equal parts of increments of at most
    ``step_g`` (slipping ones redone in ``refine_g`` if given); and the largest increment
    taken [g]."""
    joints = joints_from_description(default_robot(n_sections),
                                     propagation=PropagationParams(mu=0.15, mu_sd=0.0),
                                     noise=NOISE_FREE, rng=np.random.default_rng(0))
    state = relaxed_state(joints, legs[0][None])
    largest = 0.0
    out = []
    for a, b in zip(legs[:-1], legs[1:], strict=True):
        for i in range(1, n_applies + 1):
            start = state.act_g[0]
            target = a + (b - a) * i / n_applies
            span = float(np.max(np.abs(target - start)))
            if span > 0:
                largest = max(largest, span / max(1, int(np.ceil(span / step_g))))
            state = move_sections(joints, state, target[None], step_g=step_g,
                                  refine_g=refine_g)
        out.append(state.theta_deg[0])
    return np.array(out), largest


def _two(ts1: float, ts2: float, tl: float = 400.0) -> list[list[float]]:
    return [[tl, ts1], [tl, ts2]]


def schedules(plan: Path | None) -> dict[str, np.ndarray]:
    out = {"ramp": np.array([_two(400, 400), _two(850, 500)], float),
           "release": np.array([_two(400, 400), _two(1200, 1000), _two(700, 600)], float)}
    if plan is not None:
        steps = json.loads(plan.read_text())["steps"]
        legs = [np.stack([s["tl_g"], s["ts_g"]], axis=1) for s in steps]
        keep = [legs[0]] + [b for a, b in zip(legs[:-1], legs[1:], strict=True)
                            if not np.array_equal(a, b)]
        out["plan"] = np.array(keep, float)
    return out


def _vec(d: np.ndarray) -> str:
    return " ".join(f"{v:+.2f}" for v in d)


def _off(d: np.ndarray) -> str:
    """How many legs end with a joint more than STAIR_DEG off, of how many."""
    return f"{int(np.sum(np.max(np.abs(d), axis=1) > STAIR_DEG))} of {len(d)}"


def table(plan: Path | None, ref_step: float) -> None:
    print("| schedule | stepping | largest increment [g] | max abs diff, end [deg] | "
          "max abs diff, any leg's end [deg] | legs off > 0.3 deg | "
          "end, per joint, distal first [deg] | s |")
    print("| --- | --- | ---: | ---: | ---: | ---: | --- | ---: |")
    for name, legs in schedules(plan).items():
        s = legs.shape[1]
        ref, _ = end_theta_deg(s, legs, step_g=ref_step)
        finer, _ = end_theta_deg(s, legs, step_g=ref_step / 2)
        print(f"| {name} | reference {ref_step:g} g against {ref_step / 2:g} g | "
              f"{ref_step:g} | {np.max(np.abs(finer[-1] - ref[-1])):.3f} | "
              f"{np.max(np.abs(finer - ref)):.3f} | {_off(finer - ref)} | "
              f"{_vec(finer[-1] - ref[-1])} | |")
        runs: list[tuple[str, int, float, float | None]]
        runs = [(f"1 apply, step_g {h:g}", 1, h, None) for h in STEPS_G]
        runs += [(f"{n} applies, step_g 2", n, 2.0, None) for n in APPLIES[1:]]
        runs += [(f"1 apply, step_g {h:g}, refine_g {r:g}", 1, h, r) for h, r in REFINED]
        for label, n, h, r in runs:
            t0 = time.perf_counter()
            th, big = end_theta_deg(s, legs, n_applies=n, step_g=h, refine_g=r)
            sec = time.perf_counter() - t0
            d = th - ref
            print(f"| {name} | {label} | {big:.3g} | {np.max(np.abs(d[-1])):.3f} | "
                  f"{np.max(np.abs(d)):.3f} | {_off(d)} | {_vec(d[-1])} | {sec:.2f} |",
                  flush=True)
        print(f"| {name} | reference end angles | | | | | {_vec(ref[-1])} | |")


def scan(ref_step: float) -> None:
    ends = np.arange(300.0, 701.0, 5.0)
    paths = [np.array([_two(400, 400), _two(850, e)], float) for e in ends]
    ref = np.array([end_theta_deg(2, p, step_g=ref_step)[0][-1] for p in paths])
    print(f"| step_g [g] | end states off by > {STAIR_DEG:g} deg (of {len(ends)}) | "
          "mean max abs diff [deg] | largest [deg] | s2 distal loose from T_s2 [g] |")
    print("| ---: | ---: | ---: | ---: | ---: |")
    runs = [(ref_step, None)] + [(h, None) for h in STEPS_G] + list(REFINED)
    for h, r in runs:
        got = ref if (h, r) == (ref_step, None) else np.array(
            [end_theta_deg(2, p, step_g=h, refine_g=r)[0][-1] for p in paths])
        d = np.max(np.abs(got - ref), axis=1)
        loose = ends[got[:, 3] > 1.0]
        label = f"{h:g}" if r is None else f"{h:g}, refine_g {r:g}"
        print(f"| {label} | {int(np.sum(d > STAIR_DEG))} | {d.mean():.3f} | {d.max():.2f} | "
              f"{loose.min() if loose.size else float('nan'):g} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plan", type=Path, help="a `bendmap plan --sections S --json` output")
    ap.add_argument("--only", choices=("table", "scan"))
    ap.add_argument("--ref-step", type=float, default=0.0625, help="reference increment [g]")
    a = ap.parse_args()
    if a.only in (None, "table"):
        table(a.plan, a.ref_step)
    if a.only in (None, "scan"):
        scan(a.ref_step)


if __name__ == "__main__":
    main()
