"""Why the reference map misses Table 4 (issue 14 item 4): the map, the twin and the paper
per point, and smoother rules across the map's T_l levels.

Per point of Table 4 (T_l 150 / 400 / 800 g x theta 8 / 12 / 16 deg), Markdown to stdout:
the paper's T_s, the noise-free twin's (staircase mid-line, event by event), the twin's own
values at the map's T_l levels interpolated linearly (what the map's rule costs on exact
level values), the shipped reference map, and the map fitted to noise-free sweeps. Then the
map's level values against the twin's (each level is one sweep, one trial's scatter). Then
Tables 4 / 5 / 6 T_s rel. RMS with the map's linear rule and with least-squares polynomials
of degree 1-3 in T_l through every level's value at the point's theta, and PCHIP, on the
reference sweeps and on ``--sweep-seeds`` other draws of them, and where the reference draw's
Table 4 falls among the other draws' (mean, sd, percentiles, how many meet 5 %).

With ``--fit KEY=VALUE ...`` (repeatable: one variant of
:class:`~bendmap.statics.fit_settings.FitSettings` per ``--fit``), every draw is also refitted
with each variant and the map's own rule (linear across the levels) is scored: Tables 4 / 5 / 6
T_s rel. RMS per draw, their mean over all draws and over the other draws, and the draws where
a variant beats the default fit; the same for the map against the noise-free twin at Table 4's
points (whether a variant follows the robot more closely or only moves towards the paper);
then the R^2 of the reference draw's bending curves, per 1-unit level and as the mean per
robot size, beside the paper's means (0.9961 / 0.9939 / 0.9914), and the map of noise-free
sweeps against the paper. The reference draw is refitted as
:func:`bendmap.reference.reference_map` fits it (clipped at the unit's stop), the other draws
as this script has always fitted them (not clipped). Values: ``orders=3,4,5``,
``piecewise=false``, numbers and names as the field takes them.

    python3 benchmarks/table4_map.py [--sweep-seeds 1 2 3 4 5 6 7 8]
        [--fit criterion=bic --fit orders=3,4,5,6,7 ...]
"""

from __future__ import annotations

import argparse
import dataclasses

import _bench  # noqa: F401  (puts the tree's src first)
import numpy as np
from scipy.interpolate import PchipInterpolator

from bendmap import published
from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT
from bendmap.reference import reference_map, reference_sweeps
from bendmap.statics.curve import ts_from_curve
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.map import map_from_sweeps
from bendmap.sweeps.table import Sweeps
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


def fit_settings_from_pairs(pairs: list[str]) -> FitSettings:
    """FitSettings from ``KEY=VALUE`` strings (ValueError naming the key and the valid ones)."""
    base = FitSettings()
    fields = {f.name for f in dataclasses.fields(FitSettings)}
    kw: dict[str, object] = {}
    for pair in pairs:
        key, sep, text = pair.partition("=")
        if not sep or key not in fields:
            raise ValueError(f"--fit {pair!r}: expected KEY=VALUE with KEY one of "
                             f"{', '.join(sorted(fields))}")
        default = getattr(base, key)
        try:
            if isinstance(default, tuple):
                kw[key] = tuple(int(v) for v in text.split(","))
            elif isinstance(default, bool):
                if text.lower() not in ("true", "false"):
                    raise ValueError("true or false")
                kw[key] = text.lower() == "true"
            else:
                kw[key] = type(default)(text)
        except ValueError as exc:
            kind = "comma-separated integers" if isinstance(default, tuple) else \
                type(default).__name__
            raise ValueError(f"--fit {pair!r}: {key} takes {kind} ({exc})") from None
    return dataclasses.replace(base, **kw)  # type: ignore[arg-type]


def fit_label(st: FitSettings) -> str:
    """The fields of ``st`` that differ from the default fit, as KEY=VALUE."""
    base = FitSettings()
    diff = [f"{k}={','.join(map(str, v)) if isinstance(v, tuple) else v}"
            for k in (f.name for f in dataclasses.fields(FitSettings))
            if (v := getattr(st, k)) != getattr(base, k)]
    return " ".join(diff) or "default"


def rms_against_twin(p, smap) -> float:
    """Rel. RMS [%] of the map's T_s (its own rule) against the noise-free 1-unit twin's at
    Table 4's points: how closely the map follows the robot its sweeps come from."""
    pub = published.inverse_statics_table(1)
    tls, ths = sorted(set(pub["tl_g"].tolist())), sorted(set(pub["theta_target_deg"].tolist()))
    tw = twin_ts(p, tls, ths)
    rel = [ts_by_rule(smap, 1, "unit", th, tl, RULES[0]) / tw[i, j] - 1
           for i, tl in enumerate(tls) for j, th in enumerate(ths)]
    return float(100 * np.sqrt(np.mean(np.square(rel))))


def fit_variants_tables(p, sweeps: list[tuple[str, Sweeps, float | None]],
                        variants: list[FitSettings]) -> None:
    """Tables 4 / 5 / 6 rel. RMS of every draw refitted with each variant, the maps against
    the noise-free twin at Table 4's points, and R^2."""
    rows = [FitSettings(), *variants]
    clean = sweeps_from_twin(p, noise=NOISE_FREE)
    got = {}  # variant index -> array (draw, table 4 / 5 / 6 against the paper, 4 against the twin)
    r2 = {}
    clean_rms = {}
    for i, st in enumerate(rows):
        maps = [map_from_sweeps(sw, st, stop_deg=stop) for _, sw, stop in sweeps]
        got[i] = np.array([[*rms_by_rule(m, RULES[0]), rms_against_twin(p, m)] for m in maps])
        r2[i] = maps[0]
        clean_rms[i] = rms_by_rule(map_from_sweeps(clean, st), RULES[0])
    names = [name for name, _, _ in sweeps]
    titles = [f"Table {t} T_s rel. RMS [%] against the paper" for t in (4, 5, 6)] + [
        "Table 4's points, T_s rel. RMS [%] against the noise-free twin (not the paper)"]
    for t, title in enumerate(titles):
        print(f"\n{title}, the map's rule, each draw refitted:\n")
        print("| fit settings | " + " | ".join(names) + f" | mean of {len(names)} | mean of "
              f"the {len(names) - 1} others | draws better than default |")
        print("| --- |" + " ---: |" * (len(names) + 3))
        for i, st in enumerate(rows):
            v = got[i][:, t]
            better = "-" if i == 0 else f"{int(np.sum(v < got[0][:, t]))} of {len(v)}"
            print(f"| {fit_label(st)} | " + " | ".join(f"{x:.2f}" for x in v)
                  + f" | {v.mean():.2f} | {v[1:].mean() if len(v) > 1 else float('nan'):.2f} "
                  f"| {better} |", flush=True)
    print(f"\nR^2 of the {names[0]} draw's bending curves: per 1-unit T_l level, and the mean "
          "per robot size (the paper: 0.9961 / 0.9939 / 0.9914); and the map of noise-free sweeps "
          "against the paper:\n")
    um = r2[0].unit_map(1, "unit")
    print("| fit settings | " + " | ".join(f"{tl:g} g" for tl in um.levels_g)
          + " | mean 1 / 2 / 3 units | map of noise-free sweeps, Tables 4 / 5 / 6 [%] |")
    print("| --- |" + " ---: |" * (len(um.levels_g) + 2))
    for i, st in enumerate(rows):
        m = r2[i]
        per = [c.r2 for c in m.unit_map(1, "unit").curves]
        means = [np.mean([c.r2 for u in m.unit_maps if u.n_units == n and u.direction == "bend"
                          for c in u.curves]) for n in (1, 2, 3)]
        print(f"| {fit_label(st)} | " + " | ".join(f"{x:.4f}" for x in per) + " | "
              + " / ".join(f"{x:.4f}" for x in means) + " | "
              + " / ".join(f"{x:.2f}" for x in clean_rms[i]) + " |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sweep-seeds", type=int, nargs="*", default=[1, 2, 3, 4, 5, 6, 7, 8])
    ap.add_argument("--fit", nargs="+", action="append", default=[], metavar="KEY=VALUE",
                    help="a FitSettings variant to refit every draw with (repeatable)")
    args = ap.parse_args()
    try:
        variants = [fit_settings_from_pairs(v) for v in args.fit]
    except (ValueError, DataError) as exc:
        ap.error(str(exc))
    p = shipped_twin_params()
    smap = reference_map()
    points_table(p, smap, map_from_sweeps(sweeps_from_twin(p, sizes=(1,), noise=NOISE_FREE)))
    sweeps: list[tuple[str, Sweeps, float | None]] = [
        ("reference", reference_sweeps(), PAPER_UNIT.max_bend_deg)] + [
        (f"draw {s}", sweeps_from_twin(p, seed=s), None) for s in args.sweep_seeds]
    draws = [("reference", smap)] + [(name, map_from_sweeps(sw)) for name, sw, _ in sweeps[1:]]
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
    if len(base) > 1:
        t4 = np.array([b[0] for b in base[1:]])
        rank = int(np.sum(t4 < base[0][0]))
        print(f"\nTable 4 of the map (linear rule) over the {len(t4)} other draws: mean "
              f"{t4.mean():.2f} %, sd {t4.std(ddof=1) if len(t4) > 1 else 0.0:.2f}, percentiles "
              "5 / 50 / 95 " + " / ".join(f"{q:.2f}" for q in np.percentile(t4, [5, 50, 95]))
              + f" %; {int(np.sum(t4 <= 5.0))} of {len(t4)} at or under 5 %; the reference draw "
              f"({base[0][0]:.2f} %) is above {rank} of them", flush=True)
    if variants:
        fit_variants_tables(p, sweeps, variants)


if __name__ == "__main__":
    main()
