"""Why the reference map misses Table 4 (issue 14 item 4): the map, the twin and the paper
per point, and smoother rules across the map's T_l levels.

Per point of Table 4 (T_l 150 / 400 / 800 g x theta 8 / 12 / 16 deg), Markdown to stdout:
the paper's T_s, the noise-free twin's (staircase mid-line, event by event), the twin's own
values at the map's T_l levels interpolated linearly (what the map's rule costs on exact
level values), the shipped reference map, and the map fitted to noise-free sweeps. Then the
map's level values against the twin's (each level is one sweep, one trial's scatter). Then
Tables 4 / 5 / 6 T_s rel. RMS with the map's linear rule and with least-squares polynomials
of degree 1-3 in T_l through every level's value at the point's theta, and PCHIP, on the
reference sweeps and on ``--sweep-seeds`` other draws of them.

    python3 benchmarks/table4_map.py [--sweep-seeds 1 2 3 4 5 6 7 8]
"""

from __future__ import annotations

import argparse

import _bench  # noqa: F401  (puts the tree's src first)
import numpy as np
from scipy.interpolate import PchipInterpolator

from bendmap import published
from bendmap.reference import reference_map
from bendmap.statics.curve import ts_from_curve
from bendmap.statics.map import map_from_sweeps
from bendmap.twin.branch import BendEvents, bend_events, ts_at_theta_from_events
from bendmap.twin.generate import sweeps_from_twin
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.noise import NOISE_FREE
from bendmap.twin.params import shipped_twin_params

RULES = ("linear (the map)", "LSQ degree 1", "LSQ degree 2", "LSQ degree 3", "PCHIP")


def twin_ts(p, tls, thetas) -> np.ndarray:
    """Noise-free 1-unit twin T_s [gf] at (T_l, theta), rows T_l."""
    js = joint_set_from_params(p, [1] * len(tls))
    ev = bend_events(js, np.asarray(tls, float), theta_max_deg=max(thetas) + 0.5, min_step_g=1.0)
    return np.array([[ts_at_theta_from_events(BendEvents(ev.ts_g[i:i + 1], ev.theta_deg[i:i + 1],
                                                         ev.tl_g[i:i + 1]), np.array([th]),
                                              extrapolate=True)[0] for th in thetas]
                     for i in range(len(tls))])


def level_values(um, theta: float) -> np.ndarray:
    """Each level curve's T_s at ``theta`` (NaN outside its range)."""
    return np.array([ts_from_curve(c, np.array([theta]))[0]
                     if c.theta_min_deg - 1e-9 <= theta <= c.theta_max_deg + 1e-9 else np.nan
                     for c in um.curves])


def ts_by_rule(smap, n: int, unit: str, theta: float, tl: float, rule: str) -> float:
    if rule == RULES[0]:
        return float(smap.ts_from_theta(theta, tl, n_units=n, unit=unit, errors="nan"))
    um = smap.unit_map(n, unit)
    lv = level_values(um, theta)
    ok = np.isfinite(lv)
    if rule == "PCHIP":
        return float(PchipInterpolator(um.levels_g[ok], lv[ok])(tl))
    deg = int(rule[-1])
    return float(np.polyval(np.polyfit(um.levels_g[ok], lv[ok], deg), tl)) if ok.sum() > deg \
        else float("nan")


def rms_by_rule(smap, rule: str) -> list[float]:
    out = []
    for n in (1, 2, 3):
        pub = published.inverse_statics_table(n)
        rel = [ts_by_rule(smap, n, str(u), th, tl, rule) / ts - 1
               for u, th, tl, ts in zip(pub["unit"], pub["theta_target_deg"], pub["tl_g"],
                                        pub["ts_g"], strict=True) if np.isfinite(ts)]
        out.append(float(100 * np.sqrt(np.mean(np.square(np.nan_to_num(rel, nan=1.0))))))
    return out


def points_table(p, smap, clean) -> None:
    pub = published.inverse_statics_table(1)
    levels = smap.unit_map(1, "unit").levels_g
    tls, ths = sorted(set(pub["tl_g"].tolist())), sorted(set(pub["theta_target_deg"].tolist()))
    tw, tw_lev = twin_ts(p, tls, ths), twin_ts(p, levels, ths)
    print("| T_l [g] | theta [deg] | paper [g] | twin [g] (%) | twin's levels, linear (%) "
          "| reference map (%) | map of noise-free sweeps (%) |")
    print("| ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    cols: list[list[float]] = [[], [], [], []]
    for i, tl in enumerate(tls):
        for j, th in enumerate(ths):
            ts = float(pub["ts_g"][(pub["tl_g"] == tl) & (pub["theta_target_deg"] == th)][0])
            vals = [tw[i, j], float(np.interp(tl, levels, tw_lev[:, j])),
                    ts_by_rule(smap, 1, "unit", th, tl, RULES[0]),
                    ts_by_rule(clean, 1, "unit", th, tl, RULES[0])]
            for c, v in zip(cols, vals, strict=True):
                c.append(v / ts - 1)
            print(f"| {tl:g} | {th:g} | {ts:.0f} | " + " | ".join(
                f"{v:.0f} ({100 * (v / ts - 1):+.1f})" for v in vals) + " |")
    print("| RMS [%] | | | " + " | ".join(f"{100 * np.sqrt(np.mean(np.square(c))):.2f}"
                                          for c in cols) + " |")
    um = smap.unit_map(1, "unit")
    print("\nThe reference map's level values against the noise-free twin's [%], theta "
          + " / ".join(f"{t:g}" for t in ths) + " deg: " + "; ".join(
              f"{tl:g} g " + " / ".join(f"{100 * (level_values(um, th)[k] / tw_lev[k, j] - 1):+.1f}"
                                        for j, th in enumerate(ths))
              for k, tl in enumerate(levels)))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep-seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5, 6, 7, 8])
    args = ap.parse_args()
    p = shipped_twin_params()
    smap = reference_map()
    points_table(p, smap, map_from_sweeps(sweeps_from_twin(p, sizes=(1,), noise=NOISE_FREE)))
    draws = [("reference", smap)] + [(f"draw {s}", map_from_sweeps(sweeps_from_twin(p, seed=s)))
                                     for s in args.sweep_seeds]
    print("\n| rule across T_l levels | reference Tables 4 / 5 / 6 [%] | other draws, Table 4 "
          "mean / max [%] | other draws, Tables 5 / 6 mean [%] | draws where Table 4 is "
          "better than linear |")
    print("| --- | ---: | ---: | ---: | ---: |")
    base = [rms_by_rule(m, RULES[0]) for _, m in draws]
    for rule in RULES:
        got = base if rule == RULES[0] else [rms_by_rule(m, rule) for _, m in draws]
        other = np.array(got[1:])
        better = sum(g[0] < b[0] for g, b in zip(got[1:], base[1:], strict=True))
        print(f"| {rule} | " + " / ".join(f"{v:.2f}" for v in got[0]) + " | "
              + (f"{other[:, 0].mean():.2f} / {other[:, 0].max():.2f} | "
                 f"{other[:, 1].mean():.2f} / {other[:, 2].mean():.2f} | "
                 f"{better} of {len(other)} |" if len(other) else "| | |"), flush=True)


if __name__ == "__main__":
    main()
