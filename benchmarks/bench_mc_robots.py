"""One chunk of Monte-Carlo robots (``robot_rows``), this tree against an older commit.

    python3 benchmarks/bench_mc_robots.py [--baseline REV] [--robots K] [--rounds N] [--clock cpu]
                                          [--numpy-too] [--fast-too] [--worker-env] [--warm]

The baseline commit's ``src`` is extracted with ``git archive`` into a temporary folder;
every round computes robots ``0 .. K-1`` of the paper protocol (``--units 3``, seed 1) once
per version, each in a fresh interpreter, the versions interleaved; the per-robot time and
its stage breakdown (``time_<stage>_s``) come from inside the process (imports excluded), the
ratio is the median of the same-round ratios, per robot and per stage. The CPU time of the
process per robot (``time.process_time``, every thread) is reported beside the wall time: on
a shared machine it moves much less with the load. The rows of the two versions (every value
but the times) are checked identical before anything is reported. Default baseline: the
commit the compiled twin started from (``e82291d`` is the one before the bit-identical fit
speed-up, ``c56260e`` the one before the lock-stepped validation and the event-stepped sweeps).
With ``--numpy-too`` this tree also runs with ``BENDMAP_KERNEL=numpy`` (no compiled kernels),
a third version in the same rounds; with ``--fast-too`` this tree also runs with the
study's fast fit (``MonteCarloConfig(fit="fast")``, the study's default; "this tree" is
``fit="exact"``), whose rows are not compared (their drift is bounded by
``tests/test_studies_fit.py``); a baseline that has the fast fit also runs it, and this
tree's fast fit is then set against it (rows not compared: the fast fit may change between
the two). Each child process pays its one-off kernel load (numba's
import and the cached machine code) inside its first robot, amortised over the K robots.
With ``--worker-env`` every child gets the environment its LocalCluster worker would: Dask's
``distributed.nanny.pre-spawn-environ`` (``MALLOC_TRIM_THRESHOLD_``) for the baseline, and
``bendmap.studies.engine.worker_environ`` of it (plus ``MALLOC_MMAP_THRESHOLD_``) for this
tree, so the system time of the malloc settings is in the CPU figures. With ``--warm`` each
child first computes robot 999 untimed (the one-off kernel load and first calls out of the
figures, as for robot 100 of a worker's study).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import _bench
from _bench import emit, median, row

ROOT = Path(__file__).resolve().parents[1]
BASELINE = "b3ee949"
_CHILD = """
import json, sys, time, types
from bendmap.studies import montecarlo as mc
if sys.argv[2] == "cpu":  # the stage times in CPU seconds of the process (every thread)
    mc.time = types.SimpleNamespace(perf_counter=time.process_time)
known = getattr(mc.MonteCarloConfig, "__dataclass_fields__", {})
kw = {"fit": sys.argv[3]} if "fit" in known else {}  # a baseline before --fit: its one fit
cfg = mc.MonteCarloConfig(n_units=3, robots=1000, seed=1, **kw)
idx = list(range(int(sys.argv[1])))
if sys.argv[4] == "warm":  # one robot outside the set first: numba's load and first calls
    mc.robot_rows([999], cfg)
t0, c0 = time.perf_counter(), time.process_time()
rows = mc.robot_rows(idx, cfg) if hasattr(mc, "robot_rows") else [mc.robot_row(i, cfg) for i in idx]
dt, dc = time.perf_counter() - t0, time.process_time() - c0
print(json.dumps({"per_robot_s": dt / len(idx), "cpu_per_robot_s": dc / len(idx),
                  "stages": {s: sum(r.values.get(f"time_{s}_s", 0.0) for r in rows) / len(idx)
                             for s in mc.STAGES},
                  "rows": [[r.status, {k: v for k, v in r.values.items()  # no count before it
                                       if not k.startswith("time_") and k != "warnings"}]
                           for r in rows]}))
"""


def _run(src: Path, robots: int, clock: str, kernel: str = "auto", fit: str = "-",
         extra_env: dict[str, str] | None = None, warm: bool = False) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1",
           "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",  # as on a Dask worker
           "BENDMAP_KERNEL": kernel, **(extra_env or {})}
    out = subprocess.run([sys.executable, "-c", _CHILD, str(robots), clock, fit,
                          "warm" if warm else "cold"], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE, help="git revision")
    ap.add_argument("--robots", type=int, default=4)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="stage times in wall or CPU seconds (CPU: steadier under load)")
    ap.add_argument("--fast-too", action="store_true",
                    help="also run this tree with the study's fast fit (--fit fast), a version "
                    "whose rows are not compared (its drift is bounded by tests/test_studies_fit.py)")
    ap.add_argument("--numpy-too", action="store_true",
                    help="also run this tree with BENDMAP_KERNEL=numpy (a third version)")
    ap.add_argument("--worker-env", action="store_true",
                    help="children get a LocalCluster worker's environment (Dask's for the "
                    "baseline, bendmap.studies.engine.worker_environ for this tree)")
    ap.add_argument("--warm", action="store_true",
                    help="each child computes robot 999 untimed first (no one-off load)")
    a = ap.parse_args()
    base_env, tree_env = _worker_envs() if a.worker_env else ({}, {})
    with tempfile.TemporaryDirectory() as tmp:
        dest = Path(tmp) / "base"
        dest.mkdir()
        tar = subprocess.run(["git", "-C", str(ROOT), "archive", a.baseline, "src"],
                             capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(dest)], input=tar, check=True)
        here = Path(_bench.SRC)
        base_fast = f"{a.baseline}, fast fit"
        # name: (src, kernel, fit, env, the version whose rows it must equal)
        versions = {a.baseline: (dest / "src", "auto", "exact", base_env, None),
                    "this tree": (here, "auto", "exact", tree_env, a.baseline)}
        if a.numpy_too:
            versions["this tree, numpy kernel"] = (here, "numpy", "exact", tree_env, a.baseline)
        if a.fast_too:
            if _knows_fit(dest / "src"):
                versions[base_fast] = (dest / "src", "auto", "fast", base_env, None)
            versions["this tree, fast fit"] = (here, "auto", "fast", tree_env, None)
        got: dict[str, list[dict]] = {k: [] for k in versions}
        for _ in range(a.rounds):
            for name, (src, kernel, fit, env, _same) in versions.items():
                got[name].append(_run(src, a.robots, a.clock, kernel, fit, env, a.warm))
    for name, (*_, same) in versions.items():
        for b, n in zip(got[same] if same else [], got[name], strict=False):
            if b["rows"] != n["rows"]:
                raise SystemExit(f"{same} and {name} gave different rows: "
                                 f"{_first_difference(b['rows'], n['rows'])}")
    rows = []
    for name in list(versions)[1:]:
        if name != base_fast:
            ref = base_fast if name == "this tree, fast fit" and base_fast in got else a.baseline
            rows += _table(a, got[ref], got[name], name, ref)
    emit(rows)


def _knows_fit(src: Path) -> bool:
    """Whether the baseline has the study's ``--fit`` (else it runs its only fit)."""
    return "fit: str" in (src / "bendmap" / "studies" / "montecarlo.py").read_text("utf-8")


def _first_difference(a: list, b: list) -> str:
    """Where two row lists first differ: robot, column, both values."""
    for i, ((sa, va), (sb, vb)) in enumerate(zip(a, b, strict=True)):
        if sa != sb:
            return f"robot {i}: status {sa!r} against {sb!r}"
        for k in va:
            if va[k] != vb.get(k):
                return f"robot {i}: {k} = {va[k]!r} against {vb.get(k)!r}"
    return "different lengths or columns"


def _worker_envs() -> tuple[dict[str, str], dict[str, str]]:
    """Dask's pre-spawn environment of a worker, and this tree's (``worker_environ``)."""
    import dask
    import distributed  # noqa: F401  (loads its configuration)

    from bendmap.studies.engine import worker_environ

    dask_own = dask.config.get("distributed.nanny.pre-spawn-environ")
    return ({k: str(v) for k, v in dask_own.items()},
            {k: str(v) for k, v in worker_environ(dask_own).items()})


def _table(a: argparse.Namespace, base: list[dict], new: list[dict], label: str,
           ref: str) -> list:
    """The rows of version ``label`` against version ``ref`` (medians; same-round ratios)."""
    name = (f"montecarlo robots (paper protocol, --units 3, {a.robots} robots in one chunk, "
            f"stages in {a.clock} s)")
    ratio = median([b["per_robot_s"] / n["per_robot_s"] for b, n in zip(base, new, strict=True)])
    cpu = median([b["cpu_per_robot_s"] / n["cpu_per_robot_s"]
                  for b, n in zip(base, new, strict=True)])
    rows = [row(name, f"per robot ({ref})", median([b["per_robot_s"] for b in base]), "s"),
            row(name, f"per robot ({label})", median([n["per_robot_s"] for n in new]), "s",
                ratio=ratio, ratio_to=f"faster than {ref}"),
            row(name, f"CPU per robot ({ref})",
                median([b["cpu_per_robot_s"] for b in base]), "s"),
            row(name, f"CPU per robot ({label})", median([n["cpu_per_robot_s"] for n in new]),
                "s", ratio=cpu, ratio_to=f"less CPU than {ref}")]
    for s in base[0]["stages"]:
        rows.append(row(name, f"  {s} ({ref})", median([r["stages"][s] for r in base]), "s"))
        rows.append(row(name, f"  {s} ({label})", median([r["stages"][s] for r in new]), "s",
                        ratio=median([b["stages"][s] / n["stages"][s]
                                      for b, n in zip(base, new, strict=True)]),
                        ratio_to=f"faster than {ref}"))
    return rows


if __name__ == "__main__":
    main()
