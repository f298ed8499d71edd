"""Run a study into a folder: the rows CSV (resumable), the JSON summary and the figures.

A study folder holds ``study.json`` (what was asked), ``rows.csv`` (one row per robot or
design, appended as each completes), ``summary.json`` and ``*.png`` histograms or response
figures. Running the same study into the same folder again resumes it: the indices already in
``rows.csv`` are not run again. A folder that holds a different study is refused (``fresh``
starts it over).
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, folder_for_output
from bendmap.studies.engine import ProgressBar, client_for, map_rows
from bendmap.studies.montecarlo import RobotRow
from bendmap.studies.results import RowWriter, columns_of, rows_from_csv, write_rows_csv

__all__ = ["StudyRun", "run_study"]


@dataclass(frozen=True)
class StudyRun:
    """Rows of a finished study (index order), how many were resumed, and the folder."""

    rows: tuple[RobotRow, ...]
    resumed: int
    folder: Path | None


def _check_folder(folder: Path, spec: dict[str, Any], fresh: bool) -> list[RobotRow]:
    spec_path, rows_path = folder / "study.json", folder / "rows.csv"
    if fresh:
        rows_path.unlink(missing_ok=True)
    elif spec_path.exists():
        try:
            old = json.loads(spec_path.read_text("utf-8"))
        except (OSError, ValueError):
            old = None
        if old != json.loads(json.dumps(spec)):
            raise DataError(f"{folder}: holds a different study (study.json differs); use "
                            "another -o folder or --fresh to start over")
    elif rows_path.exists():
        raise DataError(f"{rows_path}: rows without study.json; use --fresh to start over")
    atomic_write_json(spec_path, spec, indent=2)
    return rows_from_csv(rows_path)


def run_study(func: Callable[..., Any], args: tuple[Any, ...], count: int,
              spec: dict[str, Any], columns: Sequence[str], *,
              folder: str | os.PathLike[str] | None = None, scheduler: str | None = None,
              workers: int | None = None, processes: bool = True, fresh: bool = False,
              progress: bool = True, what: str = "robots", batched: bool = False) -> StudyRun:
    """Run ``func(index, *args)`` for ``index in range(count)`` on Dask (module docstring).

    ``columns``: value columns known in advance (the CSV header; columns a row adds later are
    kept in memory and in the final, index-ordered rewrite). ``batched``: ``func(chunk, *args)``
    takes a list of indices and returns their rows (:func:`~bendmap.studies.engine.map_rows`).
    """
    if count < 1:
        raise DataError(f"a study needs at least one of its {what}, got {count}")
    done: list[RobotRow] = []
    writer = None
    if folder is not None:
        out = folder_for_output(folder, "study folder")
        done = [r for r in _check_folder(out, spec, fresh) if r.index < count]
        writer = RowWriter(out / "rows.csv", columns)
    have = {r.index for r in done}
    todo = [i for i in range(count) if i not in have]
    rows = list(done)

    def on_row(row: RobotRow) -> None:
        rows.append(row)
        if writer is not None:
            writer.write(row)

    try:
        if todo:
            bar = ProgressBar(count, what, done=len(done)) if progress else None
            with client_for(scheduler, workers=workers, processes=processes) as client:
                map_rows(client, func, todo, *args, on_row=on_row, progress=bar,
                         batched=batched)
    finally:
        if writer is not None:
            writer.close()
    rows.sort(key=lambda r: r.index)
    if folder is not None:
        write_rows_csv(Path(folder) / "rows.csv", rows, columns_of(rows, columns))
    return StudyRun(tuple(rows), len(done), None if folder is None else Path(folder))
