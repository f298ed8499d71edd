"""The options of a statics query (``inverse``, ``forward``, ``solve``): the map they name,
the single-section values, and the refusal of options that do not apply.

A statics map of single-section robots takes ``--units``, ``--unit``, ``--theta`` and one value
per tension; a sections map one value per section (``--section-bend``, ``--tl``, ``--ts``); with
``--input QUERIES.csv`` the file gives every value. Options of the other kind of map, or of a
single query with ``--input``, are refused in one line (they were ignored).
"""

from __future__ import annotations

import numpy as np

from bendmap._cli._common import floats_from_text, statics_map_from_arg
from bendmap.errors import DataError
from bendmap.naming import check_n_units, check_unit, unit_names

__all__ = ["load_any_map_arg", "single_values", "unit_for", "check_tension", "batch_or_check",
           "refuse_other_kind"]


def load_any_map_arg(path: str | None):
    """The map in ``path``: a statics map or a sections map (None: the reference map)."""
    if path is None:
        return statics_map_from_arg(None)
    from bendmap.statics.io_sections import load_any_map

    return load_any_map(path)


def single_values(args, *names: str) -> tuple[int, list[float]]:
    """``--units`` and the single-section values of ``names`` (one number each)."""
    if args.units is None:
        raise DataError("--units N is required for a statics map of single-section robots")
    vals = []
    for name in names:
        v = floats_from_text(str(getattr(args, name)), f"--{name}")
        if len(v) != 1:
            raise DataError(f"--{name}: one value for a single-section map, got {len(v)}")
        vals.append(v[0])
    return check_n_units(args.units), vals


def unit_for(n: int, unit: str | None) -> str:
    if unit is None:
        if n == 1:
            return "unit"
        raise DataError(f"--unit is required for --units {n}; valid: {', '.join(unit_names(n))}")
    return check_unit(n, unit)


def check_tension(value: float, option: str) -> float:
    """A tension given on the command line: finite and >= 0 g (tendons only pull)."""
    if not (np.isfinite(value) and value >= 0.0):
        raise DataError(f"{option} {value:g}: a tendon tension must be a finite number >= 0 g")
    return value


def batch_or_check(args, smap, kind: str, needed: tuple[str, ...]) -> int | None:
    """With ``--input``: answer the query file (exit code); else check the single query's
    options are there (None)."""
    from bendmap.statics.sections import SectionsMap

    single = ("units", "unit", "theta", "section_bend", "tl", "ts")
    if args.input is None:
        if args.out is not None:
            raise DataError("-o/--out writes the answers of --input QUERIES.csv; give --input, "
                            "or leave -o out for a single query")
        for name in needed:
            if getattr(args, name) is None:
                raise DataError(f"--{name} G is required (or --input QUERIES.csv for a table "
                                "of queries)")
        return None
    if isinstance(smap, SectionsMap):
        raise DataError("--input: batch queries need a statics map of single-section robots")
    given = [f"--{n.replace('_', '-')}" for n in single if getattr(args, n, None) is not None]
    if given:
        raise DataError(f"--input: the query file gives every value; drop {', '.join(given)}")
    from bendmap._cli._batch import run_batch

    return run_batch(args, smap, kind)


def refuse_other_kind(args, smap) -> None:
    """Refuse the options of the other kind of map (they were ignored): ``--units``, ``--unit``,
    ``--theta``, ``--extrapolate`` and ``--direction release`` with a sections map,
    ``--section-bend`` with a statics map."""
    from bendmap.statics.sections import SectionsMap

    if isinstance(smap, SectionsMap):
        given = [flag for flag, on in (
            ("--units", getattr(args, "units", None) is not None),
            ("--unit", getattr(args, "unit", None) is not None),
            ("--theta", getattr(args, "theta", None) is not None),
            ("--extrapolate", bool(getattr(args, "extrapolate", False))),
            ("--direction", getattr(args, "direction", "bend") != "bend")) if on]
        if given:
            raise DataError(f"{', '.join(given)}: not used with a sections map ({args.map}): "
                            "give one value per section, distal first (--section-bend, --tl, "
                            "--ts); leave them out")
    elif getattr(args, "section_bend", None) is not None:
        raise DataError("--section-bend: only for a sections map (bendmap fit of multi-section "
                        "sweeps); for a statics map give --units, --unit and --theta")
