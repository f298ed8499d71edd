"""The two studies end to end: run on Dask into a folder, summarise, draw.

:func:`montecarlo_study` and :func:`design_study` return the JSON document the CLI prints
(``--json``) and leave ``rows.csv``, ``summary.json`` and figures in the folder
(:mod:`bendmap.studies.run`).
"""

from __future__ import annotations

import logging
import os
from pathlib import Path
from typing import Any

from bendmap.studies.design import DESIGN_METRICS, DesignSpace, design_row, designs_from_space
from bendmap.studies.montecarlo import HEADLINE, MonteCarloConfig, montecarlo_columns, robot_rows
from bendmap.studies.outputs import write_histograms, write_responses, write_summary
from bendmap.studies.results import summary_from_rows
from bendmap.studies.run import run_study

__all__ = ["montecarlo_study", "design_study"]

Folder = str | os.PathLike[str] | None
log = logging.getLogger(__name__)


def montecarlo_study(config: MonteCarloConfig, folder: Folder = None, *,
                     scheduler: str | None = None, workers: int | None = None,
                     processes: bool = True, fresh: bool = False, progress: bool = True,
                     figures: bool = True) -> dict[str, Any]:
    """Run the Monte-Carlo study; ``{"summary": {"robots", "ok",
    "validation_mean_pct_error": {"p5", "p50", "p95", "mean", "n"},
    "plan_reached_mean_rss_mm": {...}}, "failed_by_stage", "columns", "config", "resumed"}``."""
    cols = montecarlo_columns(config.protocol)
    run = run_study(robot_rows, (config,), config.robots, config.to_dict(), cols, folder=folder,
                    scheduler=scheduler, workers=workers, processes=processes, fresh=fresh,
                    progress=progress, what="robots", batched=True)
    for row in run.rows:  # collected in the workers (studies.capture), logged here at the caller's level
        for message in row.warnings:
            log.warning("robot %d: %s", row.index, message)
    doc = summary_from_rows(run.rows, HEADLINE)
    doc.update(config=config.to_dict(), resumed=run.resumed)
    if folder is not None:
        out = Path(folder)
        write_summary(out, doc)
        if figures:
            write_histograms(out, run.rows, [c for c in cols
                                             if not c.startswith("time_") and c != "warnings"])
    return doc


def design_study(space: DesignSpace, folder: Folder = None, *, scheduler: str | None = None,
                 workers: int | None = None, processes: bool = True, fresh: bool = False,
                 progress: bool = True, figures: bool = True) -> dict[str, Any]:
    """Run the design study; ``{"summary": {"designs", "ok", metric percentiles...},
    "designs": [one dict per design: index, status, parameters, metrics], ...}``."""
    names = [r.name for r in space.ranges]
    cols = [*names, *DESIGN_METRICS, "plan_rss_mean_mm", "plan_reached_max_rss_mm"]
    count = len(designs_from_space(space))
    run = run_study(design_row, (space,), count, space.to_dict(), cols, folder=folder,
                    scheduler=scheduler, workers=workers, processes=processes, fresh=fresh,
                    progress=progress, what="designs")
    doc = summary_from_rows(run.rows, DESIGN_METRICS)
    doc["summary"]["designs"] = doc["summary"].pop("robots")
    doc["designs"] = [{"index": r.index, "status": r.status,
                       **{c: r.values.get(c, float("nan")) for c in (*names, *DESIGN_METRICS)}}
                      for r in run.rows]
    doc.update(space=space.to_dict(), resumed=run.resumed)
    if folder is not None:
        out = Path(folder)
        write_summary(out, doc)
        if figures:
            write_responses(out, run.rows, names, DESIGN_METRICS)
    return doc
