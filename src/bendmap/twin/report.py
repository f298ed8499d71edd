"""The calibration run as a whole: fit every variant, select, write parameters and report."""

from __future__ import annotations

import logging
import os
from dataclasses import asdict, replace
from pathlib import Path

from bendmap.fileio import atomic_write_text
from bendmap.twin.calibrate import (
    IC_TOLERANCE,
    THETA_SCALE_DEG,
    VARIANTS,
    FitResult,
    error_table,
    fit_variant,
    select_model,
)
from bendmap.twin.params import TwinParams, dict_from_params, save_twin_params

__all__ = ["CALIBRATION_STARTS", "run_calibration", "refit_calibration", "results_from_doc",
           "report_markdown", "write_calibration"]

log = logging.getLogger(__name__)

#: Starts per variant of the shipped calibration.
CALIBRATION_STARTS = 3


def run_calibration(n_starts: int = CALIBRATION_STARTS) -> tuple[list[FitResult], FitResult]:
    """Fit every variant of :data:`~bendmap.twin.calibrate.VARIANTS`; return all and the
    selected one. Each fit is logged at DEBUG with ``extra={"progress": (done, total)}`` (the
    command line's progress line)."""
    fitted = [v for v in VARIANTS if v.halton_starts != 0]
    steps = _Steps(2 * len(fitted) - 1 + len(VARIANTS) - len(fitted))
    results: list[FitResult] = []
    for v in fitted:
        nested = [r for r in results if set(r.variant.free) <= set(v.free)
                  and set(r.variant.fixed) <= set(v.fixed) | {(k, 0.0) for k in v.free}]
        warm = min(nested, key=lambda r: r.rss).params if nested else None
        starts = n_starts if v.halton_starts is None else v.halton_starts
        results.append(steps.done(fit_variant(v, n_starts=starts, warm=warm)))
    # second pass: every variant also starts from the overall best fit, projected onto it
    # (ingredients it lacks switched off), so a simpler variant is not judged by a worse basin
    best = min(results, key=lambda r: r.rss)
    for i, r in enumerate(results):
        if r is best:
            continue
        again = steps.done(fit_variant(r.variant, n_starts=0, warm=best.params))
        if again.rss < r.rss:
            results[i] = replace(again, n_starts=r.n_starts + 1)
    results += [steps.done(fit_variant(v, n_starts=0, warm=best.params)) for v in VARIANTS
                if v.halton_starts == 0]
    return results, select_model(results)


class _Steps:
    """Counts the fits of a calibration run and logs each one as a progress step."""

    def __init__(self, total: int) -> None:
        self.total, self.count = total, 0

    def done(self, r: FitResult) -> FitResult:
        self.count += 1
        log.debug("fitted %s (rss %.4f)", r.variant.name, r.rss,
                  extra={"progress": (self.count, self.total)})
        return r


def results_from_doc(doc: dict, params: TwinParams, n_starts: int) -> list[FitResult]:
    """The FitResults of a written run, rebuilt from its ``selection`` rows (every one carries
    ``params``: only the selected variant's parameters enter a report)."""
    by_name = {v.name: v for v in VARIANTS}
    return [FitResult(by_name[s["variant"]], params, s["rss"], 0, s["aicc"], s["bic"],
                      s["adequate"], n_starts) for s in doc["selection"] if s["variant"] in by_name]


def refit_calibration(names: tuple[str, ...], previous: list[FitResult], warm: TwinParams
                      ) -> tuple[list[FitResult], FitResult]:
    """Fit only the variants ``names``, from ``warm`` (no Halton starts); every other variant
    keeps its row of the ``previous`` run. Returns all rows (in :data:`VARIANTS` order) and
    the selected one. For when the full run is too slow for the machine at hand."""
    old = {r.variant.name: r for r in previous}
    results = []
    steps = _Steps(sum(v.name in names for v in VARIANTS))
    for v in VARIANTS:
        if v.name in names:
            results.append(steps.done(fit_variant(v, n_starts=0, warm=warm)))
        elif v.name in old:
            results.append(old[v.name])
    return results, select_model(results)


def _table_md(rows: list[dict]) -> list[str]:
    out = ["| table | n | rows | T_s rel. RMS [%] | worst point (unit, T_l, theta: paper -> twin) "
           "| worst [%] | theta after RMS [deg] |", "|---|---|---|---|---|---|---|"]
    for r in rows:
        w = r["worst"]
        th = r.get("theta_after_rms_deg")
        n = r["n_units"] or "1-3"
        out.append(f"| {r['table']} | {n} | {r['n_rows']} | {r['ts_rel_rms_pct']:.2f} "
                   f"| {w['unit']}, {w['tl_g']:g} g, {w['theta_deg']:g} deg: "
                   f"{w['ts_paper_g']:g} -> {w['ts_twin_g']:g} g | {w['rel_error_pct']:+.2f} "
                   f"| {'' if th is None else f'{th:.3f}'} |")
    return out


def report_markdown(results: list[FitResult], chosen: FitResult,
                    refit: tuple[str, ...] = (), refit_note: str | None = None) -> str:
    """The calibration report (Markdown); ``refit``: the variants refitted alone
    (:func:`refit_calibration`); ``refit_note``: how they were refitted, when not as
    :func:`refit_calibration` does it (one run each from the shipped parameters)."""
    starts = max(r.n_starts for r in results if r.variant.name not in refit)
    how_made = ("Regenerate with `python3 scripts/calibrate_twin.py` (deterministic)." if not refit
                else "Not reproduced by a plain `python3 scripts/calibrate_twin.py` run: the rows "
                "named below were refitted alone, as the note there says (a full run fits "
                "every variant from Halton starts with all its parameters free).")
    lines = ["# Twin calibration report", "", how_made, "",
             "Objective: relative T_s error of every row of Tables 1-6 and of the Table 7 "
             "points (the paper's map near the stop, reported as table 7, not a target), plus "
             f"theta after bending (Tables 1-3) divided by {THETA_SCALE_DEG:g} deg; least "
             "squares from "
             f"{starts} Halton starts per variant, every table weighted alike. Model "
             "selection: among the variants meeting the targets in every table (adequate), the "
             f"simplest within {IC_TOLERANCE:g} of the lowest AICc is kept.", ""]
    if refit:
        how = refit_note or ("one least-squares run each, started from the previously shipped "
                             "parameters")
        lines += [f"Refitted alone in this run: {', '.join(refit)} ({how}; the full run of every "
                  "variant from Halton starts was too slow for the shared machine). The other "
                  "rows are those of the previous full run; regenerate them all with "
                  "`python3 scripts/calibrate_twin.py` (no `--refit`).", ""]
    lines += ["## Model selection", "",
             "| variant | adds | free params | RSS | AICc | BIC | adequate |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        mark = " **(selected)**" if r.variant.name == chosen.variant.name else ""
        lines.append(f"| {r.variant.name}{mark} | {r.variant.adds} | {len(r.variant.free)} "
                     f"| {r.rss:.4f} | {r.aicc:.1f} | {r.bic:.1f} | "
                     f"{'yes' if r.adequate else 'no'} |")
    lines += ["", f"## Errors of the selected variant ({chosen.variant.name})", ""]
    lines += _table_md(error_table(chosen.params))
    lines += ["", "## Parameters", ""]
    lines += [f"- `{k}` = {v}" for k, v in dict_from_params(chosen.params).items()]
    return "\n".join(lines) + "\n"


def write_calibration(results: list[FitResult], chosen: FitResult,
                      out_dir: str | os.PathLike[str], refit: tuple[str, ...] = (),
                      refit_note: str | None = None) -> tuple[Path, Path]:
    """Write ``twin_params.json`` (parameters + error table) and ``twin_calibration.md``
    (``refit``, ``refit_note``: :func:`report_markdown`; both are kept in the JSON)."""
    out = Path(out_dir)
    pj, md = out / "twin_params.json", out / "twin_calibration.md"
    save_twin_params(pj, chosen.params, extra={**({"refit": list(refit)} if refit else {}),
        **({"refit_note": refit_note} if refit_note else {}),
        "error_table": error_table(chosen.params),
        "selection": [{"variant": r.variant.name, "free": list(r.variant.free),
                       "rss": round(r.rss, 6), "aicc": round(r.aicc, 3), "bic": round(r.bic, 3),
                       "adequate": r.adequate} for r in results]})
    atomic_write_text(md, report_markdown(results, chosen, refit, refit_note))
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
