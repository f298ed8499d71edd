"""Locating each slip (``locate_g``) against uniform sub-increments (``refine_g``).

    python3 benchmarks/section_locate.py --plan PLAN.json [--repeats 3] [--scan 64]

``PLAN.json``: ``bendmap plan --sections 4 --path examples/transoral_path.csv --json
--no-twin``. Two cases on the noise-free twin (mu = 0.15 without scatter, seed 0):

- ``ramp``: two sections, T_l 400 g, rest -> T_s 850 / 500 g in one ``move_sections`` at
  ``step_g`` 10 g (the path of docs/multisection.md, "The twin's increments");
- ``plan``: the plan's verification (:func:`verify_sections_plan`, its own approach) at
  ``step_g`` 2 g, every step's reached angles.

Each variant (plain, ``refine_g`` R, ``locate_g`` L) is compared with uniform 1/32 g
increments (``--ref-refine G``: with ``step_g`` refined to G, cheaper on the plan): the
largest per-joint difference [deg] (over every step's reached angles for the plan). CPU
seconds (process time) are measured in ``--repeats`` interleaved rounds (every variant once
per round); the table gives the median CPU and the median over rounds of the ratio to the
baseline (``--baseline``, a ``refine_g`` value).

``--scan N`` (``--scan-only``: without the table): is "some joint slips in the step from the
state to a fraction u of the increment" monotone in u? For every increment of the plain
``step_g`` run in which a joint slips, the step is taken at u = 1/N .. 1 from the
increment's start: the increments whose slipping set is not an upper interval [u0, 1] are
counted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from collections.abc import Callable
from pathlib import Path

import _bench  # noqa: F401  (puts this tree's src on sys.path)
import numpy as np

from bendmap.planning.paths import read_path_csv
from bendmap.planning.sections_result import SectionsPlan, SectionsPlanStep
from bendmap.planning.sections_verify import verify_sections_plan
from bendmap.robot import default_robot
from bendmap.twin import multisection
from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state
from bendmap.twin.propagation import PropagationParams

REF_G = 1 / 32
PATH_CSV = Path(__file__).resolve().parents[1] / "examples" / "transoral_path.csv"
FIELDS = ("rss_mm", "mean_mm", "max_mm", "mean_pct", "max_pct")


def plan_from_json(path: Path) -> SectionsPlan:
    """A ``bendmap plan --sections --json`` output as a :class:`SectionsPlan`."""
    d = json.loads(path.read_text())
    names = tuple(d["unit_names"])
    steps = tuple(SectionsPlanStep(
        step=s["step"], depth_mm=s["depth_mm"], n_outside=s["n_outside"],
        n_active=s["n_active"], theta_deg=tuple(s["theta_deg"][n] for n in names),
        tl_g=tuple(s["tl_g"]), ts_g=tuple(s["ts_g"]), **{k: s[k] for k in FIELDS})
        for s in d["steps"])
    return SectionsPlan(d["planner"], names, steps, info=dict(d["info"]))


def ramp_deg(step_g: float, refine_g: float | None = None, locate_g: float | None = None
             ) -> np.ndarray:
    joints = joints_from_description(default_robot(2), propagation=PropagationParams(mu_sd=0.0),
                                     rng=np.random.default_rng(0))
    state = relaxed_state(joints, np.full((1, 2, 2), 400.0))
    target = np.array([[[400.0, 850.0], [400.0, 500.0]]])
    return move_sections(joints, state, target, step_g=step_g, refine_g=refine_g,
                         locate_g=locate_g).theta_deg


def plan_runner(plan: SectionsPlan) -> Callable[..., np.ndarray]:
    path = read_path_csv(PATH_CSV)
    desc = default_robot(plan.n_sections)
    approach = str(plan.info.get("approach", "auto"))

    def run(step_g: float, refine_g: float | None = None, locate_g: float | None = None
            ) -> np.ndarray:
        v = verify_sections_plan(plan, path, desc, approach=approach, step_g=step_g,
                                 refine_g=refine_g, locate_g=locate_g)
        return np.array([s.reached.theta_deg for s in v.steps if s.reached is not None])
    return run


def timed(fn: Callable[[], np.ndarray]) -> tuple[np.ndarray, float]:
    t0 = time.process_time()
    out = fn()
    return out, time.process_time() - t0


def scan_monotone(run: Callable[[], np.ndarray], n: int) -> tuple[int, int, float]:
    """Run ``run`` with every slipping increment scanned at u = 1/n .. 1: (increments scanned,
    not an upper interval, the largest gap [fraction of the increment] between the first
    slipping u and a later quiet u)."""
    plain = multisection.step_sections
    seen = [0, 0, 0.0]

    def step(joints, state, act_g, clamp=None):  # type: ignore[no-untyped-def]
        new = plain(joints, state, act_g, clamp)
        if new.slipped.any():
            us = np.arange(1, n + 1) / n
            slips = np.array([plain(joints, state, state.act_g + u * (act_g - state.act_g),
                                    clamp).slipped.any(axis=1) for u in us])  # (n, B)
            for b in np.flatnonzero(slips[-1]):
                seen[0] += 1
                first = int(np.argmax(slips[:, b]))
                quiet_after = np.flatnonzero(~slips[first:, b])
                if quiet_after.size:
                    seen[1] += 1
                    seen[2] = max(seen[2], (first + quiet_after[-1] + 1) / n)
        return new

    multisection.step_sections = step  # the plain run's own increments only
    try:
        run()
    finally:
        multisection.step_sections = plain
    return int(seen[0]), int(seen[1]), float(seen[2])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--plan", type=Path, required=True,
                    help="a `bendmap plan --sections 4 --path examples/transoral_path.csv "
                    "--json --no-twin` output")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--refine", type=float, nargs="+", default=[0.125, 0.0625, 0.03125])
    ap.add_argument("--locate", type=float, nargs="+", default=[0.125, 0.03125])
    ap.add_argument("--baseline", type=float, default=0.125,
                    help="the refine_g value the ratios are taken against")
    ap.add_argument("--cases", default="ramp,plan", help="comma-separated: ramp, plan")
    ap.add_argument("--ref-refine", type=float, default=None,
                    help="a cheaper reference: the case's step_g refined to this value instead "
                    "of uniform 1/32 g increments (docs: 2 g refined to 1/32 g is within 0.01 "
                    "deg of uniform 1/32 g on the plan)")
    ap.add_argument("--scan", type=int, default=0)
    ap.add_argument("--scan-only", action="store_true", help="the --scan count, no table")
    args = ap.parse_args()
    plan = plan_from_json(args.plan)
    cases = {"ramp": (ramp_deg, 10.0), "plan": (plan_runner(plan), 2.0)}
    cases = {k: v for k, v in cases.items() if k in args.cases.split(",")}
    print(f"load average at the start {os.getloadavg()[0]:.2f}; {args.repeats} interleaved "
          "rounds")
    for name, (run, step_g) in cases.items():
        variants: dict[str, dict[str, float | None]] = {"plain": {}}
        variants.update({f"refine_g {r:g}": {"refine_g": r} for r in args.refine})
        variants.update({f"locate_g {v:g}": {"locate_g": v} for v in args.locate})
        base = f"refine_g {args.baseline:g}"
        if args.scan_only:
            seen, bad, gap = scan_monotone(lambda run=run, step_g=step_g: run(step_g),
                                           args.scan)
            print(f"{name}, step_g {step_g:g} g: monotone scan at u = 1/{args.scan}..1: {seen} "
                  f"slipping increments (rows), {bad} not an upper interval (largest quiet u "
                  f"after the first slip {gap:.3f})", flush=True)
            continue
        if args.ref_refine is None:
            ref_label = f"uniform {REF_G:g} g"
            ref, ref_cpu = timed(lambda run=run: run(REF_G))
        else:
            ref_label = f"{step_g:g} g refined to {args.ref_refine:g} g"
            ref, ref_cpu = timed(lambda run=run, step_g=step_g: run(step_g,
                                                                    refine_g=args.ref_refine))
        err: dict[str, float] = {}
        cpu: dict[str, list[float]] = {k: [] for k in variants}
        for _ in range(args.repeats):
            for label, kw in variants.items():
                got, c = timed(lambda run=run, kw=kw, step_g=step_g: run(step_g, **kw))
                cpu[label].append(c)
                err[label] = float(np.max(np.abs(got - ref)))
        print(f"\n{name}: step_g {step_g:g} g; reference {ref_label} took {ref_cpu:.2f} s CPU")
        print(f"| variant | largest difference from the reference [deg] | CPU median [s] | "
              f"CPU / {base} (median of rounds) |")
        print("| --- | ---: | ---: | ---: |")
        for label in variants:
            ratio = statistics.median(a / b for a, b in zip(cpu[label], cpu[base], strict=True))
            print(f"| {label} | {err[label]:.4f} | {statistics.median(cpu[label]):.3f} | "
                  f"{ratio:.2f} |", flush=True)
        if args.scan:
            seen, bad, gap = scan_monotone(lambda run=run, step_g=step_g: run(step_g),
                                           args.scan)
            print(f"monotone scan at u = 1/{args.scan}..1: {seen} slipping increments (rows), "
                  f"{bad} not an upper interval (largest quiet u after the first slip "
                  f"{gap:.3f})")
    print(f"\nload average at the end {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
