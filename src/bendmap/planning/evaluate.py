"""Score a given plan: configuration files (``CONFIG.csv``) and column angles per step.

A configuration file has a header with ``step`` and one ``theta_<unit>_deg`` column per unit
(the plan-table columns of ``bendmap.planning.insertion``); ``tl_g`` and ``ts_g`` are kept when
present; other columns (the paper's own figure, scores of a written plan) are not read.
``#`` lines are comments.
"""

from __future__ import annotations

import math
import os

import numpy as np

from bendmap.errors import DataError
from bendmap.fileio import finite_cell, read_numbered_rows
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.naming import check_n_units
from bendmap.planning.insertion import (
    column_index_from_role,
    insertion_steps,
    theta_columns,
    theta_from_columns,
)
from bendmap.planning.paths import ReferencePath
from bendmap.planning.result import Plan, plan_step
from bendmap.planning.scoring import scores_from_theta

__all__ = ["ConfigTable", "read_config_csv", "plan_from_columns"]

#: Largest joint angle magnitude a configuration file may hold [deg].
MAX_ABS_THETA_DEG = 90.0


class ConfigTable:
    """Steps and column angles read from a configuration file (read-only arrays).

    Attributes: ``steps`` (S,) int, ``columns_deg`` (S, n), ``tl_g`` / ``ts_g`` (S,) (NaN when
    the file has none), ``lines`` (S,) the file line of each row, ``source`` the file name.
    """

    def __init__(self, steps: np.ndarray, columns_deg: np.ndarray, tl_g: np.ndarray,
                 ts_g: np.ndarray, lines: np.ndarray, source: str) -> None:
        for arr in (steps, columns_deg, tl_g, ts_g, lines):
            arr.setflags(write=False)
        self.steps, self.columns_deg, self.tl_g, self.ts_g = steps, columns_deg, tl_g, ts_g
        self.lines, self.source = lines, source


def read_config_csv(path: str | os.PathLike[str], *, n_units: int = 3) -> ConfigTable:
    """Read a configuration file for an ``n_units`` robot (see the module docstring)."""
    n = check_n_units(n_units)
    name, header_line, header, rows = read_numbered_rows(path, what="configuration file")
    need = ("step", *theta_columns(n))
    missing = [c for c in need if c not in header]
    if missing:
        raise DataError(f"{name}: line {header_line}: missing column(s) {', '.join(missing)}; "
                        f"a configuration for {n} units needs {', '.join(need)}")
    optional = [c for c in ("tl_g", "ts_g") if c in header]
    steps, cols, tens, lines = [], [], [], []
    for lineno, row in rows:
        if len(row) != len(header):
            raise DataError(f"{name}: line {lineno}: expected {len(header)} fields, got {len(row)}")
        rec = dict(zip(header, (v.strip() for v in row), strict=True))
        values = {col: math.nan if col in optional and rec[col] == ""
                  else finite_cell(name, lineno, col, rec[col]) for col in (*need, *optional)}
        step = values["step"]
        if step != int(step) or step < 1:
            raise DataError(f"{name}: line {lineno}: column step: must be an integer >= 1, "
                            f"got {rec['step']!r}")
        for col in need[1:]:
            if abs(values[col]) > MAX_ABS_THETA_DEG:
                raise DataError(f"{name}: line {lineno}: column {col}: {values[col]:g} deg is "
                                f"outside [-{MAX_ABS_THETA_DEG:g}, {MAX_ABS_THETA_DEG:g}] deg")
        for col in optional:
            if values[col] < 0:  # NaN (a blank cell) passes
                raise DataError(f"{name}: line {lineno}: column {col}: {values[col]:g} g is "
                                "below zero; a tendon tension is >= 0 g")
        if int(step) in steps:
            raise DataError(f"{name}: line {lineno}: column step: step {int(step)} appears twice")
        steps.append(int(step))
        cols.append([values[c] for c in need[1:]])
        tens.append([values.get("tl_g", math.nan), values.get("ts_g", math.nan)])
        lines.append(lineno)
    if not steps:
        raise DataError(f"{name}: no configuration rows after the header")
    tarr = np.asarray(tens, dtype=float)
    return ConfigTable(np.asarray(steps), np.asarray(cols, dtype=float), tarr[:, 0].copy(),
                       tarr[:, 1].copy(), np.asarray(lines), name)


def plan_from_columns(config: ConfigTable, path: ReferencePath, *, n_units: int = 3,
                      step_mm: float = 4.375, unit: UnitGeometry = PAPER_UNIT) -> Plan:
    """Score the configuration of every row at its step; a :class:`Plan` named ``evaluate``.

    Columns of units not outside at a row's step must be 0 (they are in the channel).
    """
    all_steps = insertion_steps(path, n_units=n_units, step_mm=step_mm, unit=unit)
    out = []
    for k, step in enumerate(config.steps):
        where = f"{config.source}: line {config.lines[k]}"
        if step > len(all_steps):
            raise DataError(f"{where}: column step: {step} is beyond the last insertion step "
                            f"{len(all_steps)} (step_mm {step_mm:g})")
        ins = all_steps[step - 1]
        cols = config.columns_deg[k]
        theta = theta_from_columns(cols, ins.n_outside)
        mask = np.ones(n_units, dtype=bool)
        mask[column_index_from_role(n_units, ins.n_outside)] = False
        if np.any(cols[mask] != 0):
            bad = theta_columns(n_units)[int(np.flatnonzero(mask & (cols != 0))[0])]
            raise DataError(f"{where}: column {bad}: at step {step} only {ins.n_outside} unit(s) "
                            "are outside the channel; this column must be 0")
        out.append(plan_step(step, ins.depth_mm, ins.n_outside, cols, config.tl_g[k],
                             config.ts_g[k], scores_from_theta(theta, ins, unit=unit)))
    return Plan("evaluate", n_units, tuple(out))

