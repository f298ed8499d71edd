"""Multi-section validation results as files and tables (like :mod:`bendmap.validation.io`).

- :func:`section_result_to_dict`: JSON-ready (``summary``, ``section_summaries``, ``rows``; NaN
  as ``None``); :func:`section_result_from_dict` reads it back into an equal result.
- :func:`render_section_markdown`: per-target rows, then the average and std per section and
  over all sections; :func:`section_comparison`: the mean errors of several runs side by side.
- :func:`write_section_result`: ``<stem>.csv``, ``.json`` and ``.md``, atomically.
"""

from __future__ import annotations

import math
import os
from collections.abc import Iterable
from dataclasses import fields
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, atomic_write_text, csv_text, folder_for_output
from bendmap.validation.io import _json_safe
from bendmap.validation.sections import SectionValidationResult, SectionValidationRow

__all__ = ["SECTION_SCHEMA", "SECTION_ROW_COLUMNS", "section_result_to_dict",
           "section_result_from_dict", "section_result_to_csv_text", "render_section_markdown",
           "section_comparison", "write_section_result"]

SECTION_SCHEMA = "bendmap.section_validation/1"
SECTION_ROW_COLUMNS: tuple[str, ...] = tuple(f.name for f in fields(SectionValidationRow))


def section_result_to_dict(result: SectionValidationResult) -> dict[str, Any]:
    """Header, summaries and rows (NaN as None)."""
    return _json_safe({
        "schema": SECTION_SCHEMA, "n_sections": result.n_sections, "method": result.method,
        "robot": result.robot, "meta": dict(result.meta), "summary": result.summary(),
        "section_summaries": result.section_summaries(),
        "rows": [{c: getattr(r, c) for c in SECTION_ROW_COLUMNS} for r in result.rows]})


def _row(d: Any, where: str) -> SectionValidationRow:
    if not isinstance(d, dict):
        raise DataError(f"{where}: expected an object")
    kw: dict[str, Any] = {}
    for f in fields(SectionValidationRow):
        if f.name not in d:
            raise DataError(f"{where}: missing field {f.name!r}")
        v = d[f.name]
        try:
            kw[f.name] = (int(v) if f.type in ("int", int) else str(v) if f.type in ("str", str)
                          else float("nan") if v is None else float(v))
        except (TypeError, ValueError):
            raise DataError(f"{where}, field {f.name!r}: bad value {v!r}") from None
    return SectionValidationRow(**kw)


def section_result_from_dict(doc: Any, where: str = "<memory>") -> SectionValidationResult:
    """Rebuild a result from :func:`section_result_to_dict` output."""
    if not isinstance(doc, dict) or doc.get("schema") != SECTION_SCHEMA:
        raise DataError(f"{where}: not a {SECTION_SCHEMA} document")
    rows = doc.get("rows")
    if not isinstance(rows, list):
        raise DataError(f"{where}: field 'rows' must be a list")
    return SectionValidationResult(int(doc["n_sections"]), str(doc["method"]), str(doc["robot"]),
                                   tuple(_row(r, f"{where}, row {i}") for i, r in enumerate(rows)),
                                   dict(doc.get("meta") or {}))


def section_result_to_csv_text(result: SectionValidationResult) -> str:
    """One row per (target, section); floats with ``repr``, NaN as an empty field."""
    return csv_text(SECTION_ROW_COLUMNS,
                    ([getattr(r, c) for c in SECTION_ROW_COLUMNS] for r in result.rows))


def _f(v: float, nd: int) -> str:
    return "-" if not math.isfinite(v) else f"{v:.{nd}f}"


def render_section_markdown(result: SectionValidationResult) -> str:
    """Per-target rows, then per-section and overall average and std."""
    out = [f"### S = {result.n_sections}: method `{result.method}`, robot `{result.robot}`", "",
           "| target | section | T_l [gf] | T_s [gf] | bend target [deg] | bend measured [deg] "
           "| abs. error [deg] | % error |", "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in result.rows:
        status = "" if r.status == "ok" else f" ({r.status})"
        out.append(f"| {r.target} | s{r.section}{status} | {r.tl_g:g} | {_f(r.ts_g, 0)} | "
                   f"{r.bend_target_deg:g} | {_f(r.bend_measured_deg, 2)} | "
                   f"{_f(r.abs_error_deg, 2)} | {_f(r.pct_error, 1)} |")
    labelled = list(result.section_summaries().items()) + [("all sections", result.summary())]
    for label, s in labelled:
        out.append(f"| **{label}** | average | | | | | **{_f(s['mean_abs_error_deg'], 2)}** | "
                   f"**{_f(s['mean_pct_error'], 1)}** |")
    return "\n".join(out) + "\n"


def section_comparison(results: Iterable[SectionValidationResult]) -> str:
    """Markdown: mean abs. and % error of every run, by S then method."""
    out = ["| S | method | mean abs. error [deg] | std [deg] | max [deg] | mean % error | points "
           "| of which closest | not commanded |",
           "| ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for r in sorted(results, key=lambda r: (r.n_sections, r.method)):
        s = r.summary()
        out.append(f"| {r.n_sections} | {r.method} | {_f(s['mean_abs_error_deg'], 2)} | "
                   f"{_f(s['std_abs_error_deg'], 2)} | {_f(s['max_abs_error_deg'], 2)} | "
                   f"{_f(s['mean_pct_error'], 1)} | {s['n_points']} | {s['n_closest']} | "
                   f"{s['n_not_commanded']} |")
    return "\n".join(out) + "\n"


def write_section_result(result: SectionValidationResult, out_dir: str | os.PathLike[str],
                         stem: str | None = None) -> dict[str, Path]:
    """Write CSV, JSON and Markdown into ``out_dir`` (created if needed), atomically."""
    out = folder_for_output(out_dir)
    stem = stem or f"validation_s{result.n_sections}_{result.method}"
    paths = {"csv": out / f"{stem}.csv", "json": out / f"{stem}.json", "md": out / f"{stem}.md"}
    atomic_write_text(paths["csv"], section_result_to_csv_text(result))
    atomic_write_json(paths["json"], section_result_to_dict(result))
    atomic_write_text(paths["md"], render_section_markdown(result))
    return paths
