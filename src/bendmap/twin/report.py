"""The calibration run as a whole: fit every variant, select, write parameters and report."""

from __future__ import annotations

import os
from dataclasses import asdict
from pathlib import Path

from bendmap.sweeps import atomic_write_text
from bendmap.twin.calibrate import (
    BIC_TOLERANCE,
    THETA_SCALE_DEG,
    VARIANTS,
    FitResult,
    error_table,
    fit_variant,
    select_model,
)
from bendmap.twin.params import TwinParams, save_twin_params

__all__ = ["CALIBRATION_STARTS", "run_calibration", "report_markdown", "write_calibration"]

#: Starts per variant of the shipped calibration.
CALIBRATION_STARTS = 6


def run_calibration(n_starts: int = CALIBRATION_STARTS) -> tuple[list[FitResult], FitResult]:
    """Fit every variant of :data:`~bendmap.twin.calibrate.VARIANTS`; return all and the
    selected one."""
    results = [fit_variant(v, n_starts=n_starts) for v in VARIANTS]
    return results, select_model(results)


def _table_md(rows: list[dict]) -> list[str]:
    out = ["| table | n | rows | T_s rel. RMS [%] | worst point (unit, T_l, theta: paper -> twin) "
           "| worst [%] | theta after RMS [deg] |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        w = r["worst"]
        th = r.get("theta_after_rms_deg")
        out.append(f"| {r['table']} | {r['n_units']} | {r['n_rows']} | {r['ts_rel_rms_pct']:.2f} "
                   f"| {w['unit']}, {w['tl_g']:g} g, {w['theta_deg']:g} deg: "
                   f"{w['ts_paper_g']:g} -> {w['ts_twin_g']:g} g | {w['rel_error_pct']:+.2f} "
                   f"| {'' if th is None else f'{th:.3f}'} |")
    return out


def report_markdown(results: list[FitResult], chosen: FitResult) -> str:
    """The calibration report (Markdown)."""
    lines = ["# Twin calibration report", "",
             "Regenerate with `python3 scripts/calibrate_twin.py` (deterministic).", "",
             "Objective: relative T_s error of every row of Tables 1-6, plus theta after "
             f"bending (Tables 1-3) divided by {THETA_SCALE_DEG:g} deg; least squares from "
             f"{chosen.n_starts} Halton starts per variant. Model selection by BIC; the "
             f"simplest variant within {BIC_TOLERANCE:g} of the lowest BIC is kept.", "",
             "## Model selection", "",
             "| variant | adds | free params | RSS | BIC |", "|---|---|---|---|---|"]
    for r in results:
        mark = " **(selected)**" if r.variant.name == chosen.variant.name else ""
        lines.append(f"| {r.variant.name}{mark} | {r.variant.adds} | {len(r.variant.free)} "
                     f"| {r.rss:.4f} | {r.bic:.1f} |")
    lines += ["", f"## Errors of the selected variant ({chosen.variant.name})", ""]
    lines += _table_md(error_table(chosen.params))
    lines += ["", "## Parameters", ""]
    lines += [f"- `{k}` = {v}" for k, v in asdict(chosen.params).items()]
    return "\n".join(lines) + "\n"


def write_calibration(results: list[FitResult], chosen: FitResult,
                      out_dir: str | os.PathLike[str]) -> tuple[Path, Path]:
    """Write ``twin_params.json`` (parameters + error table) and ``twin_calibration.md``."""
    out = Path(out_dir)
    pj, md = out / "twin_params.json", out / "twin_calibration.md"
    save_twin_params(pj, chosen.params, extra={
        "error_table": error_table(chosen.params),
        "selection": [{"variant": r.variant.name, "free": list(r.variant.free),
                       "rss": round(r.rss, 6), "bic": round(r.bic, 3)} for r in results]})
    atomic_write_text(md, report_markdown(results, chosen))
    return pj, md


def params_equal(a: TwinParams, b: TwinParams, rel: float = 1e-6) -> bool:
    """Whether two parameter sets agree to a relative tolerance (the reproducibility check)."""
    da, db = asdict(a), asdict(b)
    for k in da:
        va, vb = da[k], db[k]
        if isinstance(va, str):
            if va != vb:
                return False
            continue
        xs = va if isinstance(va, tuple) else (va,)
        ys = vb if isinstance(vb, tuple) else (vb,)
        for x, y in zip(xs, ys, strict=True):
            if abs(x - y) > rel * max(1.0, abs(x), abs(y)):
                return False
    return True
