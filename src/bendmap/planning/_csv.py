"""Reading the planning CSV files (reference paths, configurations): numbered rows and cells.

Blank lines and lines starting with ``#`` are skipped; errors name the file, line and column.
The readers are :func:`bendmap.fileio.read_numbered_rows` and :func:`bendmap.fileio.finite_cell`
(the section grid of the validation reads its file with them too).
"""

from __future__ import annotations

from bendmap.fileio import finite_cell, read_numbered_rows

__all__ = ["read_numbered_rows", "finite_cell"]
