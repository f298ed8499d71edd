"""Reading the planning CSV files (reference paths, configurations): numbered rows and cells.

Blank lines and lines starting with ``#`` are skipped; errors name the file, line and column.
"""

from __future__ import annotations

import csv
import io
import math
import os

from bendmap.errors import DataError

__all__ = ["read_numbered_rows", "finite_cell"]


def read_numbered_rows(path: str | os.PathLike[str], *, what: str, empty_hint: str = ""
                       ) -> tuple[str, int, list[str], list[tuple[int, list[str]]]]:
    """``(name, header_line, header, rows)`` of a CSV file; ``rows`` are ``(line, fields)``.

    ``what`` names the file in errors (``"path file"``); ``empty_hint`` is added to the error
    of an empty file.
    """
    name = str(path)
    from bendmap.fileio import text_from_file

    text = text_from_file(path, what)
    numbered = [(i + 1, line) for i, line in enumerate(text.splitlines())
                if line.strip() and not line.lstrip().startswith("#")]
    if not numbered:
        raise DataError(f"{name}: empty {what}{empty_hint}")
    rows = list(csv.reader(io.StringIO("\n".join(line for _, line in numbered))))
    header = [h.strip() for h in rows[0]]
    body = [(lineno, row) for (lineno, _), row in zip(numbered[1:], rows[1:], strict=False)]
    return name, numbered[0][0], header, body


def finite_cell(name: str, lineno: int, col: str, raw: str) -> float:
    """The cell ``raw`` of column ``col`` as a finite float, or a DataError naming it."""
    raw = raw.strip()
    try:
        value = float(raw)
    except ValueError:
        raise DataError(f"{name}: line {lineno}: column {col}: not a number: {raw!r}") from None
    if not math.isfinite(value):
        raise DataError(f"{name}: line {lineno}: column {col}: must be finite, got {raw!r}")
    return value
