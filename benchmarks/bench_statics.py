"""Speed of the statics map: scalar latency and batched throughput of inverse and forward.

Every ratio is measured side by side in one run (interleaved rounds, median of the same-round
ratios, ``_bench.interleaved_times_s``). The single-query baseline is a plain-Python Horner loop
written for this benchmark (bisect the levels, pick the piece, Horner both curves, blend): the
strongest pure-Python implementation of the paper's method, not ``np.polyval`` (whose per-call
overhead would flatter the map 3x). It agrees with the map to the last bit.

Run from the repository root: ``python3 benchmarks/bench_statics.py [--n 1000000]``.
"""

from __future__ import annotations

import argparse
import bisect

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np
from _bench import emit, interleaved_times_s, median, median_ratio, row

from bendmap._compiled import backend
from bendmap.reference import reference_map, reference_sweeps
from bendmap.statics.map import map_from_sweeps


def horner_inverse(um):
    """A plain-Python inverse T_s(theta, T_l) of one unit map (no feasibility check)."""
    k = um.kernel
    levels = um.levels_g.tolist()
    inv = (1.0 / np.diff(um.levels_g)).tolist()
    brk = [tuple(r) for r in k.brk.tolist()]
    cen, scl = k.cen.tolist(), k.scl.tolist()
    coef = [tuple(reversed(col)) for col in k.coef.T.tolist()]  # highest power first
    top = len(levels) - 2

    def level(g, th):
        b0, b1, b2 = brk[g]
        p = 4 * g + (th > b0) + (th > b1) + (th > b2)
        u = (th - cen[p]) * scl[p]
        r = 0.0
        for c in coef[p]:
            r = r * u + c
        return r

    def ts_from_theta(th, tl):
        j = min(max(bisect.bisect_right(levels, tl) - 1, 0), top)
        w = (tl - levels[j]) * inv[j]
        a = level(j, th)
        return a + w * (level(j + 1, th) - a)

    return ts_from_theta


def _scalar_rows(smap, um, theta, tl, rounds):
    qs = list(zip(theta[:2000].tolist(), tl[:2000].tolist(), strict=True))
    base = horner_inverse(um)
    smap_inv, um_inv = smap.ts_from_theta, um.ts_from_theta
    if any(base(a, b) != um_inv(a, b) for a, b in qs):
        raise SystemExit("the Horner baseline disagrees with the map")
    t = interleaved_times_s({
        "horner": lambda: [base(a, b) for a, b in qs],
        "statics_map": lambda: [smap_inv(a, b, n_units=3, unit="middle") for a, b in qs],
        "unit_map": lambda: [um_inv(a, b) for a, b in qs],
        "forward": lambda: [um.theta_from_ts(b, 1300.0) for _, b in qs[:500]],
    }, rounds=rounds)
    per = {k: median(v) / (500 if k == "forward" else len(qs)) * 1e6 for k, v in t.items()}
    b = "statics scalar"
    return [
        row(b, "plain-Python Horner loop (baseline), per query", per["horner"], "us"),
        row(b, "StaticsMap.ts_from_theta, per query", per["statics_map"], "us",
            ratio=median_ratio(t, "statics_map", "horner"), ratio_to="Horner loop"),
        row(b, "UnitMap.ts_from_theta, per query", per["unit_map"], "us",
            ratio=median_ratio(t, "unit_map", "horner"), ratio_to="Horner loop"),
        row(b, "UnitMap.theta_from_ts (forward), per query", per["forward"], "us"),
    ]


def _batch_rows(smap, um, theta, tl, rounds):
    n = theta.size
    ts = um.ts_from_theta(theta, tl)
    m = min(n, 20_000)
    qs = list(zip(theta[:m].tolist(), tl[:m].tolist(), strict=True))
    base = horner_inverse(um)
    units = [smap.unit_map(3, u) for u in ("distal", "middle", "proximal")]
    t = interleaved_times_s({
        "inverse": lambda: um.ts_from_theta(theta, tl),
        "horner": lambda: [base(a, b) for a, b in qs],
        "forward": lambda: um.theta_from_ts(tl, ts),
        "chain": lambda: smap.theta_from_ts(tl, ts, n_units=3),
        "unit_by_unit": lambda: [u.theta_from_ts(tl, ts) for u in units],
    }, rounds=rounds)
    per = {k: median(v) / (m if k == "horner" else n) for k, v in t.items()}
    ratio = sorted(a / m / (b / n) for a, b in zip(t["horner"], t["inverse"], strict=True))
    b = f"statics batched ({n:.0e})"
    back = um.theta_from_ts(tl, ts)
    return [
        row(b, f"inverse ({backend()} kernel)", 1e-6 / per["inverse"], "M queries/s",
            ratio=ratio[len(ratio) // 2], ratio_to="faster than the Horner loop"),
        row(b, "forward, one unit", 1e-6 / per["forward"], "M queries/s"),
        row(b, "forward, 3-unit chain", 1e-6 / per["chain"], "M queries/s",
            ratio=median_ratio(t, "unit_by_unit", "chain"), ratio_to="faster than unit by unit"),
        row(b, "round trip max |theta - forward(inverse(theta))|",
            float(np.max(np.abs(back - theta))), "deg"),
    ]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="batch size (default 10^6)")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args(argv)
    sw = reference_sweeps()
    t_fit = median(interleaved_times_s({"fit": lambda: map_from_sweeps(sw)}, rounds=3)["fit"])
    smap = reference_map()
    um = smap.unit_map(3, "middle")
    rng = np.random.default_rng(0)
    tl = rng.uniform(um.levels_g[0], um.levels_g[-1], args.n)
    lo, hi = um.theta_range_deg(tl)
    theta = lo + rng.uniform(0, 1, args.n) * (hi - lo)
    rows = [row("statics fit", f"reference map ({len(sw)} rows)", t_fit, "s")]
    rows += _scalar_rows(smap, um, theta, tl, args.rounds)
    rows += _batch_rows(smap, um, theta, tl, max(3, args.rounds // 2))
    emit(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
