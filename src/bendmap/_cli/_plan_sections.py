"""``bendmap plan --sections S``: planning for a multi-section robot (issue 13)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from bendmap._cli._common import print_json
from bendmap.errors import DataError

#: Default planner for a multi-section robot.
DEFAULT_SECTIONS_PLANNER = "sections-history"
#: The default with a MAP.json (a sections-map file has no releasing branches).
DEFAULT_SECTIONS_PLANNER_WITH_MAP = "sections-ftl"


def _figure_format(fig_path: str) -> str:
    from bendmap.viz.common import figure_format_of

    return figure_format_of(fig_path)


def section_figure_bytes(desc: Any, path: Any, plan: Any, fig_path: str) -> bytes:
    """Both panels of a multi-section plan (``viz.sections.plot_section_plan``: the insertion
    every fourth step, the tensions per section) as ``.png``, ``.svg`` or ``.pdf`` content."""
    import numpy as np

    from bendmap.viz.common import figure_bytes
    from bendmap.viz.sections import plot_section_plan

    suffix = _figure_format(fig_path)
    path_xy = np.asarray(path.xy_from_s(np.linspace(0.0, path.length_mm, 400)))
    axes = plot_section_plan(desc, path_xy, plan)
    return figure_bytes(axes[0].figure, suffix, dpi=150)


#: How far a MAP.json's tendon arms may lie from the default robot's and still be planned
#: with the default robot's geometry [mm] (an arm written to two decimals passes).
ARM_TOL_MM = 0.01


def _check_default_robot(map_path: str, smap: Any, desc: Any) -> None:
    """Refuse a MAP.json whose sections are not those of ``desc`` (``default_robot(S)``: the
    command line plans only the default robot, whose geometry the map file does not hold): other
    units per section, or tendon arms more than :data:`ARM_TOL_MM` from the robot's."""
    m = getattr(smap, "smap", smap)
    k, arms = tuple(m.units_per_section), tuple(m.arm_mm)
    if k == tuple(desc.units_per_section) and not np.allclose(arms, desc.hole_radius_mm,
                                                               rtol=0, atol=ARM_TOL_MM):
        raise DataError(
            f"{map_path}: a map of tendon arms {', '.join(f'{a:g}' for a in arms)} mm; bendmap "
            f"plan --sections {desc.n_sections} plans the default robot (arms "
            f"{', '.join(f'{a:g}' for a in desc.hole_radius_mm)} mm) and takes no ROBOT.toml: "
            "plan a robot of your own from Python, bendmap.planning.sections_registry."
            "plan_sections(planner, path, load_sections_map(MAP.json), "
            "load_robot_file(ROBOT.toml))")
    if k != tuple(desc.units_per_section):
        raise DataError(
            f"{map_path}: a map of sections of {','.join(map(str, k))} units; bendmap plan "
            f"--sections {desc.n_sections} plans the default robot ({desc.n_sections} sections of "
            f"{desc.units_per_section[0]} paper units) and takes no ROBOT.toml: plan a robot of "
            "your own from Python, bendmap.planning.sections_registry.plan_sections(planner, "
            "path, load_sections_map(MAP.json), load_robot_file(ROBOT.toml))")


def run_sections(args: argparse.Namespace, ops: list[str], path: Any) -> int:
    """Plan for ``default_robot(args.sections)``, verify on the twin, print or write."""
    from bendmap.fileio import atomic_write_many
    from bendmap.naming import MAX_SECTIONS
    from bendmap.planning.sections_insertion import sections_insertion_steps
    from bendmap.planning.sections_registry import (
        PLANNING_CALIBRATION_WRAP,
        SECTIONS_PLANNERS,
        cached_sections_map,
        cached_sections_release,
        default_cache_folder,
        get_sections_planner,
        needs_release,
        plan_sections,
        with_calibration_wrap,
    )
    from bendmap.robot import default_robot

    s = args.sections
    if not 1 <= s <= MAX_SECTIONS:
        raise DataError(f"--sections {s} is outside 1..{MAX_SECTIONS}")
    if args.list_planners:
        print("\n".join(SECTIONS_PLANNERS))
        return 0
    if len(ops) > 1:
        raise DataError(f"--sections: give at most one MAP.json, got {len(ops)}: {' '.join(ops)}")
    if getattr(args, "execute", "open-loop") == "closed-loop":
        raise DataError("--execute closed-loop: bendmap.control does not drive a multi-section "
                        "robot yet; use --execute open-loop (with --approach direct|auto|relax)")
    name = args.planner or (DEFAULT_SECTIONS_PLANNER_WITH_MAP if ops else DEFAULT_SECTIONS_PLANNER)
    get_sections_planner(name)
    if args.figure:
        _figure_format(args.figure)  # a bad file type fails before the fit
    desc = default_robot(s)
    smap: object
    if ops:
        from bendmap.statics.io_sections import load_sections_map, load_sections_release

        # a `bendmap fit` map of a multi-section robot; with its releasing branches (schema 2)
        # for a planner that needs them (a map without them: one line naming the field)
        if needs_release(name):
            rel = load_sections_release(ops[0])
            smap, n = rel, len(rel.smap.section_maps)
        else:
            smap = one = load_sections_map(ops[0])
            n = len(one.section_maps)
        if n != s:
            raise DataError(f"{ops[0]}: a map of {n} sections; --sections is {s}")
        _check_default_robot(ops[0], smap, desc)
    sections_insertion_steps(path, desc, step_mm=args.step_mm)  # bad paths fail before the fit
    if not ops:
        smap = (cached_sections_release if needs_release(name) else cached_sections_map)(
            desc, default_cache_folder())
    wrap = getattr(args, "calibration_wrap", None)
    if wrap is not None or not ops:  # a MAP.json keeps its own setting unless told
        on = PLANNING_CALIBRATION_WRAP if wrap is None else wrap == "on"
        smap = with_calibration_wrap(smap, on)
    plan = plan_sections(name, path, smap, desc, step_mm=args.step_mm, verify=not args.no_twin,
                         approach=args.approach)
    files = []  # rendered first, written together: a failure leaves none of them
    if args.out:
        files.append((args.out, plan.to_csv_text().encode("utf-8")))
    if args.figure:
        files.append((args.figure, section_figure_bytes(desc, path, plan, args.figure)))
    atomic_write_many(files)
    if args.json:
        print_json(plan.to_dict())
    else:
        print(f"planner: {plan.planner} ({s} sections, {len(desc.unit_names)} units)")
        print(plan.format_table())
    return 0
