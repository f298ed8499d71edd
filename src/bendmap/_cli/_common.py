"""Helpers shared by the subcommand modules."""

from __future__ import annotations

import argparse
import json
import math
import sys
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import MAX_UNITS


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose errors are one line: ``PROG: error: MESSAGE (see PROG --help)``."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _clean(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _clean(obj.tolist())
    if isinstance(obj, np.generic):
        return _clean(obj.item())
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def print_json(obj: Any) -> None:
    """Print ``obj`` as JSON (NaN/inf become null, numpy values become Python values)."""
    json.dump(_clean(obj), sys.stdout, indent=2, sort_keys=False)
    sys.stdout.write("\n")


def floats_from_text(text: str, what: str) -> tuple[float, ...]:
    """Parse ``"1,2.5,3"`` (blank items ignored); ``what`` names the option in the error."""
    try:
        return tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise DataError(f"{what}: expected comma-separated numbers, got {text!r}") from None


def ints_from_text(text: str, what: str, *, lo: int, hi: int) -> tuple[int, ...]:
    """Parse ``"1,2,3"`` as integers in ``lo..hi`` (blank items ignored; at least one).

    Only plain decimal digits count: ``1.9``, ``1e0`` or ``2.0`` are refused, not rounded.
    ``what`` names the option in the one-line :class:`~bendmap.errors.DataError`.
    """
    items = [v.strip() for v in text.split(",") if v.strip()]
    ok = bool(items) and all(
        v.removeprefix("+").isascii() and v.removeprefix("+").isdigit() and lo <= int(v) <= hi
        for v in items)
    if not ok:
        raise DataError(f"{what} must be comma-separated integers, got {text!r}; valid: "
                        f"{lo}..{hi}")
    return tuple(int(v) for v in items)


def sizes_from_text(text: str, what: str = "--units") -> tuple[int, ...]:
    """Robot sizes ``"1,2,3"``: integers in 1..:data:`bendmap.naming.MAX_UNITS`."""
    return ints_from_text(text, what, lo=1, hi=MAX_UNITS)


def statics_map_from_arg(path: str | None, *, sections_hint: str | None = None) -> Any:
    """The statics map in ``path`` (``bendmap fit`` JSON), or the embedded reference map.

    ``sections_hint`` (e.g. ``"plan it with --sections {n}"``): a multi-section map in
    ``path`` is refused in one line, ``"<path>: a multi-section map (S sections); <hint>"``
    with ``{n}`` the map's sections; without it such a file fails the statics map's schema
    check, as any other file does."""
    if path is None:
        from bendmap.reference import reference_map

        return reference_map()
    if sections_hint is None:
        from bendmap.statics.io import load_map

        return load_map(path)
    from bendmap.statics.io_sections import load_any_map
    from bendmap.statics.sections import SectionsMap

    got = load_any_map(path)
    if isinstance(got, SectionsMap):
        raise DataError(f"{path}: a multi-section map ({got.n_sections} sections); "
                        + sections_hint.format(n=got.n_sections))
    return got


# --- one spelling per concept (docs/cli.md) -------------------------------------------------

def units_arg(text: str) -> int:
    """``--units N``: one robot size, an integer (an argparse ``type``; the range 1..MAX_UNITS
    is checked by :func:`bendmap.naming.check_n_units` where the size is used)."""
    v = text.strip()
    if not (v.lstrip("+-").isascii() and v.lstrip("+-").isdigit()):
        hint = " (this command takes one robot size)" if "," in text else ""
        raise argparse.ArgumentTypeError(
            f"expected one robot size, an integer in 1..{MAX_UNITS}, got {text!r}{hint}")
    return int(v)


def add_units(p: Any, help: str, **kw: Any) -> None:
    """``--units N``: the robot size (number of units) of a one-robot command."""
    p.add_argument("--units", type=units_arg, metavar="N", help=help, **kw)


def add_out(p: Any, metavar: str, help: str, *, required: bool = False,
            old: tuple[str, ...] = ("--output",), **kw: Any) -> None:
    """``-o/--out``: what the command writes (a file or a folder); ``old`` spellings are kept
    as hidden aliases that still work."""
    group = p.add_mutually_exclusive_group(required=required)
    group.add_argument("-o", "--out", dest="out", metavar=metavar, help=help, **kw)
    for name in old:
        group.add_argument(name, dest="out", help=argparse.SUPPRESS, **kw)


def add_map(p: Any, help: str = "statics map (default: the map of the embedded reference "
            "data)", *, old_option: bool = False, **kw: Any) -> None:
    """The map as an optional positional ``MAP.json``; ``old_option`` keeps ``--map`` as a
    hidden alias (read it with :func:`map_from_args`)."""
    p.add_argument("map", nargs="?", metavar="MAP.json", help=help, **kw)
    if old_option:
        p.add_argument("--map", dest="map_option", help=argparse.SUPPRESS, **kw)


def map_from_args(args: Any) -> Any:
    """``MAP.json`` or the hidden ``--map`` alias (None: neither); both at once is an error."""
    pos, opt = getattr(args, "map", None), getattr(args, "map_option", None)
    if pos is not None and opt is not None:
        raise DataError(f"give the map once: MAP.json ({pos}) or --map ({opt}), not both")
    return pos if pos is not None else opt
