"""Validating sweep columns into a :class:`~bendmap.sweeps.table.Sweeps`.

:func:`sweeps_from_columns` checks every row (numbers, ranges, unit names, directions), then the
rows together (repeats, T_l fixed within a sweep, bending only with T_s above T_l) and the
multi-section columns, and names the source, line, column, value and valid range on failure.
:func:`sweeps_from_generated_columns` builds the same table from columns bendmap itself wrote
(the twin's sweeps), without the checks of how they were written.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import DIRECTIONS, MAX_SECTIONS, MAX_UNITS, unit_names
from bendmap.sweeps.table import (
    EXPERIMENTS,
    INT_COLUMNS,
    MIN_SAMPLES_PER_LEVEL,
    OPTIONAL_COLUMNS,
    REQUIRED_COLUMNS,
    SECTION_COLUMNS,
    SECTION_THETA_RANGE_DEG,
    STR_COLUMNS,
    TENSION_RANGE_G,
    THETA_RANGE_DEG,
    Sweeps,
)

__all__ = ["sweeps_from_columns", "sweeps_from_generated_columns"]

_OPTIONAL = OPTIONAL_COLUMNS + SECTION_COLUMNS

#: A plain decimal number as a lab's software writes it (ASCII digits, optional sign, point and
#: exponent); ``float()`` alone also takes ``1_0_0`` and non-ASCII digits, which no CSV means.
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?|[+-]?(?:nan|inf|infinity)",
                     re.ASCII | re.IGNORECASE)
#: A bend-sweep sample with T_s below T_l cannot be bent by more than sensor noise [deg].
BEND_BELOW_TL_MAX_DEG = 2.0


def _number(v: Any) -> float:
    if isinstance(v, str) and not _NUMBER.fullmatch(v.strip()):
        raise ValueError(v)
    return float(v)


def _stripped(raw: Any) -> np.ndarray:
    """A string column with surrounding blanks removed, as the narrowest ``<U`` array (a
    string array, as the twin writes, is stripped in one vectorised call)."""
    if isinstance(raw, np.ndarray) and raw.dtype.kind == "U":
        s = np.strings.strip(raw)
        width = int(np.strings.str_len(s).max()) if s.size else 1
        return s.astype(f"<U{max(width, 1)}")
    return np.asarray([str(v).strip() for v in raw], dtype=object).astype(str)


def _check_consistency(out: Mapping[str, np.ndarray], where: Callable[[int, str], str]) -> None:
    """Rows that are each in range but together make no sense: repeats, T_l changing inside
    one sweep, a bend sweep bent with T_s below T_l."""
    # a multi-section table repeats unit names in every section: the section is part of a key
    section = out["section"] if "section" in out else np.zeros(len(out["sweep_id"]), np.int64)
    key = np.stack([out["n_units"], out["sweep_id"], out["sample"], section], axis=1)
    order = np.lexsort((out["unit"], key[:, 3], key[:, 2], key[:, 1], key[:, 0]))
    same = np.all(key[order][1:] == key[order][:-1], axis=1) & (
        out["unit"][order][1:] == out["unit"][order][:-1])
    if same.any():
        k = int(np.flatnonzero(same)[0])
        i, j = sorted((int(order[k]), int(order[k + 1])))
        raise DataError(f"{where(j, 'sample')}: duplicates an earlier row ({where(i, 'sample')}): "
                        f"sweep_id {int(out['sweep_id'][j])}, sample {int(out['sample'][j])}, unit "
                        f"{out['unit'][j]} appear twice; each sample of a unit is one row")
    sid = out["sweep_id"]
    _, first, inverse = np.unique(np.stack([sid, section], axis=1), axis=0, return_index=True,
                                  return_inverse=True)
    inverse = inverse.reshape(-1)
    for col in ("tl_g", "n_units"):
        ref = out[col][first][inverse]
        bad = out[col] != ref
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DataError(f"{where(i, col)}: value {out[col][i]:g} differs from {ref[i]:g} earlier "
                            f"in sweep {int(sid[i])}; {col} is fixed within a sweep")
    _check_bend_above_tl(out, where)


def _check_bend_above_tl(out: Mapping[str, np.ndarray], where: Callable[[int, str], str]) -> None:
    """No bend-sweep sample bent by more than noise with T_s below T_l."""
    bad = ((out["direction"] == "bend") & (out["ts_g"] < out["tl_g"])
           & (out["theta_deg"] > BEND_BELOW_TL_MAX_DEG))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(f"{where(i, 'ts_g')}: T_s = {out['ts_g'][i]:g} g is below T_l = "
                        f"{out['tl_g'][i]:g} g on a bend sweep, yet theta = "
                        f"{out['theta_deg'][i]:g} deg: bending needs T_s > T_l (columns tl_g and "
                        "ts_g swapped?)")


def _check_section_columns(out: Mapping[str, np.ndarray], where: Callable[[int, str], str],
                          source: str) -> None:
    """The multi-section columns: all or none, sections in 1..n_sections, known experiments."""
    have = [c for c in SECTION_COLUMNS if c in out]
    if not have:
        return
    if len(have) != len(SECTION_COLUMNS):
        missing = [c for c in SECTION_COLUMNS if c not in out]
        raise DataError(f"{source}: multi-section columns come together: missing "
                        f"{', '.join(missing)} beside {', '.join(have)}")
    ns, sec, exp = out["n_sections"], out["section"], out["experiment"]
    for col, bad, valid in (("n_sections", (ns < 1) | (ns > MAX_SECTIONS), f"1..{MAX_SECTIONS}"),
                            ("section", (sec < 1) | (sec > ns), "1..n_sections")):
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DataError(f"{where(i, col)}: value {int(out[col][i])} is out of range {valid}")
    bad = ~np.isin(exp, EXPERIMENTS)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(f"{where(i, 'experiment')}: value {str(exp[i])!r} is not an experiment; "
                        f"valid: {', '.join(EXPERIMENTS)}")


def _where(source: str, line: int | None, column: str) -> str:
    if line is None:
        return f"{source}: column {column!r}"
    return f"{source}, line {line}, column {column!r}"


def sweeps_from_columns(columns: Mapping[str, Any], *, source: str = "<memory>",
                        lines: np.ndarray | None = None,
                        min_samples: int = MIN_SAMPLES_PER_LEVEL) -> Sweeps:
    """Validate columns and build a :class:`Sweeps`.

    Parameters
    ----------
    columns : mapping of column name -> sequence
        Must hold exactly the required columns and any of the optional ones.
    source : str
        Name used in error messages (the file name).
    lines : array of int, optional
        File line number of each row, for error messages.
    min_samples : int
        Fewest rows a (n_units, unit, direction, tl_g) group may have.

    Raises
    ------
    DataError
        Naming the source, line, column, bad value and the valid range.
    """
    names = list(columns)
    missing = [c for c in REQUIRED_COLUMNS if c not in columns]
    if missing:
        raise DataError(f"{source}: missing column(s) {', '.join(missing)}; required: "
                        f"{', '.join(REQUIRED_COLUMNS)}")
    extra = [c for c in names if c not in REQUIRED_COLUMNS + _OPTIONAL]
    if extra:
        raise DataError(f"{source}: unknown column(s) {', '.join(extra)}; allowed: "
                        f"{', '.join(REQUIRED_COLUMNS + _OPTIONAL)}")
    n = len(columns["n_units"])

    def line_of(i: int) -> int | None:
        return None if lines is None else int(lines[i])

    def where(i: int, col: str) -> str:
        ln = line_of(i)
        return _where(source, ln, col) if ln is not None else f"{source}, row {i}, column {col!r}"

    out: dict[str, np.ndarray] = {}
    for col in names:
        raw = columns[col]
        if len(raw) != n:
            raise DataError(f"{source}: column {col!r} has {len(raw)} rows, expected {n}")
        if col in STR_COLUMNS:
            out[col] = _stripped(raw)
            continue
        if isinstance(raw, np.ndarray) and raw.dtype.kind in "iuf":
            arr = raw.astype(float)
        else:
            arr = np.empty(n, dtype=float)
            for i, v in enumerate(raw):
                try:
                    arr[i] = _number(v)
                except (TypeError, ValueError):
                    raise DataError(f"{where(i, col)}: value {v!r} is not a number") from None
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise DataError(f"{where(i, col)}: value {float(arr[i])!r} is not finite "
                            "(NaN and inf are not allowed)")
        if col in INT_COLUMNS:
            frac = arr != np.round(arr)
            if frac.any():
                i = int(np.flatnonzero(frac)[0])
                raise DataError(f"{where(i, col)}: value {float(arr[i])!r} is not an integer")
            neg = arr < 0
            if neg.any():
                i = int(np.flatnonzero(neg)[0])
                raise DataError(f"{where(i, col)}: value {float(arr[i])!r} is negative; must be >= 0")
            out[col] = arr.astype(np.int64)
        else:
            out[col] = arr

    n_units = out["n_units"]
    bad = (n_units < 1) | (n_units > MAX_UNITS)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(f"{where(i, 'n_units')}: value {int(n_units[i])} is out of range 1..{MAX_UNITS}")
    _check_ranges(out, where)
    d = out["direction"]
    bad = ~np.isin(d, DIRECTIONS)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(f"{where(i, 'direction')}: value {str(d[i])!r} is not a direction; "
                        f"valid: {', '.join(DIRECTIONS)}")
    u = out["unit"]
    for size in np.unique(n_units):
        valid = unit_names(int(size))
        rows = np.flatnonzero((n_units == size) & ~np.isin(u, valid))
        if rows.size:
            i = int(rows[0])
            raise DataError(f"{where(i, 'unit')}: value {str(u[i])!r} is not a unit of an "
                            f"n_units={int(size)} robot; valid: {', '.join(valid)}")
    _check_consistency(out, where)
    _check_section_columns(out, where, source)
    sweeps = Sweeps(**out, source=source)
    _check_samples_per_level(sweeps, where, min_samples)
    return sweeps


def _check_ranges(out: dict[str, np.ndarray], where: Callable[[int, str], str]) -> None:
    """Tensions in :data:`TENSION_RANGE_G` and angles in the theta range (a section sweep's
    wider range when it has a ``section`` column); else the first row outside is named."""
    for col in ("tl_g", "ts_g"):
        lo, hi = TENSION_RANGE_G
        bad = (out[col] < lo) | (out[col] > hi)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = "negative" if out[col][i] < lo else "too large"
            raise DataError(f"{where(i, col)}: value {float(out[col][i])!r} is {what}; tensions must "
                            f"be in {lo:g}..{hi:g} g")
    lo, hi = SECTION_THETA_RANGE_DEG if "section" in out else THETA_RANGE_DEG
    th = out["theta_deg"]
    bad = (th < lo) | (th > hi)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise DataError(f"{where(i, 'theta_deg')}: value {float(th[i])!r} is outside "
                        f"{lo:g}..{hi:g} deg")


def _check_samples_per_level(sweeps: Sweeps, where: Callable[[int, str], str],
                             min_samples: int) -> None:
    """Every (n_units, unit, direction, tl_g) group has ``min_samples`` rows or more (else the
    first short group in :meth:`~Sweeps.keys` order, with its first row, is named)."""
    _, code = sweeps.group_codes()
    if not len(sweeps) or int(np.unique(code, return_counts=True)[1].min()) >= min_samples:
        return
    for key in sweeps.keys():
        m = sweeps.mask(n_units=key.n_units, unit=key.unit, direction=key.direction) & (
            sweeps.tl_g == key.tl_g)
        count = int(m.sum())
        if count < min_samples:
            i = int(np.flatnonzero(m)[0])
            raise DataError(
                f"{where(i, 'tl_g')}: T_l level {key.tl_g:g} g of n_units={key.n_units}, "
                f"unit={key.unit}, direction={key.direction} has {count} samples; at least "
                f"{min_samples} are needed to fit a curve")


def sweeps_from_generated_columns(columns: Mapping[str, np.ndarray], *, source: str,
                                  min_samples: int = MIN_SAMPLES_PER_LEVEL) -> Sweeps:
    """The :class:`Sweeps` that :func:`sweeps_from_columns` gives for columns bendmap wrote
    itself (the twin's sweeps, :func:`bendmap.twin.generate.sweeps_from_twin`): the same
    arrays and dtypes (tested), without the checks such columns pass by construction (names,
    numbers, unit names, repeats, T_l within a sweep). What the robot and the caller decide is
    still checked, with the same messages: the tension and angle ranges (a ``--tl`` level or
    a twin's ``max_bend_deg`` can reach past them), no bend sample bent with T_s below T_l, and
    ``min_samples`` per level (an as-built joint that releases in large steps leaves fewer).
    Anything read from a file or handed in by a user goes through :func:`sweeps_from_columns`.
    """
    out: dict[str, np.ndarray] = {}
    for col, raw in columns.items():
        if col in STR_COLUMNS:
            out[col] = _stripped(raw)
        elif col in INT_COLUMNS:
            out[col] = np.asarray(raw).astype(np.int64)
        else:
            out[col] = np.asarray(raw).astype(float)

    def where(i: int, col: str) -> str:
        return f"{source}, row {i}, column {col!r}"

    _check_ranges(out, where)  # a user's --tl or twin parameters may reach past them
    _check_bend_above_tl(out, where)
    sweeps = Sweeps(**out, source=source)
    _check_samples_per_level(sweeps, where, min_samples)
    return sweeps
