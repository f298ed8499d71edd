"""``bendmap plot sections``: the shape of a multi-section robot, and the section-bend error of
``composed`` vs ``isolated`` from ``bendmap validate --sections ... --json`` outputs.

Forms::

    bendmap plot sections [MAP.json] (--sections S | --robot-file ROBOT.toml)
        --tl G[,G,..] --ts G,G,.. [--validation RESULT.json ...] -o FIG.png|.svg|.pdf
    bendmap plot sections --validation RESULT.json [--validation ...] -o FIG.png
"""

from __future__ import annotations

import argparse
import math
from typing import Any

from bendmap.errors import DataError

__all__ = ["plot_sections", "section_errors_from_files"]


def _error_of(doc: Any, path: str) -> tuple[str, int, float]:
    """``(method, n_sections, mean abs. section-bend error [deg])`` of one validate output."""
    if not isinstance(doc, dict):
        raise DataError(f"{path}: expected the JSON object of `bendmap validate --sections S "
                        "--json` (or its -o file)")
    method, n = doc.get("method"), doc.get("n_sections")
    summary = doc.get("summary")
    err = summary.get("mean_abs_error_deg") if isinstance(summary, dict) else None
    for field, value, ok in (
            ("method", method, isinstance(method, str) and method != ""),
            ("n_sections", n, isinstance(n, int) and not isinstance(n, bool) and n >= 1),
            ("summary.mean_abs_error_deg", err, isinstance(err, (int, float))
             and not isinstance(err, bool) and math.isfinite(err) and err >= 0)):
        if not ok:
            raise DataError(f"{path}, field {field!r}: bad or missing value {value!r} (expected "
                            "the output of `bendmap validate --sections S --json`)")
    return str(method), int(n), float(err)  # type: ignore[arg-type]


def section_errors_from_files(paths: list[str]) -> dict[str, dict[int, float]]:
    """``{method: {n_sections: mean abs. section-bend error [deg]}}`` of validate outputs;
    the same (method, S) twice is refused."""
    from bendmap.fileio import json_from_file

    out: dict[str, dict[int, float]] = {}
    seen: dict[tuple[str, int], str] = {}
    for path in paths:
        method, n, err = _error_of(json_from_file(path, "validation result"), path)
        if (method, n) in seen:
            raise DataError(f"{path}: method {method!r} at S = {n} is already in "
                            f"{seen[method, n]}; give each (method, S) once")
        seen[method, n] = path
        out.setdefault(method, {})[n] = err
    return out


def _description(args: argparse.Namespace, smap: Any) -> Any:
    """The robot drawn: ``--robot-file``, else sections of paper units at the map's arms."""
    from bendmap.robot import RobotDescription, Section

    if args.robot_file:
        from bendmap._cli._sections import robot_from_args

        desc = robot_from_args(args)
        if desc.units_per_section != smap.units_per_section:
            raise DataError(f"{args.robot_file}: sections of "
                            f"{','.join(map(str, desc.units_per_section))} units; the map has "
                            f"{','.join(map(str, smap.units_per_section))}")
        return desc
    return RobotDescription(tuple(Section(k, hole_radius_mm=a) for k, a in
                                  zip(smap.units_per_section, smap.arm_mm, strict=True)))


def _sections_map(args: argparse.Namespace) -> Any:
    """MAP.json (a multi-section map), or the cached twin-fitted map of ``--sections`` /
    ``--robot-file`` (the one ``bendmap plan --sections`` uses)."""
    from bendmap._cli._common import map_from_args

    path = map_from_args(args)
    if path is not None:
        from bendmap.statics.io_sections import load_any_map
        from bendmap.statics.sections import SectionsMap

        smap = load_any_map(path)
        if not isinstance(smap, SectionsMap):
            raise DataError(f"{path}: a single-section statics map; plot sections takes a "
                            "multi-section map (`bendmap fit` of `simulate --sections` sweeps)")
        if args.sections is not None and args.sections != smap.n_sections:
            raise DataError(f"{path}: a map of {smap.n_sections} sections; --sections is "
                            f"{args.sections}")
        return smap
    if args.sections is None and not args.robot_file:
        raise DataError("plot sections: give MAP.json, --sections S or --robot-file ROBOT.toml "
                        "for the shape")
    from bendmap._cli._sections import robot_from_args
    from bendmap.planning.sections_registry import (
        PLANNING_CALIBRATION_WRAP,
        cached_sections_map,
        default_cache_folder,
        with_calibration_wrap,
    )

    return with_calibration_wrap(cached_sections_map(robot_from_args(args), default_cache_folder()),
                                 PLANNING_CALIBRATION_WRAP)


def _tensions(args: argparse.Namespace, n: int) -> tuple[list[float], list[float]]:
    from bendmap._cli._common import floats_from_text

    tl = list(floats_from_text(args.tl or "", "--tl"))
    ts = list(floats_from_text(args.ts or "", "--ts"))
    tl = tl * n if len(tl) == 1 else tl
    if len(tl) != n or len(ts) != n:
        raise DataError(f"plot sections: give --tl G (one for all) or {n} values and --ts with "
                        f"{n} values, one per section distal first; got {len(tl)} and {len(ts)}")
    return tl, ts


def plot_sections(args: argparse.Namespace) -> Any:
    """The figure of ``plot sections``: the shape panel (with ``--ts``), the error panel (with
    ``--validation``), or both side by side; returns one of its axes."""
    import matplotlib.pyplot as plt

    from bendmap.viz.sections import plot_section_errors, plot_section_shape

    shape, errors = args.ts is not None, bool(args.validation)
    if not (shape or errors):
        raise DataError("plot sections: give --ts G,G,.. (the shape) and/or --validation "
                        "RESULT.json (composed vs isolated)")
    per_method = section_errors_from_files(args.validation) if errors else None
    fig, axes = plt.subplots(1, shape + errors, figsize=(6.0 * (shape + errors), 4.8),
                             squeeze=False)
    ax = axes[0]
    if shape:
        smap = _sections_map(args)
        tl, ts = _tensions(args, smap.n_sections)
        theta = smap.forward(tl, ts).theta_deg
        desc = _description(args, smap)
        text = ", ".join(f"{a:g}/{b:g}" for a, b in zip(tl, ts, strict=True))
        plot_section_shape(desc, theta, ax=ax[0], title=f"{desc.n_sections}-section robot, "
                           f"$T_l/T_s$ = {text} g")
    if per_method is not None:
        plot_section_errors(per_method, ax=ax[-1])
    fig.tight_layout()
    return ax[0]
