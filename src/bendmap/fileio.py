"""Reading the files bendmap loads: text and JSON, with errors that name the file and line.

Writing is atomic (:func:`atomic_write_text`, :func:`atomic_write_bytes`): a failed write leaves
the old file intact.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import os
import sys
import tempfile
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

from bendmap.errors import DataError

__all__ = ["text_from_file", "json_from_file", "toml_from_file", "csv_rows_from_text",
           "atomic_write_text", "atomic_write_json", "atomic_write_bytes", "atomic_write_many",
           "folder_for_output", "read_numbered_rows", "finite_cell",
           "sha256_of_file", "text_table", "csv_text"]


def text_from_file(path: str | os.PathLike[str], what: str) -> str:
    """The UTF-8 text of ``path``; ``what`` names the kind of file in the error.

    A leading UTF-8 byte-order mark (as spreadsheet programs write) is dropped.

    Raises
    ------
    DataError
        ``"<path>: cannot read <what>: <reason>"`` or ``"<path>: not a UTF-8 text file"``.
    """
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise DataError(f"{p}: cannot read {what}: {exc.strerror or exc}") from None
    except UnicodeDecodeError as exc:
        raise DataError(f"{p}: not a UTF-8 text file ({exc.reason})") from None


def json_from_file(path: str | os.PathLike[str], what: str) -> Any:
    """The parsed JSON document of ``path`` (see :func:`text_from_file` for read errors).

    Raises
    ------
    DataError
        Also ``"<path>, line L, column C: not valid JSON (<reason>)"``.
    """
    text = text_from_file(path, what)
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        raise DataError(f"{Path(path)}, line {exc.lineno}, column {exc.colno}: not valid JSON "
                        f"({exc.msg})") from None
    except RecursionError:
        raise DataError(f"{Path(path)}: not a {what}: nested too deeply") from None
    except ValueError as exc:  # e.g. an integer of more digits than Python converts
        raise DataError(f"{Path(path)}: not a {what}: {exc}") from None


def csv_rows_from_text(text: str, source: str) -> Iterator[tuple[int, list[str]]]:
    """``(line, fields)`` of every CSV record of ``text``, blank and ``#`` lines skipped.

    Raises :class:`DataError` naming ``source`` and the line for a record the csv module cannot
    read (an unterminated quote, a field longer than its limit).
    """
    reader = csv.reader(io.StringIO(text))
    while True:
        try:
            row = next(reader)
        except StopIteration:
            return
        except csv.Error as exc:
            line = reader.line_num
            if "field larger than field limit" in str(exc):
                raise DataError(f"{source}, line {line}: a field is longer than "
                                f"{csv.field_size_limit()} characters; not a table of numbers"
                                ) from None
            raise DataError(f"{source}, line {line}: not valid CSV ({exc})") from None
        if not row or (len(row) == 1 and not row[0].strip()):
            continue
        if row[0].lstrip().startswith("#"):
            continue
        yield reader.line_num, row


def read_numbered_rows(path: str | os.PathLike[str], *, what: str, empty_hint: str = ""
                       ) -> tuple[str, int, list[str], list[tuple[int, list[str]]]]:
    """``(name, header_line, header, rows)`` of a CSV file; ``rows`` are ``(line, fields)``.

    ``what`` names the file in errors (``"path file"``); ``empty_hint`` is added to the error
    of an empty file.
    """
    name = str(path)
    numbered = list(csv_rows_from_text(text_from_file(path, what), name))
    if not numbered:
        raise DataError(f"{name}: empty {what}{empty_hint}")
    header_line, header = numbered[0]
    return name, header_line, [h.strip() for h in header], numbered[1:]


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


def toml_from_file(path: str | os.PathLike[str], what: str) -> dict[str, Any]:
    """The parsed TOML document of ``path`` (:mod:`tomllib`; ``tomli`` on Python 3.10).

    Raises
    ------
    DataError
        ``"<path>: cannot read <what>: <reason>"`` or ``"<path>: not valid TOML: <reason>"``.
    """
    if sys.version_info >= (3, 11):
        import tomllib as toml
    else:  # pragma: no cover - Python 3.10 only (tomli is a dependency there)
        import tomli as toml
    text = text_from_file(path, what)
    try:
        return dict(toml.loads(text))
    except toml.TOMLDecodeError as exc:
        raise DataError(f"{Path(path)}: not valid TOML: {exc}") from None


def atomic_write_text(path: str | os.PathLike[str], text: str) -> None:
    """Write ``text`` to ``path`` atomically: temp file in the same folder, fsync, rename.

    A failure at any point leaves an existing file at ``path`` untouched.
    """
    atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike[str], doc: Any, *, indent: int = 1,
                      allow_nan: bool = True) -> None:
    """``doc`` as JSON text (``indent``; NaN and infinities refused unless ``allow_nan``) and a
    final newline, written by :func:`atomic_write_text`."""
    atomic_write_text(path, json.dumps(doc, indent=indent, allow_nan=allow_nan) + "\n")


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> None:
    """Write ``data`` to ``path`` atomically (see :func:`atomic_write_text`).

    Raises
    ------
    DataError
        ``"<path>: cannot write: <reason>"`` naming the user's path (never the temporary file)
        and why: a missing folder, a folder without write permission, a full disk.
    """
    atomic_write_many([(path, data)])


def atomic_write_many(files: Sequence[tuple[str | os.PathLike[str], bytes]]) -> None:
    """Write several files all or none: every temp file first, then the renames.

    ``files`` holds ``(path, data)`` pairs. When any temp file cannot be written, none of the
    paths is touched (errors as :func:`atomic_write_bytes`), so a command that fails leaves no
    half of its outputs behind.
    """
    staged: list[tuple[str, Path]] = []
    current = Path()
    try:
        for path, data in files:
            staged.append((_staged(Path(path), data), Path(path)))
        for tmp, current in staged:
            os.replace(tmp, current)
    except BaseException as exc:
        for tmp, _ in staged:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        if isinstance(exc, OSError):
            reason = _write_reason(exc, _folder(current))
            raise DataError(f"{current}: cannot write: {reason}") from None
        raise


def _folder(path: Path) -> Path:
    return path.parent if str(path.parent) else Path(".")


def _staged(path: Path, data: bytes) -> str:
    """A temp file beside ``path`` holding ``data`` (fsynced, with the final file's mode)."""
    folder = _folder(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    except OSError as exc:
        raise DataError(f"{path}: cannot write: {_write_reason(exc, folder)}") from None
    try:
        # mkstemp makes the file private (0600): give it the mode of the file it replaces, or
        # the usual mode under the umask for a new one
        if path.exists():
            mode = path.stat().st_mode & 0o7777
        else:
            umask = os.umask(0)
            os.umask(umask)
            mode = 0o666 & ~umask
        os.chmod(tmp, mode)
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
    except BaseException as exc:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise DataError(f"{path}: cannot write: {_write_reason(exc, folder)}") from None
        raise
    return tmp


def _write_reason(exc: OSError, folder: Path) -> str:
    if not folder.exists():
        return f"the folder {folder} does not exist"
    if not folder.is_dir():
        return f"{folder} is not a folder"
    if not os.access(folder, os.W_OK | os.X_OK):
        return f"the folder {folder} is not writable"
    return exc.strerror or str(exc)


def folder_for_output(path: str | os.PathLike[str], what: str = "output folder") -> Path:
    """Create the output folder ``path`` (and its parents) if needed; return it.

    Raises :class:`DataError` naming the folder and the reason (a parent that is a file, no
    write permission) instead of an OSError traceback.
    """
    p = Path(path)
    try:
        p.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DataError(f"{p}: cannot create the {what}: {exc.strerror or exc}") from None
    if not os.access(p, os.W_OK | os.X_OK):
        raise DataError(f"{p}: the {what} is not writable")
    return p


def sha256_of_file(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]], *,
             comment: str | None = None) -> str:
    """CSV text of a header and rows: floats written with ``repr`` (they read back equal), a
    non-finite float as an empty field, anything else with ``str``; ``comment`` (one line) is
    written first as ``# comment``."""
    buf = io.StringIO()
    if comment is not None:
        buf.write("# " + comment + "\n")
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    for r in rows:
        w.writerow([_csv_cell(v) for v in r])
    return buf.getvalue()


def _csv_cell(v: Any) -> Any:
    if isinstance(v, float):
        return repr(v) if math.isfinite(v) else ""
    return v


def text_table(header: Sequence[str], rows: Sequence[Sequence[str]], *, markdown: bool = False,
               align: str = "", rule: bool = False) -> list[str]:
    """The one table printer: a header and rows of cell text as lines.

    Plain text (default): every column right-aligned to its widest cell, two spaces apart, with
    a dashed rule under the header when ``rule``. Markdown (``markdown=True``): a pipe table,
    ``|`` in cells escaped; ``align`` gives each column's alignment (``l`` or ``r``, default
    ``l``). Rows must have one cell per header column.
    """
    cells = [list(header)] + [list(r) for r in rows]
    bad = [i for i, r in enumerate(cells[1:]) if len(r) != len(header)]
    if bad:
        raise DataError(f"text_table: row {bad[0]} has {len(cells[bad[0] + 1])} cells, "
                        f"expected {len(header)}")
    if markdown:
        kinds = (align or "").ljust(len(header), "l")
        esc = [[c.replace("|", "\\|") for c in r] for r in cells]
        return (["| " + " | ".join(esc[0]) + " |",
                 "|" + "|".join(" ---: " if k == "r" else " --- " for k in kinds) + "|"]
                + ["| " + " | ".join(r) + " |" for r in esc[1:]])
    widths = [max(len(r[j]) for r in cells) for j in range(len(header))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    if rule:
        lines.insert(1, "  ".join("-" * w for w in widths))
    return lines
