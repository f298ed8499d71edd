"""``bendmap fit``: detect onsets, fit the curves, save the map and print (or ``--json``) the
onset tables (Tables 1-3 analogues) and the R^2 of every curve. Multi-section sweeps go to
:func:`bendmap._cli._sections.fit_sections`. The parser is in :mod:`bendmap._cli.core`.
"""

from __future__ import annotations

import numpy as np

from bendmap._cli._common import print_json
from bendmap.naming import unit_names

__all__ = ["cmd_fit"]


def _r2_summary(smap) -> dict:
    from bendmap.published import PUBLISHED_R2_MEAN

    out: dict[str, dict] = {}
    for n in smap.sizes():
        for d in smap.directions(n):
            curves = [c for u in unit_names(n) for c in smap.unit_map(n, u, d).curves]
            r2 = np.array([c.r2 for c in curves])
            out.setdefault(str(n), {})[d] = {
                "r2_mean": float(r2.mean()), "r2_min": float(r2.min()),
                "n_curves": len(curves), "n_two_piece": sum(len(c.pieces) == 2 for c in curves),
                "non_monotone": [f"{c.unit}@{c.tl_g:g}g" for c in curves if not c.monotone],
                "published_r2_mean": PUBLISHED_R2_MEAN.get(n) if d == "bend" else None,
            }
    return out


def _published_onsets(n: int) -> dict:
    """(T_l, unit) -> (T_s, theta) of the paper's Tables 1-3 (empty for other sizes)."""
    from bendmap import published

    if n not in (1, 2, 3):
        return {}
    t = published.onset_table(n)
    return {(float(tl), str(u)): (float(ts), float(th)) for tl, u, ts, th in zip(
        t["tl_g"], t["unit"], t["ts_onset_g"], t["theta_after_deg"], strict=True)}


def _onset_tables(smap, sweeps) -> dict[str, dict[str, np.ndarray]]:
    """Tables 1-3 analogues per size from the map's onsets (detected once, when the map was
    built), with the number of sweeps behind each row."""
    from bendmap.viz.data import onset_tables_from_map

    out = {}
    for n, t in onset_tables_from_map(smap).items():
        bend = sweeps.mask(n_units=n, direction="bend")
        counts = [np.unique(sweeps.sweep_id[bend & (sweeps.unit == u) & (sweeps.tl_g == tl)]).size
                  for tl, u in zip(t["tl_g"], t["unit"], strict=True)]
        out[str(n)] = {**t, "n_sweeps": np.asarray(counts)}
    return out


def _check_options_for(sweeps, args) -> None:
    """Refuse the options that the kind of sweeps in the file does not use (they were ignored):
    the fit settings and the stop for multi-section sweeps (each section's map is fitted with
    the default settings), ``--robot-file`` for the sweeps of one section."""
    from bendmap.errors import DataError

    if sweeps.section is None:
        if getattr(args, "robot_file", None):
            raise DataError(f"{args.sweeps}: sweeps of one section (no section column); "
                            "--robot-file is for multi-section sweeps (bendmap simulate "
                            "--robot-file), leave it out")
        return
    given = [o for o, on in (("--criterion", args.criterion != "aicc"),
                             ("--no-piecewise", bool(args.no_piecewise)),
                             ("--stop-deg", args.stop_deg is not None)) if on]
    if given:
        raise DataError(f"{args.sweeps}: multi-section sweeps; {', '.join(given)} not used: "
                        "each section's map is fitted with the default settings (give the "
                        "robot with --robot-file ROBOT.toml, or leave them out)")


def cmd_fit(args) -> int:
    from bendmap.statics.fit_settings import FitSettings
    from bendmap.statics.io import save_map
    from bendmap.statics.map import map_from_sweeps
    from bendmap.sweeps.io import read_sweeps

    sweeps = read_sweeps(args.sweeps)
    _check_options_for(sweeps, args)
    if sweeps.section is not None:
        from bendmap._cli._sections import fit_sections

        return fit_sections(args, sweeps)
    from bendmap.geometry import PAPER_UNIT

    settings = FitSettings(criterion=args.criterion, piecewise=not args.no_piecewise)
    stop = PAPER_UNIT.max_bend_deg if args.stop_deg is None else args.stop_deg
    smap = map_from_sweeps(sweeps, settings, stop_deg=stop)  # the range never passes the stop
    onsets = _onset_tables(smap, sweeps)
    summary = _r2_summary(smap)
    save_map(smap, args.out)  # last: a fit that fails leaves no map file behind
    if args.json:
        print_json({"map": str(args.out), "source_sha256": smap.source_sha256,
                    "onset": {n: [dict(zip(t, row, strict=True)) for row in zip(*t.values(),
                                                                              strict=True)]
                              for n, t in onsets.items()},
                    "r2": summary})
        return 0
    for n, t in onsets.items():
        published = _published_onsets(int(n))
        print(f"Onset of bending, n_units={n} (paper: Table {n})")
        print(f"  {'T_l [gf]':>8}  {'unit':<9} {'T_s [gf]':>8} {'theta [deg]':>11}   "
              f"{'paper T_s':>9} {'theta':>6}")
        for tl, u, ts, th in zip(t["tl_g"], t["unit"], t["ts_onset_g"], t["theta_after_deg"],
                                 strict=True):
            p_ts, p_th = published.get((float(tl), str(u)), (float("nan"), float("nan")))
            paper_cols = (f"{p_ts:9.0f} {p_th:6.1f}" if np.isfinite(p_ts) else f"{'-':>9} "
                          f"{'-':>6}")
            print(f"  {tl:8.0f}  {u:<9} {ts:8.0f} {th:11.2f}   {paper_cols}")
    print("Curve fits (R^2 of T_s(theta) per curve)")
    for n, by_dir in summary.items():
        for d, s in by_dir.items():
            pub = s["published_r2_mean"]
            cmp = f" (paper: {pub:.4f})" if pub is not None else ""
            mono = ", non-monotone: " + ", ".join(s["non_monotone"]) if s["non_monotone"] else (
                ", all monotone")
            print(f"  n_units={n} {d:<7}: mean R^2 {s['r2_mean']:.4f}{cmp}, min "
                  f"{s['r2_min']:.4f}, {s['n_two_piece']}/{s['n_curves']} two-piece{mono}")
    print(f"wrote {args.out}")
    return 0
