"""Validation results as files and tables: CSV, JSON, Markdown, and the published averages.

- :func:`write_result` writes ``<stem>.csv``, ``<stem>.json`` and ``<stem>.md`` atomically;
  :func:`read_result_csv` and :func:`read_result_json` read them back into an equal
  :class:`~bendmap.validation.result.ValidationResult` (floats are written with ``repr``, NaN as an
  empty CSV field or JSON ``null``).
- :func:`render_markdown`: the analogue of the paper's Tables 4-6, per-point rows, then the
  average and standard deviation (ddof = 1) per unit and over all units.
- :func:`paper_comparison`: mean errors of several runs beside
  :data:`bendmap.published.PUBLISHED_VALIDATION`.
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from collections.abc import Iterable
from dataclasses import fields
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_many, csv_text, folder_for_output, text_table
from bendmap.published import PUBLISHED_VALIDATION
from bendmap.validation.result import ValidationResult, ValidationRow
from bendmap.validation.settings import ValidationSettings

__all__ = ["SCHEMA", "ROW_COLUMNS", "result_to_csv_text", "result_to_dict", "write_result",
           "read_result_csv", "read_result_json", "result_from_dict", "render_markdown",
           "paper_comparison", "default_stem"]

SCHEMA = "bendmap.validation/1"
ROW_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(ValidationRow))
_TYPES = {f.name: f.type for f in fields(ValidationRow)}
#: Columns a file written before they existed may lack (their defaults apply).
_OPTIONAL = {"commands"}


def _num(v: float) -> float | None:
    return None if isinstance(v, float) and not math.isfinite(v) else v


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, float):
        return _num(obj)
    if hasattr(obj, "item"):
        return _json_safe(obj.item())
    return obj


def default_stem(result: ValidationResult) -> str:
    """``validation_n<N>_<method>_<approach>``."""
    return f"validation_n{result.n_units}_{result.method}_{result.settings.approach}"


def result_to_dict(result: ValidationResult) -> dict[str, Any]:
    """JSON-ready dict: header, summaries and rows (NaN as None)."""
    return _json_safe({
        "schema": SCHEMA, "n_units": result.n_units, "method": result.method,
        "robot": result.robot, "settings": result.settings.to_dict(), "meta": dict(result.meta),
        "summary": result.summary(), "unit_summaries": result.unit_summaries(),
        "approach_summaries": result.approach_summaries(),
        "rows": [{c: getattr(r, c) for c in ROW_COLUMNS} for r in result.rows]})


def _header(result: ValidationResult) -> dict[str, Any]:
    return _json_safe({"n_units": result.n_units, "method": result.method,
                       "robot": result.robot, "settings": result.settings.to_dict(),
                       "meta": dict(result.meta)})


def result_to_csv_text(result: ValidationResult) -> str:
    """CSV text: one ``# {json header}`` comment line, a header row, one row per trial."""
    return csv_text(ROW_COLUMNS, ([getattr(r, c) for c in ROW_COLUMNS] for r in result.rows),
                    comment=json.dumps(_header(result), sort_keys=True))


def write_result(result: ValidationResult, out_dir: str | os.PathLike[str],
                 stem: str | None = None) -> dict[str, Path]:
    """Write CSV, JSON and Markdown into ``out_dir`` (created if needed), atomically."""
    out = folder_for_output(out_dir)
    stem = stem or default_stem(result)
    paths = {"csv": out / f"{stem}.csv", "json": out / f"{stem}.json",
             "md": out / f"{stem}.md"}
    texts = {"csv": result_to_csv_text(result),
             "json": json.dumps(result_to_dict(result), indent=1) + "\n",
             "md": render_markdown(result)}
    atomic_write_many([(paths[k], t.encode("utf-8")) for k, t in texts.items()])
    return paths


def _row(values: dict[str, Any], where: str) -> ValidationRow:
    kw: dict[str, Any] = {}
    for c in ROW_COLUMNS:
        if c not in values and c in _OPTIONAL:
            continue
        if c not in values:
            raise DataError(f"{where}: missing field {c!r}")
        v = values[c]
        typ = _TYPES[c]
        try:
            if typ in ("int", int):
                if isinstance(v, bool) or (isinstance(v, float) and not v.is_integer()):
                    raise ValueError(v)  # never truncate 1.9 to 1
                kw[c] = int(v)
            elif typ in ("float", float):
                kw[c] = float("nan") if v in ("", None) else float(v)
            else:
                kw[c] = str(v)
        except (TypeError, ValueError):
            raise DataError(f"{where}, field {c!r}: bad value {v!r} ({typ} expected)") from None
    return ValidationRow(**kw)


def _settings(d: Any, where: str) -> ValidationSettings:
    if not isinstance(d, dict):
        raise DataError(f"{where}: field 'settings' must be an object")
    try:
        kw: dict[str, Any] = {k: (tuple(v) if isinstance(v, list) else v) for k, v in d.items()}
        return ValidationSettings(**kw)
    except TypeError as exc:
        raise DataError(f"{where}: field 'settings': {exc}") from None


def result_from_dict(doc: Any, where: str = "<memory>") -> ValidationResult:
    """Rebuild a result from :func:`result_to_dict` output (DataError on malformed input)."""
    if not isinstance(doc, dict):
        raise DataError(f"{where}: expected a JSON object")
    if doc.get("schema", SCHEMA) != SCHEMA:
        raise DataError(f"{where}: field 'schema' is {doc.get('schema')!r}; expected {SCHEMA!r}")
    for key in ("n_units", "method", "robot", "settings", "rows"):
        if key not in doc:
            raise DataError(f"{where}: missing field {key!r}")
    if not isinstance(doc["rows"], list):
        raise DataError(f"{where}: field 'rows' must be a list")
    rows = tuple(_row(r if isinstance(r, dict) else {}, f"{where}, row {i}")
                 for i, r in enumerate(doc["rows"]))
    return ValidationResult(n_units=int(doc["n_units"]), method=str(doc["method"]),
                            robot=str(doc["robot"]),
                            settings=_settings(doc["settings"], where), rows=rows,
                            meta=dict(doc.get("meta") or {}))


def read_result_json(path: str | os.PathLike[str]) -> ValidationResult:
    """Read a result written by :func:`write_result` (``.json``)."""
    from bendmap.fileio import json_from_file

    return result_from_dict(json_from_file(path, "validation JSON"), str(path))


def read_result_csv(path: str | os.PathLike[str]) -> ValidationResult:
    """Read a result written by :func:`write_result` (``.csv``)."""
    from bendmap.fileio import text_from_file

    text = text_from_file(path, "validation CSV")
    lines = text.splitlines()
    if not lines or not lines[0].startswith("# "):
        raise DataError(f"{path}, line 1: expected the '# {{...}}' header comment")
    try:
        header = json.loads(lines[0][2:])
    except json.JSONDecodeError as exc:
        raise DataError(f"{path}, line 1: header comment is not JSON ({exc.msg})") from None
    reader = csv.DictReader(io.StringIO("\n".join(lines[1:]) + "\n"))
    cols = tuple(reader.fieldnames or ())
    if cols != ROW_COLUMNS:
        raise DataError(f"{path}, line 2: columns {list(cols)} differ from {list(ROW_COLUMNS)}")
    rows = [_row(dict(r), f"{path}, line {i + 3}") for i, r in enumerate(reader)]
    if isinstance(header, dict):
        header = {**header, "rows": []}
    res = result_from_dict(header, str(path))
    return ValidationResult(n_units=res.n_units, method=res.method, robot=res.robot,
                            settings=res.settings, rows=tuple(rows), meta=res.meta)


def _f(v: float, nd: int) -> str:
    return "-" if not math.isfinite(v) else f"{v:.{nd}f}"


def render_markdown(result: ValidationResult) -> str:
    """The analogue of Tables 4-6 as a Markdown table (per-unit average and std rows)."""
    s = result.settings
    out = [f"### n = {result.n_units}: method `{result.method}`, approach `{s.approach}`, "
           f"robot `{result.robot}`", ""]
    rows: list[list[str]] = []
    for unit, summ in result.unit_summaries().items():
        for r in (r for r in result.rows if r.unit == unit):
            status = "" if r.status == "ok" else f" ({r.status})"
            rows.append([unit, r.approach, f"{r.theta_target_deg:g}", f"{r.tl_g:g}", _f(r.ts_g, 0),
                         f"{r.branch}{status}", _f(r.theta_measured_deg, 2),
                         _f(r.abs_error_deg, 2), _f(r.pct_error, 1)])
        rows += _summary_rows(unit, summ)
    if result.n_units > 1:
        rows += _summary_rows("all units", result.summary())
    out += text_table(("unit", "approach", "theta target [deg]", "T_l [gf]", "T_s [gf]", "branch",
                       "theta measured [deg]", "abs. error [deg]", "% error"), rows,
                      markdown=True, align="llrrrlrrr")
    return "\n".join(out) + "\n"


def _summary_rows(label: str, summ: dict[str, Any]) -> list[list[str]]:
    return [[f"**{label}**", "average", "", "", "", "", "",
             f"**{_f(summ['mean_abs_error_deg'], 2)}**", f"**{_f(summ['mean_pct_error'], 1)}**"],
            [f"**{label}**", "std", "", "", "", "", "", _f(summ["std_abs_error_deg"], 2),
             _f(summ["std_pct_error"], 1)]]


def paper_comparison(results: Iterable[ValidationResult]) -> str:
    """Markdown table of each run's mean errors beside the published averages.

    The published averages (Section 3.1) belong to the bending approach; other approaches
    show ``-`` there.
    """
    rows = []
    for r in sorted(results, key=lambda r: (r.n_units, r.settings.approach, r.method)):
        summ = r.summary()
        # the published figures are for the paper's protocol (bending approach) only
        pub = PUBLISHED_VALIDATION.get(r.n_units, {}) if r.settings.approach == "bend" else {}
        rows.append([str(r.n_units), r.method, r.settings.approach,
                     _f(summ["mean_abs_error_deg"], 2),
                     _f(pub.get("mean_abs_error_deg", float("nan")), 1),
                     _f(summ["mean_pct_error"], 1), _f(summ["std_pct_error"], 1),
                     _f(pub.get("mean_pct_error", float("nan")), 1), str(summ["n_points"])])
    out = text_table(("n", "method", "approach", "mean abs. error [deg]", "published [deg]",
                      "mean % error", "std % error", "published %", "points"), rows,
                     markdown=True, align="rllrrrrrr")
    return "\n".join(out) + "\n"
