"""Closed loop vs open loop on the twin: validation errors, commands, path execution.

    python3 benchmarks/control_accuracy.py --seeds 0 1 2 [--sizes 1 2 3] [--approaches bend mixed]
        [--jobs 2] [--control dip_units=2 sure_loose_by_units=] [--diagnose]

Prints Markdown tables (docs/control.md): mean % error and mean / max commands per target of
the paper's method, bendmap's open-loop method and closed-loop, on the same seeded twins; then
the R = 40 mm arc (Algorithm 1) planned, open-loop reached and closed-loop reached rss.
``--jobs N`` runs the (seed, size, approach) cases in N processes (the same numbers: every case
builds its own seeded twins). ``--control NAME=VALUE ...`` overrides the closed loop's
:class:`~bendmap.control.settings.ControlSettings` (``dip_units=2 sure_loose_by_units=``:
the loop before the per-size thresholds and three-unit dips; ``ess_floor=0 sure_loose=0.8
sure_loose_by_units=``: the untempered loop with the fixed rule; ``strict_after_worse=false``:
the loop before the strict-after-worse rule; ``assembly_sd_deg=0``: the particles without
the assembly prior, the loop before it; ``carry_assembly=false``: the assembly drawn afresh
every trial; ``score_feed_forward=off``: the feed-forward sent unweighed, the loop before it;
``release_cross_cost=0.5``: the cross cost tried; for side-by-side runs). The closed loop's mean
is printed with three decimals (a cell can sit at the 1.0 % target's edge).
``--diagnose`` adds, per case, the particles' median effective sample size and the stuck
targets a candidate path would land closer on the true twin. Each line ends with
the closed loop's share of the mean % error by why a target ended (``reached``, ``step_floor``,
``budget``, ...).
"""

from __future__ import annotations

import argparse
import copy
import dataclasses
import math
import sys
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager, nullcontext
from typing import Any

import _bench  # noqa: F401  (puts this tree's src on sys.path)
import numpy as np

from bendmap.control import target as _target
from bendmap.control.particles import ParticleChain
from bendmap.control.path import execute_plan_closed_loop
from bendmap.control.settings import ControlSettings
from bendmap.control.vernier import candidate_paths
from bendmap.planning.standard import standard_plans
from bendmap.reference import reference_map
from bendmap.twin.noise import DEFAULT_NOISE
from bendmap.twin.robot import TwinRobot
from bendmap.validation import runs as _runs
from bendmap.validation.runs import demo_validation, methods_for_sweeps

METHODS = ("paper", "bendmap", "closed-loop")


def _oracle_deg(ctl: Any, robot: Any, res: Any) -> float:
    """The smallest |error| [deg] any of the loop's candidate paths (T_s, offsets, dips) from
    the end state gives on a copy of the true twin (``--diagnose``)."""
    br = ctl.hmap.branches(ctl.n_units, res.unit)
    cap = ctl.ts_cap_g(br, res.tl_g)
    paths = candidate_paths(res.tl_g, res.ts_g, cap) + [
        p for p in candidate_paths(res.tl_g, res.ts_g, cap, dips=True) if len(p) > 1]
    best = math.inf
    for path in paths:
        twin = copy.deepcopy(robot)
        for point in path:
            twin.apply(*point)
        best = min(best, abs(twin.true_theta_deg()[res.unit] - res.theta_target_deg))
    return best


@contextmanager
def _recorded(diagnose: bool = False) -> Iterator[list[Any]]:
    """Every closed-loop TargetResult of the block (why each target ended); ``diagnose``: each
    stuck target's (true |error|, oracle |error|) in ``meta``, and the untempered effective
    sample fraction of every reading (``_ESS``)."""
    out: list[Any] = []
    reach = _target.ClosedLoopController.reach
    weigh = ParticleChain.weigh

    def recording(self: Any, robot: Any, *args: Any, **kw: Any) -> Any:
        res = reach(self, robot, *args, **kw)
        if diagnose and res.reason in ("step_floor", "budget") and res.commands:
            true = abs(robot.true_theta_deg()[res.unit] - res.theta_target_deg)
            res = dataclasses.replace(res, meta={"true": true,
                                                 "oracle": _oracle_deg(self, robot, res)})
        out.append(res)
        return out[-1]

    def weighing(self: Any, *args: Any, **kw: Any) -> float:
        ess = weigh(self, *args, **kw)
        _ESS.append(ess / self.n_particles)
        return ess

    _target.ClosedLoopController.reach = recording  # type: ignore[method-assign]
    if diagnose:
        ParticleChain.weigh = weighing  # type: ignore[method-assign]
    try:
        yield out
    finally:
        _target.ClosedLoopController.reach = reach  # type: ignore[method-assign]
        ParticleChain.weigh = weigh  # type: ignore[method-assign]


_ESS: list[float] = []


def _diagnosis(targets: list[Any]) -> str:
    """``--diagnose``: median effective fraction; stuck targets, and how many the oracle
    lands closer (by 0.02 deg) / within 0.15 deg."""
    stuck = [t.meta for t in targets if "oracle" in t.meta]
    closer = sum(m["oracle"] < m["true"] - 0.02 for m in stuck)
    near = sum(m["oracle"] <= 0.15 for m in stuck)
    ess = float(np.median(_ESS)) if _ESS else math.nan
    return (f"median ESS {100 * ess:.0f} % of the particles; {len(stuck)} stuck, the true twin "
            f"lands closer on {closer}, within 0.15 deg on {near}")


@contextmanager
def _control(overrides: dict[str, Any]) -> Iterator[None]:
    """The closed-loop method of the block built with these ControlSettings overrides."""
    built = _runs.closed_loop_method
    settings = ControlSettings(**overrides)
    _runs.closed_loop_method = lambda bendmap, control=None: built(bendmap, settings)
    try:
        yield
    finally:
        _runs.closed_loop_method = built


def _overrides(items: list[str]) -> dict[str, Any]:
    """``NAME=VALUE`` pairs (integers stay integers; true / false are booleans; ``N:V,N:V``
    or nothing is a tuple of (size, value) pairs, as ``sure_loose_by_units=3:0.6``; anything
    else not a number stays a word, as ``score_feed_forward=moved``)."""
    out: dict[str, Any] = {}
    for item in items:
        name, _, value = item.partition("=")
        if ":" in value or (name.endswith("_by_units") and not value):
            out[name] = tuple((int(n), float(v)) for n, v in
                              (pair.split(":") for pair in value.split(",") if pair))
        elif value.lower() in ("true", "false"):
            out[name] = value.lower() == "true"
        elif value.lstrip("-").isdigit():
            out[name] = int(value)
        else:
            try:
                out[name] = float(value)
            except ValueError:
                out[name] = value  # a word, as score_feed_forward=moved
    return out


def _case(case: tuple[int, int, str, tuple[str, ...]]) -> dict[tuple[str, str], Any]:
    """One (seed, size, approach, control overrides): each method's (mean %, mean commands,
    max commands) and the closed loop's % error summed by reason, over the number of targets."""
    seed, n, approach, control = case
    diagnose = "diagnose" in control
    _ESS.clear()
    with _recorded(diagnose) as targets, _control(
            _overrides([c for c in control if c != "diagnose"])):
        runs = demo_validation(seed=seed, sizes=[n], approaches=[approach], methods=METHODS)
    if diagnose:
        print(f"# seed {seed} n {n} {approach}: {_diagnosis(targets)}", file=sys.stderr,
              flush=True)
    out: dict[tuple[str, str], Any] = {}
    for r in runs:
        s = r.summary()
        out[("method", r.method)] = (s["mean_pct_error"], s["mean_commands"], s["max_commands"])
    share: dict[str, float] = {}
    for t in targets:
        if t.commands and np.isfinite(t.error_deg):
            pct = 100.0 * abs(t.error_deg) / abs(t.theta_target_deg)
            share[t.reason] = share.get(t.reason, 0.0) + pct / len(targets)
    out[("share", "")] = share
    return out


def validation_table(seeds: list[int], sizes: list[int], approaches: list[str],
                     jobs: int = 1, control: tuple[str, ...] = ()) -> str:
    cases = [(seed, n, a, control) for seed in seeds for n in sizes for a in approaches]
    by_case: dict[tuple[int, int, str], dict[tuple[str, str], Any]] = {}
    with ProcessPoolExecutor(jobs) if jobs > 1 else nullcontext() as pool:
        done = pool.map(_case, cases) if pool is not None else map(_case, cases)
        for case, res in zip(cases, done, strict=True):
            # one line per case as it ends (a partial run still reports)
            by_case[(case[0], case[1], case[2])] = res
            print(f"# seed {case[0]} n {case[1]} {case[2]}: "
                  + ", ".join(f"{k[1]} {v[0]:.2f} % / {v[1]:.1f}" for k, v in res.items()
                              if k[0] == "method"), file=sys.stderr, flush=True)
    lines = ["| n | approach | paper [%] | bendmap [%] | closed loop [%] | commands mean / max "
             "| closed loop [%] by reason |", "| ---: | --- | ---: | ---: | ---: | ---: | --- |"]
    for n in sizes:
        for a in approaches:
            res = [by_case[(seed, n, a)] for seed in seeds]
            m = {k: np.mean([r[("method", k)][0] for r in res]) for k in METHODS}
            cl = [r[("method", "closed-loop")] for r in res]
            share: dict[str, float] = {}
            for r in res:
                for k, v in r[("share", "")].items():
                    share[k] = share.get(k, 0.0) + v / len(res)
            why = ", ".join(f"{k} {v:.2f}" for k, v in sorted(share.items(), key=lambda x: -x[1]))
            lines.append(f"| {n} | {a} | {m['paper']:.1f} | {m['bendmap']:.1f} | "
                         f"{m['closed-loop']:.3f} | {np.mean([v[1] for v in cl]):.1f} / "
                         f"{max(v[2] for v in cl)} | {why} |")
    return "\n".join(lines)


def path_table(seeds: list[int]) -> str:
    bm = methods_for_sweeps()[1]
    lines = ["| seed | planned rss [mm] | open loop reached [mm] | closed loop reached [mm] | "
             "commands / step |", "| ---: | ---: | ---: | ---: | ---: |"]
    for seed in seeds:
        def twin(n: int, seed: int = seed) -> TwinRobot:
            return TwinRobot(n, noise=DEFAULT_NOISE, seed=seed)

        pp = standard_plans(reference_map(), twin, planners=("algorithm1",))[0]
        closed = execute_plan_closed_loop(pp.plan, pp.path, twin, bm.hmap, recentre=bm.recentre)
        first = pp.plan.first_scored_step()
        so, sc = pp.plan.summary(first), closed.summary(first)
        lines.append(f"| {seed} | {so['rss_mean_mm']:.2f} | {so['reached_rss_mean_mm']:.2f} | "
                     f"{sc['reached_rss_mean_mm']:.2f} | {closed.info['commands']:.1f} |")
    return "\n".join(lines)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    p.add_argument("--sizes", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--approaches", nargs="+", default=["bend", "mixed", "sequence"])
    p.add_argument("--no-path", action="store_true", help="skip the path execution table")
    p.add_argument("--no-validation", action="store_true", help="skip the validation table")
    p.add_argument("--jobs", type=int, default=1, help="processes for the validation cases")
    p.add_argument("--control", nargs="*", default=[], metavar="NAME=VALUE",
                   help="ControlSettings overrides of the closed loop (validation table)")
    p.add_argument("--diagnose", action="store_true",
                   help="per case: the particles' median effective sample size, and how many "
                        "stuck targets a candidate path lands closer on the true twin")
    a = p.parse_args()
    control = tuple(a.control) + (("diagnose",) if a.diagnose else ())
    if not a.no_validation:
        print(validation_table(a.seeds, a.sizes, a.approaches, a.jobs, control),
              flush=True)
    if not a.no_path:
        print()
        print(path_table(a.seeds))


if __name__ == "__main__":
    main()
