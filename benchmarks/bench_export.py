"""Inverse and forward statics: bendmap (batched; numpy and numba kernels) vs the C export.

    python3 benchmarks/bench_export.py [--n 1000000] [--rounds 7]

The C export is compiled twice with the system compiler: at ``-O2`` (the flags the export is
checked with, ``bendmap.export.build.C_FLAGS``) and at ``-O3 -march=native`` (the same flags
otherwise, so still no FMA contraction). Each build is timed two ways: called from C (a small
driver program times the batch function with ``clock_gettime``; no Python at all) and
through ctypes (one call looping over the queries inside C; and one ctypes call per query).
Every ratio is taken within one round (all variants interleaved), then the median over the
rounds. Queries are feasible (theta inside the calibrated range, T_l between levels) for the
3-unit middle unit, the two-piece curves. The forward rows also give the C solver's Newton
iterations per query (a build with ``-DBENDMAP_COUNT_ITERATIONS``).
"""

from __future__ import annotations

import argparse
import ctypes
import importlib.util
import os
import subprocess
import tempfile
import time
from pathlib import Path

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np
from _bench import emit, median, row

from bendmap.export.build import C_FLAGS, CExport, compile_shared, find_compiler
from bendmap.export.tables import write_c
from bendmap.reference import reference_map

BUILDS = {"-O2": C_FLAGS,
          "-O3 -march=native": tuple(f for f in C_FLAGS if f != "-O2") + ("-O3", "-march=native")}

DRIVER = r"""
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
#include "bendmap_map.h"
/* driver FILE OP MAP N REPS: OP 0 = inverse, 1 = forward; prints the median ns per query */
static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}
int main(int argc, char **argv)
{
    long n, i;
    int op, m, reps, r;
    double *a, *b, *out, *t;
    int *st;
    FILE *f;
    if (argc != 6) return 2;
    op = atoi(argv[2]); m = atoi(argv[3]); n = atol(argv[4]); reps = atoi(argv[5]);
    a = malloc(n * sizeof *a); b = malloc(n * sizeof *b); out = malloc(n * sizeof *out);
    st = malloc(n * sizeof *st); t = malloc(reps * sizeof *t);
    f = fopen(argv[1], "rb");
    if (!f || fread(a, sizeof *a, n, f) != (size_t)n || fread(b, sizeof *b, n, f) != (size_t)n)
        return 3;
    fclose(f);
    if (op == 0) bendmap_ts_from_theta_batch(m, n, a, b, out, st); /* warm: pages, caches */
    else bendmap_theta_from_ts_batch(m, n, a, b, out, st);
    for (r = 0; r < reps; ++r) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        if (op == 0) bendmap_ts_from_theta_batch(m, n, a, b, out, st);
        else bendmap_theta_from_ts_batch(m, n, a, b, out, st);
        clock_gettime(CLOCK_MONOTONIC, &t1);
        t[r] = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n;
    }
    qsort(t, reps, sizeof *t, cmp);
    for (i = 0, r = 0; i < n; ++i) r += st[i] != 0;
    printf("%.6f %d\n", t[reps / 2], r);
    return 0;
}
"""


def _queries(um, n: int, rng: np.random.Generator):
    tl = rng.uniform(um.levels_g[0], um.levels_g[-1], n)
    lo, hi = um.theta_range_deg(tl)
    theta = lo + (hi - lo) * rng.uniform(0.0, 1.0, n)
    return theta, tl


def _build(tmp: Path, source: Path):
    libs, drivers = {}, {}
    (tmp / "driver.c").write_text(DRIVER, encoding="utf-8")
    for k, (label, flags) in enumerate(BUILDS.items()):
        libs[label] = CExport(compile_shared([source], tmp / f"lib{k}.so", flags=flags))
        exe = tmp / f"driver{k}"
        subprocess.run([find_compiler(), *flags, f"-I{tmp}", "-o", str(exe), str(tmp / "driver.c"),
                        str(source)], check=True)
        drivers[label] = exe
    counting = CExport(compile_shared([source], tmp / "libcount.so",
                                      flags=C_FLAGS + ("-DBENDMAP_COUNT_ITERATIONS",)))
    return libs, drivers, counting


#: bendmap's kernels (``BENDMAP_KERNEL``): numpy always, numba where installed. The inverse
#: takes the compiled path (bendmap.statics._numba_inverse) on numba; the forward is numpy on
#: both.
KERNELS = ("numpy",) + (("numba",) if importlib.util.find_spec("numba") else ())


def _round(name, np_fn, libs, drivers, files, m, n, a, b):
    """One round: every variant once, wall times per query [s]."""
    out = {}
    before = os.environ.get("BENDMAP_KERNEL")
    try:
        for kernel in KERNELS:  # bendmap's batched call on each of its kernels
            os.environ["BENDMAP_KERNEL"] = kernel
            t0 = time.perf_counter()
            np_fn()
            out[kernel] = (time.perf_counter() - t0) / n
    finally:
        if before is None:
            os.environ.pop("BENDMAP_KERNEL", None)
        else:
            os.environ["BENDMAP_KERNEL"] = before
    for label, c in libs.items():
        fn = c.ts_from_theta if name == "inverse" else c.theta_from_ts
        t0 = time.perf_counter()
        fn(m, a, b)
        out[f"ctypes {label}"] = (time.perf_counter() - t0) / n
    for label, exe in drivers.items():
        res = subprocess.run([str(exe), str(files[name]), str(int(name == "forward")), str(m),
                              str(n), "5"], capture_output=True, text=True, check=True)
        ns, bad = res.stdout.split()
        if int(bad):
            raise SystemExit(f"driver: {bad} queries not OK")
        out[f"C {label}"] = float(ns) * 1e-9
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=1_000_000, help="batch size (default 10^6)")
    ap.add_argument("--rounds", type=int, default=7)
    args = ap.parse_args()
    smap = reference_map()
    um = smap.unit_map(3, "middle")
    theta, tl = _queries(um, args.n, np.random.default_rng(1))
    ts = um.ts_from_theta(theta, tl)
    m = [i for i, u in enumerate(smap.unit_maps) if u is um][0]
    rows = []
    with tempfile.TemporaryDirectory() as tmp_s:
        tmp = Path(tmp_s)
        paths = write_c(smap, tmp)
        libs, drivers, counting = _build(tmp, paths.source)
        files = {"inverse": tmp / "inv.bin", "forward": tmp / "fwd.bin"}
        np.concatenate([theta, tl]).tofile(files["inverse"])
        np.concatenate([tl, ts]).tofile(files["forward"])
        for name, np_fn, a, b in (("inverse", lambda: um.ts_from_theta(theta, tl), theta, tl),
                                  ("forward", lambda: um.theta_from_ts(tl, ts), tl, ts)):
            rounds = [_round(name, np_fn, libs, drivers, files, m, args.n, a, b)
                      for _ in range(args.rounds)]
            bench = f"{name} statics ({args.n:.0e})"
            for key in rounds[0]:
                per = median([r[key] for r in rounds])
                ratios = {ref: median([r[key] / r[ref] for r in rounds])
                          for ref in ("C -O2", "C -O3 -march=native")}
                if key in KERNELS:
                    label = f"bendmap batched ({key} kernel)"
                    rows += [row(bench, label, per * 1e9, "ns/query", ratio=v,
                                 ratio_to=f"{key} / {ref}") for ref, v in ratios.items()]
                else:
                    rows.append(row(bench, key + " batch", per * 1e9, "ns/query",
                                    ratio=median([r[key] / r["C -O2"] for r in rounds]),
                                    ratio_to="of C -O2"))
            rows += _per_query_rows(name, um, libs["-O2"], m, a, b)
            if name == "forward":
                counter = ctypes.c_long.in_dll(counting._lib, "bendmap_newton_iterations")
                counter.value = 0
                counting.theta_from_ts(m, a, b)
                rows.append(row(bench, "C Newton iterations per query", counter.value / args.n,
                                "iterations"))
    emit(rows)


def _per_query_rows(name, um, c, m, a, b):
    """Python scalar API and one ctypes call per query, interleaved."""
    k = 20_000 if name == "inverse" else 2_000
    qs = list(zip(a[:k].tolist(), b[:k].tolist(), strict=True))
    fn = um.ts_from_theta if name == "inverse" else um.theta_from_ts
    cf = c._c["ts_from_theta" if name == "inverse" else "chain_theta_from_ts"]
    out = ctypes.c_double()
    ref = ctypes.byref(out)
    if name == "inverse":
        c_loop = lambda: [cf(m, x, y, ref) for x, y in qs]  # noqa: E731
    else:
        buf = (ctypes.c_double * 3)()
        c_loop = lambda: [cf(3, 0, x, y, buf) for x, y in qs]  # noqa: E731
    times: dict[str, list[float]] = {"py": [], "c": []}
    for _ in range(5):
        for key, f in (("py", lambda: [fn(x, y) for x, y in qs]), ("c", c_loop)):
            t0 = time.perf_counter()
            f()
            times[key].append((time.perf_counter() - t0) / k)
    bench = f"{name} statics, one query"
    what = "one unit" if name == "inverse" else "one unit (Python) / 3-unit chain (ctypes)"
    return [row(bench, f"Python scalar API, {what}", median(times["py"]) * 1e6, "us"),
            row(bench, "one ctypes call per query (C -O2)", median(times["c"]) * 1e6, "us",
                ratio=median([p / q for p, q in zip(times["c"], times["py"], strict=True)]),
                ratio_to="of Python scalar")]


if __name__ == "__main__":
    main()
