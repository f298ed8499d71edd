"""The multi-section forms of ``simulate``, ``fit``, ``forward`` and ``inverse``.

    bendmap simulate --sections S -o SWEEPS.csv [--seed N] [--robot-file ROBOT.toml]
    bendmap fit SWEEPS.csv -o MAP.json [--robot-file ROBOT.toml]   (multi-section sweeps)
    bendmap forward MAP.json --tl G,G,.. --ts G,G,.. [--json]      (a sections map)
    bendmap inverse MAP.json --section-bend DEG,.. --tl G[,G,..] [--json]
    bendmap inverse MAP.json --section-bend DEG,.. --tl G[,..] --from-state STATE.json|--from-rest
                    [--state-out NEXT.json] [--json]

Per-section values are comma-separated, distal first (``docs/multisection.md``).
"""

from __future__ import annotations

import argparse
import logging
from typing import Any

import numpy as np

from bendmap._cli._common import floats_from_text, print_json
from bendmap.errors import DataError

__all__ = ["robot_from_args", "run_simulate_sections", "fit_sections", "forward_sections",
           "inverse_sections"]

log = logging.getLogger("bendmap.cli")


def robot_from_args(args: argparse.Namespace) -> Any:
    """The robot of ``--robot-file`` (checked against ``--sections`` when both are given), or
    ``--sections`` sections of three paper units."""
    from bendmap.robot import default_robot
    from bendmap.robotfile import load_robot_file

    n = getattr(args, "sections", None)
    if getattr(args, "robot_file", None):
        desc = load_robot_file(args.robot_file)
        if n is not None and n != desc.n_sections:
            raise DataError(f"--sections {n} disagrees with {args.robot_file}: "
                            f"{desc.n_sections} sections")
        return desc
    if n is None:
        raise DataError("give --sections S or --robot-file ROBOT.toml")
    return default_robot(n)


def run_simulate_sections(args: argparse.Namespace) -> int:
    from bendmap.sweeps.io import write_sweeps
    from bendmap.twin.generate import REFERENCE_SEED
    from bendmap.twin.noise import noise_from_name
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    if args.tl is not None:
        raise DataError("--tl: the T_l levels of a multi-section robot are per section: give "
                        "them as tl_levels_g in --robot-file")
    desc = robot_from_args(args)
    seed = REFERENCE_SEED if args.seed is None else args.seed
    step = args.record_every / 3  # the default 6 g: the twin's default 2 g increments
    sw = section_sweeps_from_twin(desc, noise=noise_from_name(args.noise, args.noise_scale),
                                  seed=seed, record_every_g=args.record_every, step_g=step)
    write_sweeps(args.out, sw, comments=(
        f"bendmap simulate: robot {desc.name!r}, {desc.n_sections} sections of "
        f"{','.join(map(str, desc.units_per_section))} units, seed {seed}, noise {args.noise}",))
    print(f"wrote {len(sw)} rows ({desc.n_sections} section{'s' * (desc.n_sections != 1)}) "
          f"to {args.out}")
    return 0


def fit_sections(args: argparse.Namespace, sweeps: Any) -> int:
    """Fit a :class:`~bendmap.statics.sections.SectionsMap` to multi-section sweeps and write
    it with the releasing branches of the same sweeps (schema version 2)."""
    from bendmap.robot import default_hole_radius_mm
    from bendmap.statics.io_sections import save_sections_map
    from bendmap.statics.section_release import sections_release_from_sweeps
    from bendmap.statics.sections import sections_map_from_sweeps
    from bendmap.sweeps.sections import units_per_section_of

    k = units_per_section_of(sweeps)
    if args.robot_file:
        desc = robot_from_args(args)
        if desc.units_per_section != k:
            raise DataError(f"{sweeps.source}: sections of {','.join(map(str, k))} units; "
                            f"{args.robot_file} describes {','.join(map(str, desc.units_per_section))}")
        arms = desc.hole_radius_mm
    else:
        arms = tuple(default_hole_radius_mm(j) for j in range(len(k)))
    smap = sections_map_from_sweeps(sweeps, arms)
    # bend-only sweeps give a map without releasing branches (release_joints null): the
    # composed forward and inverse work, the commander (--from-state) says what is missing
    has_release = bool(sweeps.mask(direction="release").any())
    release = sections_release_from_sweeps(sweeps, smap) if has_release else None
    save_sections_map(smap, args.out, release)
    out = {"map": str(args.out), "n_sections": smap.n_sections, "release_branches": has_release,
           "units_per_section": list(smap.units_per_section), "arm_mm": list(arms),
           "mu": smap.mu, "fit_rms_deg": smap.fit_rms_deg}
    if args.json:
        print_json(out)
    else:
        coupling = (f"mu = {smap.mu:.4f} (coupling fit RMS {smap.fit_rms_deg:.3f} deg)"
                    if smap.n_sections > 1 else "no coupling to fit")
        print(f"sections map: {smap.n_sections} section{'s' * (smap.n_sections != 1)}, "
              f"{coupling}"
              + ("" if has_release else "; no release sweeps, so no releasing branches "
                 "(inverse --from-state needs them)") + f"\nwrote {args.out}")
    return 0


def _per_section(text: str, option: str, n: int, *, one_for_all: bool) -> list[float]:
    v = list(floats_from_text(str(text), option))
    if len(v) == 1 and one_for_all:
        return v * n
    if len(v) != n:
        raise DataError(f"{option}: {len(v)} values for a map of {n} sections (give one per "
                        f"section, distal first{', or one for all' if one_for_all else ''})")
    return v


def forward_sections(args: argparse.Namespace, smap: Any) -> int:
    n = smap.n_sections
    tl = _per_section(args.tl, "--tl", n, one_for_all=True)
    ts = _per_section(args.ts, "--ts", n, one_for_all=False)
    fw = smap.forward(tl, ts)
    top, above = _calibrated_range(smap, tl, ts)
    theta = dict(zip(smap.unit_names, fw.theta_deg.tolist(), strict=True))
    if args.json:
        print_json({"theta_deg": theta, "section_bend_deg": fw.section_bend_deg.tolist(),
                    "tl_g": tl, "ts_g": ts,
                    "status": "above_calibrated_range" if any(above) else "ok",
                    "extrapolated": any(above), "ts_calibrated_max_g": top.tolist(),
                    "section_status": ["above_calibrated_range" if a else "ok" for a in above]})
        return 0
    for u, v in theta.items():
        print(f"theta_{u} = {v:.3f} deg")
    for j, b in enumerate(fw.section_bend_deg.tolist()):
        print(f"bend s{j + 1} = {b:.3f} deg  (T_l = {tl[j]:g} g, T_s = {ts[j]:g} g)")
    if any(above):
        log.warning("warning: " + "; ".join(_beyond_text(smap, j, tl[j], ts[j], top[j])
                                            for j in range(n) if above[j])
                    + ": the map's angles there are extrapolated, not measured")
    return 0


def _calibrated_range(smap: Any, tl: list[float], ts: list[float]
                      ) -> tuple[np.ndarray, list[bool]]:
    """Each section's largest calibrated tension at the smaller of its pair (T_l, or T_s
    where the section bends the other way; :meth:`SectionsMap.ts_calibrated_max_g`), and
    whether the larger of its pair lies above it (or the smaller outside its levels: NaN)."""
    lo, hi = np.minimum(tl, ts), np.maximum(tl, ts)
    top = smap.ts_calibrated_max_g(lo)
    return top, [not bool(h <= t) for h, t in zip(hi, top, strict=True)]


def _beyond_text(smap: Any, j: int, tl: float, ts: float, top: float) -> str:
    """One section's part of the warning line: the value, and the range it is beyond."""
    if not np.isfinite(top):
        lv = smap.section_maps[j].unit_maps[0].levels_g
        return (f"s{j + 1}: T_{'s' if ts < tl else 'l'}={min(tl, ts):g} g is outside the "
                f"section's calibrated T_l levels ({lv[0]:g}..{lv[-1]:g} g)")
    if ts >= tl:
        return (f"s{j + 1}: T_s={ts:g} g is above the calibrated range at T_l={tl:g} g "
                f"(up to {top:.0f} g)")
    return (f"s{j + 1}: T_l={tl:g} g is above the calibrated range at T_s={ts:g} g (up to "
            f"{top:.0f} g; the section bends the other way)")


def inverse_sections(args: argparse.Namespace, smap: Any) -> int:
    n = smap.n_sections
    if args.section_bend is None:
        raise DataError(f"--section-bend DEG,..: one target bend per section ({n}) is needed "
                        "for a sections map")
    bend = _per_section(args.section_bend, "--section-bend", n, one_for_all=False)
    tl = _per_section(args.tl, "--tl", n, one_for_all=True)
    if args.from_state is not None or args.from_rest:
        return _command_sections(args, bend, tl)
    if args.state_out is not None:
        raise DataError("--state-out: give --from-state STATE.json or --from-rest (the inverse "
                        "alone answers from rest on the bending branches and predicts no state)")
    ts = _ts_or_closest(smap, bend, tl)
    if args.json:
        print_json({"ts_g": ts, "tl_g": tl, "section_bend_deg": bend})
        return 0
    for j in range(n):
        print(f"s{j + 1}: T_s = {ts[j]:.2f} g  (T_l = {tl[j]:g} g, bend {bend[j]:g} deg)")
    return 0


def _ts_or_closest(smap: Any, bend: list[float], tl: list[float]) -> list[float]:
    """The inverse's T_s; a refusal says, in its one line, the closest T_s the inverse found
    and the section bends the map gives there (it said only that none was found)."""
    from bendmap.errors import InfeasibleError

    try:
        return [float(v) for v in smap.ts_from_section_bend(bend, tl)]
    except InfeasibleError as exc:
        best = (exc.closest or {}).get("ts_g")
        if best is None or not np.all(np.isfinite(best)):
            raise
        got = smap.forward(tl, best, errors="nan").section_bend_deg
        raise InfeasibleError(
            f"{exc}; closest found: --ts {','.join(f'{v:.0f}' for v in best)} bends the "
            f"sections {', '.join(f'{v:.1f}' for v in got)} deg (a section bend inside its "
            "units' onset gaps or past their stops is out of reach: ask another bend or T_l)",
            reason=exc.reason, closest=exc.closest) from None


def _command_sections(args: argparse.Namespace, bend: list[float], tl: list[float]) -> int:
    """``inverse --from-state|--from-rest``: the ramp-aware commander on the map's releasing
    branches (:func:`bendmap.statics.section_commander.command_from_state`)."""
    from bendmap.statics.io_sections import load_sections_release
    from bendmap.statics.io_state import load_state, save_state, state_to_dict
    from bendmap.statics.section_commander import SectionsState, command_from_state

    rel = load_sections_release(args.map)
    names, n = rel.smap.unit_names, rel.smap.n_sections
    if args.from_rest:
        state = SectionsState(tuple(tl), tuple(tl), (0.0,) * rel.n_joints)
    else:
        state = load_state(args.from_state, names, n)
    cmd = command_from_state(rel, state, bend, tl)
    if args.state_out is not None:
        save_state(cmd.state(), names, args.state_out)
    if args.json:
        print_json({"ts_g": list(cmd.ts_g), "tl_g": list(cmd.tl_g), "section_bend_deg": bend,
                    "route": cmd.route, "predicted_section_bend_deg": list(cmd.section_bend_deg),
                    "state": state_to_dict(cmd.state(), names)})
        return 0
    for j in range(n):
        print(f"s{j + 1}: T_s = {cmd.ts_g[j]:.2f} g  (T_l = {tl[j]:g} g, bend {bend[j]:g} deg, "
              f"predicted {cmd.section_bend_deg[j]:.2f} deg)")
    print(f"route: {cmd.route}" + (f"; state written to {args.state_out}"
                                   if args.state_out is not None else ""))
    return 0
