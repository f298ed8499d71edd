"""Batch queries: ``bendmap inverse|forward [MAP.json] --input QUERIES.csv [-o OUT.csv]``.

The query file is a CSV table with a header row (blank and ``#`` lines skipped):

- inverse: ``n_units, unit, theta_deg, tl_g``; the answer columns ``ts_g, status``;
- forward: ``n_units, tl_g, ts_g``; the answer columns ``theta_<unit>_deg`` (every unit name
  of the sizes asked, distal first; empty where a row's robot has no such unit), ``status``.

The output repeats every input column as read, then the answers; NaN where a query is
infeasible, and ``status`` says why (:data:`bendmap.statics.unitmap.REASONS`, and
``above_calibrated_range`` for a forward T_s beyond what the calibration reached). Rows of the
same size (and unit) are answered together through the map's array API. Bad input is refused
with the file, line and column.
"""

from __future__ import annotations

import argparse
import csv
import io
import sys
from dataclasses import dataclass
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import check_n_units, check_unit, unit_names

INVERSE_COLUMNS = ("n_units", "unit", "theta_deg", "tl_g")
FORWARD_COLUMNS = ("n_units", "tl_g", "ts_g")


@dataclass(frozen=True)
class Queries:
    """A query table as read: its header, its rows (strings) and the parsed columns."""

    source: str
    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    lines: tuple[int, ...]
    n_units: np.ndarray
    values: dict[str, np.ndarray]
    units: tuple[str, ...]


def _number(text: str, where: str, column: str, *, tension: bool) -> float:
    try:
        v = float(text)
    except ValueError:
        raise DataError(f"{where}, column {column}: {text!r} is not a number") from None
    if tension and not (np.isfinite(v) and v >= 0.0):
        raise DataError(f"{where}, column {column}: {text!r}: a tendon tension must be a finite "
                        "number >= 0 g")
    return v


def queries_from_file(path: str, columns: tuple[str, ...]) -> Queries:
    """Read and check a query CSV with (at least) ``columns``."""
    from bendmap.fileio import csv_rows_from_text, text_from_file

    rows = list(csv_rows_from_text(text_from_file(path, "query file"), path))
    if not rows:
        raise DataError(f"{path}: no header row; expected columns {', '.join(columns)}")
    header = tuple(c.strip() for c in rows[0][1])
    missing = [c for c in columns if c not in header]
    if missing:
        raise DataError(f"{path}, line {rows[0][0]}: missing column(s) {', '.join(missing)}; "
                        f"expected {', '.join(columns)}, got {', '.join(header)}")
    col = {c: header.index(c) for c in columns}
    sizes, units, lines, body = [], [], [], []
    values: dict[str, list[float]] = {c: [] for c in columns if c.endswith(("_g", "_deg"))}
    for line, fields in rows[1:]:
        where = f"{path}, line {line}"
        if len(fields) != len(header):
            raise DataError(f"{where}: {len(fields)} fields, the header has {len(header)}")
        try:
            n = check_n_units(fields[col["n_units"]].strip())
            if "unit" in col:
                units.append(check_unit(n, fields[col["unit"]].strip()))
        except DataError as exc:
            raise DataError(f"{where}: {exc}") from None
        sizes.append(n)
        for c in values:
            values[c].append(_number(fields[col[c]].strip(), where, c,
                                     tension=c.endswith("_g")))
        lines.append(line)
        body.append(tuple(fields))
    if not body:
        raise DataError(f"{path}: no query rows after the header")
    return Queries(path, header, tuple(body), tuple(lines), np.asarray(sizes),
                   {c: np.asarray(v, dtype=float) for c, v in values.items()}, tuple(units))


def _inverse(smap: Any, q: Queries, direction: str, extrapolate: bool) -> dict[str, list]:
    from bendmap.statics.unitmap import REASONS

    ts = np.full(len(q.rows), np.nan)
    status = np.full(len(q.rows), "ok", dtype=object)
    unit = np.asarray(q.units, dtype=object)
    for n, u in sorted(set(zip(q.n_units.tolist(), q.units, strict=True))):
        rows = np.flatnonzero((q.n_units == n) & (unit == u))
        um = smap.unit_map(n, u, direction)
        th, tl = q.values["theta_deg"][rows], q.values["tl_g"][rows]
        got = um.ts_from_theta(th, tl, errors="nan", extrapolate=extrapolate)
        codes = um.feasibility(th, tl)
        if extrapolate:
            codes = np.where(np.isfinite(got), 0, codes)
        below_zero = np.isfinite(got) & (got < 0.0)
        status[rows] = np.where(below_zero, "below_zero",
                                np.asarray(REASONS, dtype=object)[codes])
        status[rows] = np.where((codes != 0) & np.isfinite(got), "extrapolated", status[rows])
        ts[rows] = np.where(below_zero, np.nan, got)
    return {"ts_g": ts.tolist(), "status": status.tolist()}


def _forward(smap: Any, q: Queries, direction: str) -> dict[str, list]:
    sizes = sorted(set(q.n_units.tolist()))
    names = [u for n in sorted(sizes, reverse=True) for u in unit_names(n)]
    names = list(dict.fromkeys(names))  # distal first, each name once
    theta = {u: np.full(len(q.rows), np.nan) for u in names}
    status = np.full(len(q.rows), "ok", dtype=object)
    for n in sizes:
        rows = np.flatnonzero(q.n_units == n)
        tl, ts = q.values["tl_g"][rows], q.values["ts_g"][rows]
        got = smap.theta_from_ts(tl, ts, n_units=n, direction=direction, errors="nan")
        for u, v in got.items():
            theta[u][rows] = v
        bad = ~np.isfinite(np.asarray(next(iter(got.values()))))
        top = {t: smap.ts_calibrated_max_g(t, n_units=n, direction=direction)
               for t in set(tl[~bad].tolist())}
        above = np.array([not b and s > top[t] for t, s, b in zip(tl, ts, bad, strict=True)])
        status[rows] = np.where(bad, "tl_range", np.where(above, "above_calibrated_range", "ok"))
    return {**{f"theta_{u}_deg": v.tolist() for u, v in theta.items()},
            "status": status.tolist()}


def _csv_text(q: Queries, answers: dict[str, list]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow([*q.header, *answers])
    for i, row in enumerate(q.rows):
        w.writerow([*row, *(_cell(v[i]) for v in answers.values())])
    return buf.getvalue()


def _cell(v: Any) -> str:
    if isinstance(v, float):
        return "nan" if v != v else f"{v:.10g}"
    return str(v)


def run_batch(args: argparse.Namespace, smap: Any, kind: str) -> int:
    """Answer every query of ``args.input``; write ``args.out`` (or print the CSV)."""
    from bendmap.fileio import atomic_write_text

    if kind == "inverse":
        q = queries_from_file(args.input, INVERSE_COLUMNS)
        answers = _inverse(smap, q, args.direction, args.extrapolate)
    else:
        q = queries_from_file(args.input, FORWARD_COLUMNS)
        answers = _forward(smap, q, args.direction)
    text = _csv_text(q, answers)
    if args.out is None:
        sys.stdout.write(text)
        return 0
    atomic_write_text(args.out, text)
    bad = sum(s not in ("ok", "extrapolated") for s in answers["status"])
    print(f"wrote {len(q.rows)} answers ({bad} infeasible) to {args.out}")
    return 0
