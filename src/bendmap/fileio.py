"""Reading the files bendmap loads: text and JSON, with errors that name the file and line.

Writing is atomic and lives with the sweep table (:func:`bendmap.sweeps.atomic_write_text`).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from bendmap.errors import DataError

__all__ = ["text_from_file", "json_from_file"]


def text_from_file(path: str | os.PathLike[str], what: str) -> str:
    """The UTF-8 text of ``path``; ``what`` names the kind of file in the error.

    Raises
    ------
    DataError
        ``"<path>: cannot read <what>: <reason>"`` or ``"<path>: not a UTF-8 text file"``.
    """
    p = Path(path)
    try:
        return p.read_text(encoding="utf-8")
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
