"""Run every benchmark in benchmarks/ and print one table.

    python3 benchmarks/run_all.py [--only NAME ...]

Each ``bench_*.py`` runs in its own process. Scripts that report through ``_bench.emit`` add
their rows to the combined table (value, unit and the ratio against their reference); the
output of any other script is printed as it is, under its name. A script that fails is
reported with its exit code and the run continues; the exit code is then 1.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from _bench import format_rows  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", nargs="*", default=None,
                    help="benchmark names to run (e.g. export statics); default: all")
    args = ap.parse_args()
    scripts = sorted(HERE.glob("bench_*.py"))
    if args.only:
        scripts = [s for s in scripts if s.stem.removeprefix("bench_") in args.only]
    rows: list[dict[str, object]] = []
    failed = []
    raw = []
    env = {**os.environ, "PYTHONPATH": str(HERE.parent / "src") + os.pathsep
           + os.environ.get("PYTHONPATH", "")}
    for script in scripts:
        with tempfile.NamedTemporaryFile("r", suffix=".jsonl", delete=False) as tmp:
            target = tmp.name
        t0 = time.perf_counter()
        res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                             env={**env, "BENDMAP_BENCH_JSON": target}, check=False)
        took = time.perf_counter() - t0
        with open(target, encoding="utf-8") as fh:
            got = [json.loads(line) for line in fh if line.strip()]
        os.unlink(target)
        print(f"# {script.name}: exit {res.returncode}, {took:.1f} s", file=sys.stderr)
        if res.returncode != 0:
            failed.append(script.name)
            raw.append((script.name, (res.stdout + res.stderr).strip()))
        elif got:
            rows += got
        else:
            raw.append((script.name, res.stdout.strip()))
    if rows:
        print(format_rows(rows))
    for name, text in raw:
        print(f"\n== {name}" + (" (FAILED)" if name in failed else ""))
        print(text)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
