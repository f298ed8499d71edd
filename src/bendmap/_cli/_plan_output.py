"""``bendmap plan`` of one section: the plan verified on the twin, and its output.

:func:`verified` runs the plan on a fresh noise-free twin (open loop, or ``--execute
closed-loop``); :func:`emit` writes ``-o PLAN.csv`` and ``--figure FIG.png`` together and prints
the plan (``--json``: with how it was verified). ``plan evaluate`` prints through :func:`emit`
too. The parser and the dispatch are in :mod:`bendmap._cli.plan`.
"""

from __future__ import annotations

import argparse
from typing import Any

from bendmap._cli._common import print_json
from bendmap.errors import DataError

__all__ = ["plan_figure_bytes", "verified", "emit"]


def plan_figure_bytes(plan: Any, path: Any, fig_path: str) -> bytes:
    """Figure 11 as file content: the insertion steps, four per panel (dashed: reached on the
    twin); ``.png``, ``.svg`` or ``.pdf`` from ``fig_path``."""
    from bendmap.viz.common import figure_bytes, figure_format_of
    from bendmap.viz.data import plan_points
    from bendmap.viz.results import plot_plan_grid

    suffix = figure_format_of(fig_path)

    path_xy, planned, reached = plan_points(plan, path)
    steps = sorted(planned)
    groups = [steps[i:i + 4] for i in range(0, len(steps), 4)]
    axes = plot_plan_grid(path_xy, planned, reached=reached, groups=groups, planner=plan.planner)
    fig = axes[0].figure
    fig.suptitle(f"{plan.planner}: insertion steps")
    return figure_bytes(fig, suffix, dpi=150)


def verified(plan: Any, path: Any, args: argparse.Namespace) -> tuple[Any, str]:
    """The plan verified on a fresh noise-free twin (open loop, or closed on the measured
    angles with ``--execute closed-loop``), or unchanged with the reason why not."""
    if args.no_twin:
        if args.execute == "closed-loop":
            raise DataError("--execute closed-loop runs the plan on the twin; it cannot be "
                            "combined with --no-twin")
        return plan, "not verified (--no-twin)"
    from bendmap.twin.robot import TwinRobot

    if args.execute == "closed-loop":
        from bendmap.control.path import execute_plan_closed_loop
        from bendmap.validation.runs import methods_for_sweeps

        bm = methods_for_sweeps()[1]  # the hysteresis map of the embedded reference sweeps
        return execute_plan_closed_loop(plan, path, TwinRobot, bm.hmap, recentre=bm.recentre,
                                        step_mm=args.step_mm), ""
    from bendmap.planning.verify import verify_plan

    return verify_plan(plan, path, TwinRobot, approach=args.approach), ""


def emit(plan: Any, args: argparse.Namespace, path: Any, *, evaluate: bool,
          note: str = "") -> None:
    from bendmap.fileio import atomic_write_many

    files = []  # rendered first, written together: a failure leaves none of them
    if args.out:
        files.append((args.out, plan.to_csv_text().encode("utf-8")))
    if args.figure:
        files.append((args.figure, plan_figure_bytes(plan, path, args.figure)))
    atomic_write_many(files)
    if args.json:
        data = plan.to_dict()
        if evaluate:
            keep = ("step", "depth_mm", "n_outside", "theta_deg", "rss_mm", "mean_mm", "max_mm",
                    "mean_pct", "max_pct")
            data = {"steps": [{k: s[k] for k in keep} for s in data["steps"]],
                    "summary": data["summary"]}
        else:
            approach = args.approach or plan.info.get("approach", "direct")
            data["verification"] = note or (
                "digital twin, closed loop on the measured angles" if args.execute ==
                "closed-loop" else f"digital twin, approach {approach}")
        print_json(data)
    else:
        print(f"planner: {plan.planner}" if not evaluate else "evaluated configuration")
        print(plan.format_table())
        if note:
            print(f"reached: {note}")
