"""Subcommands of the statics core: ``fit``, ``inverse``, ``forward``, ``solve``.

``fit`` runs in :mod:`bendmap._cli._fit`; which options a query takes, for each kind of map,
is checked in :mod:`bendmap._cli._query_options`.

Where ``MAP.json`` is left out, the map built from the embedded reference data
(:func:`bendmap.reference.reference_map`) is used. ``--json`` output has units in the names.
"""

from __future__ import annotations

import argparse
import logging

from bendmap._cli._common import add_map, add_out, add_units, print_json
from bendmap._cli._fit import cmd_fit
from bendmap._cli._query_options import (
    batch_or_check,
    check_tension,
    load_any_map_arg,
    refuse_other_kind,
    single_values,
    unit_for,
)
from bendmap.errors import DataError
from bendmap.naming import DIRECTIONS, check_n_units, unit_names

__all__ = ["register"]

log = logging.getLogger("bendmap.cli")


def _add_map_args(p: argparse.ArgumentParser, units_help: str = "robot size, number of units "
                  "(required unless MAP.json is a sections map)") -> None:
    add_map(p)
    add_units(p, units_help)
    p.add_argument("--direction", choices=DIRECTIONS, default="bend",
                   help="branch of the map (default: bend)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _add_batch_args(p: argparse.ArgumentParser, columns: str) -> None:
    p.add_argument("--input", metavar="QUERIES.csv",
                   help=f"answer every row of a CSV table (columns {columns}) at once")
    add_out(p, "OUT.csv", "--input: write the answers here (the inputs, the answer columns "
            "and a status; default: print them)", old=())


def register(subparsers) -> None:
    """Add the ``fit``, ``inverse``, ``forward`` and ``solve`` parsers."""
    p = subparsers.add_parser("fit", help="fit a statics map to a sweep CSV file",
                              description="Detect onsets, fit the curves and save the map. "
                              "Multi-section sweeps (a section column: bendmap simulate "
                              "--sections/--robot-file) give a sections map; give them the "
                              "--robot-file they were simulated or acquired with.")
    p.add_argument("sweeps", metavar="SWEEPS.csv", help="sweep table (bendmap.sweeps format)")
    add_out(p, "MAP.json", "the map file to write", required=True)
    p.add_argument("--criterion", choices=("aicc", "bic", "cv"), default="aicc",
                   help="order selection criterion (default: aicc)")
    p.add_argument("--no-piecewise", action="store_true", help="never use two pieces")
    p.add_argument("--json", action="store_true", help="machine-readable summary")
    p.add_argument("--robot-file", default=None, metavar="ROBOT.toml",
                   help="multi-section sweeps: the robot they come from (its tendon arms; "
                   "without it the arms of paper units, whatever robot the sweeps are of)")
    p.add_argument("--stop-deg", type=float, default=None, metavar="DEG",
                   help="the joints' mechanical stop [deg]: no calibrated angle range passes it "
                   "(default: the paper unit's 19.1)")
    p.set_defaults(func=cmd_fit)

    p = subparsers.add_parser(
        "inverse", help="T_s that bends a unit to theta at T_l",
        description="The T_s [g] that bends --unit to --theta [deg] at --tl [g] (one query), or "
        "every row of --input QUERIES.csv; for a multi-section map, the T_s of every section "
        "that bends the sections to --section-bend at --tl. Without MAP.json the map of the "
        "embedded reference data is used.")
    _add_map_args(p)
    p.add_argument("--unit", metavar="NAME", help="unit name (default for n = 1: unit)")
    p.add_argument("--theta", type=float, default=None, metavar="DEG",
                   help="target angle of --unit [deg]")
    p.add_argument("--section-bend", default=None, metavar="DEG,..",
                   help="sections map: the target bend of every section, distal first [deg]")
    p.add_argument("--tl", metavar="G",
                   help="T_l [g]; for a sections map one for all sections or one per section")
    p.add_argument("--extrapolate", action="store_true",
                   help="allow queries outside the calibrated domain")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--from-state", default=None, metavar="STATE.json",
                   help="sections map with releasing branches: command the sections from this "
                   "state (tensions applied, every joint's angle; bendmap.sections_state), "
                   "predicting the ramp with friction's hold")
    g.add_argument("--from-rest", action="store_true",
                   help="sections map with releasing branches: the same from rest (every "
                   "section at T_s = T_l, straight)")
    p.add_argument("--state-out", default=None, metavar="STATE.json",
                   help="with --from-state or --from-rest: write the state the map predicts "
                   "after the command (the next call's --from-state)")
    _add_batch_args(p, "n_units, unit, theta_deg, tl_g")
    p.set_defaults(func=cmd_inverse)

    p = subparsers.add_parser(
        "forward", help="angles of every unit at (T_l, T_s)",
        description="Every unit's angle [deg] at --tl and --ts [g] (one query), or every row "
        "of --input QUERIES.csv; for a multi-section map, one T_l and T_s per section (distal "
        "first) and every section's bend. Without MAP.json the map of the embedded reference "
        "data is used.")
    _add_map_args(p)
    p.add_argument("--tl", metavar="G", help="T_l [g] (sections map: G,G,..)")
    p.add_argument("--ts", metavar="G", help="T_s [g] (sections map: G,G,..)")
    _add_batch_args(p, "n_units, tl_g, ts_g")
    p.set_defaults(func=cmd_forward)

    p = subparsers.add_parser(
        "solve", help="control modes: two of thetas, T_l, T_s given",
        description="Give two of a unit's angle, T_l and T_s (--given, twice) and get the "
        "rest: the control modes of the map (bendmap.statics.modes).")
    _add_map_args(p, "robot size, number of units (required)")
    p.add_argument("--given", action="append", default=[], metavar="NAME=VALUE",
                   help="a given value, twice: theta_<unit>=DEG [deg], tl=G [g], ts=G [g]")
    p.set_defaults(func=cmd_solve)


def cmd_inverse(args) -> int:
    from bendmap.statics.sections import SectionsMap

    smap = load_any_map_arg(args.map)
    if not isinstance(smap, SectionsMap):
        for flag, given in (("--from-state", args.from_state is not None),
                            ("--from-rest", args.from_rest), ("--state-out", args.state_out)):
            if given:
                raise DataError(f"{flag}: only for a multi-section map (bendmap fit of "
                                "multi-section sweeps)")
    refuse_other_kind(args, smap)
    done = batch_or_check(args, smap, "inverse", ("tl",))
    if done is not None:
        return done
    if isinstance(smap, SectionsMap):
        from bendmap._cli._sections import inverse_sections

        return inverse_sections(args, smap)
    if args.theta is None:
        raise DataError("--theta DEG is required for a statics map of single-section robots")
    n, (tl,) = single_values(args, "tl")
    unit = unit_for(n, args.unit)
    tl = check_tension(tl, "--tl")
    um = smap.unit_map(n, unit, args.direction)
    ts = um.ts_from_theta(args.theta, tl, extrapolate=args.extrapolate)
    extrapolated = bool(um.feasibility(args.theta, tl) != 0)
    if not ts >= 0.0:
        lo, hi = um.theta_range_deg(min(max(tl, um.levels_g[0]), um.levels_g[-1]))
        raise DataError(
            f"theta={args.theta:g} deg at T_l={tl:g} g extrapolates to T_s={ts:.4g} g, below "
            f"zero: no tension can reach it (calibrated: T_l {um.levels_g[0]:g}.."
            f"{um.levels_g[-1]:g} g, theta {lo:.4g}..{hi:.4g} deg at the nearest level)")
    if args.json:
        print_json({"ts_g": ts, "theta_deg": args.theta, "tl_g": tl, "n_units": n,
                    "unit": unit, "direction": args.direction,
                    "status": "extrapolated" if extrapolated else "ok",
                    "extrapolated": extrapolated})
    else:
        print(f"T_s = {ts:.2f} g  (n_units={n}, unit={unit}, theta={args.theta:g} deg, "
              f"T_l={tl:g} g)")
        if extrapolated:
            log.warning(f"warning: theta={args.theta:g} deg at T_l={tl:g} g is outside the "
                        "calibrated domain; T_s is extrapolated")
    return 0


def _print_state(theta: dict, tl: float, ts: float) -> None:
    for u, v in theta.items():
        print(f"theta_{u} = {v:.3f} deg")
    print(f"T_l = {tl:.2f} g, T_s = {ts:.2f} g")


def cmd_forward(args) -> int:
    from bendmap.statics.sections import SectionsMap

    smap = load_any_map_arg(args.map)
    refuse_other_kind(args, smap)
    done = batch_or_check(args, smap, "forward", ("tl", "ts"))
    if done is not None:
        return done
    if isinstance(smap, SectionsMap):
        from bendmap._cli._sections import forward_sections

        return forward_sections(args, smap)
    n, (tl, ts) = single_values(args, "tl", "ts")
    tl = check_tension(tl, "--tl")
    ts = check_tension(ts, "--ts")
    theta = smap.theta_from_ts(tl, ts, n_units=n, direction=args.direction)
    ts_max = smap.ts_calibrated_max_g(tl, n_units=n, direction=args.direction)
    extrapolated = ts > ts_max
    if args.json:
        print_json({"theta_deg": theta, "tl_g": tl, "ts_g": ts, "n_units": n,
                    "direction": args.direction,
                    "status": "above_calibrated_range" if extrapolated else "ok",
                    "extrapolated": extrapolated, "ts_calibrated_max_g": ts_max})
    else:
        _print_state(theta, tl, ts)
        if extrapolated:
            log.warning(f"warning: T_s={ts:g} g is above the calibrated range at T_l={tl:g} g "
                        f"(up to {ts_max:.0f} g): the angles are held at the largest calibrated "
                        "ones, not measured")
    return 0


def _check_given_count(pairs: list[str], n: int) -> None:
    """``--given`` twice, in the names the user types (theta_<unit>, tl, ts)."""
    names = ", ".join(["tl", "ts"] + [f"theta_{u}" for u in unit_names(n)])
    typed = [p.split("=", 1)[0].strip() for p in pairs]
    if len(pairs) != 2:
        got = f"{len(pairs)}: {', '.join(pairs)}" if pairs else "none"
        raise DataError(f"--given: give exactly two values, e.g. --given theta_"
                        f"{unit_names(n)[-1]}=12 --given tl=400; got {got} (names: {names})")
    if typed[0] == typed[1]:
        raise DataError(f"--given: {typed[0]} is given twice; give two different names of "
                        f"{names}")


def cmd_solve(args) -> int:
    from bendmap.statics.modes import given_from_pairs

    if args.units is None:
        raise DataError("--units N is required")
    n = check_n_units(args.units)
    given = given_from_pairs(args.given, n)  # NAME=VALUE format first
    _check_given_count(args.given, n)
    smap = load_any_map_arg(args.map)
    if not hasattr(smap, "solve"):
        raise DataError(f"{args.map}: a multi-section map; solve takes a single-section statics "
                        "map (for sections use inverse --section-bend or forward)")
    sol = smap.solve(n, given, direction=args.direction)
    if args.json:
        print_json({"theta_deg": sol.theta_deg, "tl_g": sol.tl_g, "ts_g": sol.ts_g,
                    "given": sol.given, "residual_deg": sol.residual_deg,
                    "alternatives_tl_g": list(sol.alternatives_tl_g), "n_units": n})
    else:
        _print_state(sol.theta_deg, sol.tl_g, sol.ts_g)
    return 0
