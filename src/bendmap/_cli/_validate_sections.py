"""``bendmap validate --sections S``: section-bend validation on the multi-section twin."""

from __future__ import annotations

import argparse
import logging
from typing import Any

from bendmap.errors import DataError

log = logging.getLogger("bendmap.cli")

#: Options of ``bendmap validate`` (their ``dest``) that the section-bend validation does not
#: use: given with --sections or --robot-file they are refused (they were ignored). Their
#: spellings and defaults are read from the parser (:func:`unused_options`).
UNUSED_DESTS = ("map", "units", "unit", "grid", "approach", "sweeps", "no_recentre", "config",
                "sim", "noise_scale", "repetitions", "overshoot_deg", "settle_s",
                "settle_samples", "tolerance_deg", "max_commands")


def unused_options(parser: argparse.ArgumentParser) -> tuple[tuple[str, str, Any], ...]:
    """``(dest, spelling, default)`` of every option of :data:`UNUSED_DESTS`, from the
    ``validate`` parser itself (a changed default cannot diverge); the spelling is the first
    long option, or the metavar of a positional (``MAP.json``)."""
    actions = {a.dest: a for a in parser._actions}
    missing = [d for d in UNUSED_DESTS if d not in actions]
    if missing:
        raise DataError(f"validate parser: no option for {', '.join(missing)} (UNUSED_DESTS)")
    out = []
    for dest in UNUSED_DESTS:
        a = actions[dest]
        longs = [s for s in a.option_strings if s.startswith("--")]
        out.append((dest, longs[0] if longs else str(a.metavar), parser.get_default(dest)))
    return tuple(out)


def check_unused(args: argparse.Namespace) -> None:
    """Refuse, in one line, the options of one-section validation given with --sections or
    --robot-file: the composed map is calibrated from the twin's own simulated sweeps and the
    targets are the grid of ``validation.section_targets``. ``args.unused_options`` is what
    :func:`unused_options` read from the parser (``validate.register`` sets it)."""
    given = [spelling for attr, spelling, default in args.unused_options
             if getattr(args, attr, default) != default]
    if given:
        raise DataError(
            f"{', '.join(given)}: not used by the multi-section validation (the composed map is "
            "calibrated from simulated sweeps of the robot, the targets are the documented "
            "section grid or --section-grid GRID.csv; it takes --method composed|isolated, "
            "--seed, --noise-free, "
            "--window-samples, --section-grid, --json, -o; docs/multisection.md)")


def _warn_not_commanded(result: Any) -> None:
    """A ``warning:`` line (stderr; ``-q`` hides it) when targets of the grid were not
    commanded: their rows say "(infeasible)", and the averages cover only the others."""
    from bendmap.validation.sections import COMMANDED

    targets = sorted({r.target for r in result.rows})
    missed = sorted({r.target for r in result.rows if r.status not in COMMANDED})
    if missed:
        log.warning(f"warning: {len(missed)} of {len(targets)} targets of the section grid "
                    f"were not commanded (targets {', '.join(map(str, missed))}: the method found no "
                    "T_s that reaches them); the averages are over the others only. Give "
                    "targets the robot reaches with --section-grid GRID.csv "
                    "(docs/multisection.md)")


def run_sections(args: argparse.Namespace) -> int:
    """Calibrate the composed map from simulated sweeps, run ``--method`` on the seeded twin."""
    from bendmap._cli._common import print_json
    from bendmap.naming import check_n_sections
    from bendmap.robot import default_robot
    from bendmap.validation.section_calibration import calibrated_sections_map
    from bendmap.validation.section_io import (
        render_section_markdown,
        section_comparison,
        section_result_to_dict,
        write_section_result,
    )
    from bendmap.validation.sections import check_section_method, run_section_validation

    if args.robot != "twin":
        raise DataError(f"--robot {args.robot}: multi-section validation runs on the twin only "
                        "(no multi-section bench driver yet); valid: twin")
    check_unused(args)
    method = check_section_method("composed" if args.method is None else args.method)
    if not (isinstance(args.seed, int) and 0 <= args.seed < 2**32):
        raise DataError(f"seed must be an integer in 0..{2**32 - 1}, got {args.seed!r}")
    if args.robot_file is not None:
        from bendmap.robotfile import load_robot_file

        desc = load_robot_file(args.robot_file)
        if args.sections is not None and args.sections != desc.n_sections:
            raise DataError(f"--sections {args.sections} disagrees with {args.robot_file} "
                            f"({desc.n_sections} sections)")
    else:
        desc = default_robot(check_n_sections(args.sections))
    from bendmap.validation.section_targets import targets_from_csv

    # no --section-grid: the validation's own default, the grid scaled to the robot
    targets = None if args.section_grid is None else \
        targets_from_csv(args.section_grid, desc.n_sections)
    smap = calibrated_sections_map(desc)
    result = run_section_validation(smap, method, description=desc, targets=targets,
                                    seed=args.seed,
                                    noise_free=args.noise_free,
                                    window_samples=args.window_samples, robot_name=args.robot)
    _warn_not_commanded(result)
    if args.out:
        write_section_result(result, args.out)
    if args.json:
        doc = section_result_to_dict(result)
        print_json({"summary": doc["summary"], "section_summaries": doc["section_summaries"],
                    "n_sections": result.n_sections, "method": method, "meta": doc["meta"],
                    "rows": doc["rows"]})
    else:
        print(render_section_markdown(result))
        print(section_comparison([result]))
    return 0
