"""The interactive explorer: one self-contained HTML page of a statics map
(``bendmap explore [MAP.json] -o explore.html``; ``docs/figures.md``).

The page embeds the map's flat tables (:func:`~bendmap.export.tables.c_tables_from_map`, the
arrays the C export compiles in) as JSON and evaluates them in the browser with a port of the C
code's arithmetic (:mod:`bendmap.export.explorer_script`): sliders for T_l and T_s draw the robot's
shape (the planar kinematics of ``docs/conventions.md``) and list every unit's angle, regime
(rest, bending, at stop) and feasibility; the inverse mode takes one unit's target angle and shows
the T_s the map gives. No network: CSS and script are inline. A multi-section map
(:class:`~bendmap.statics.sections.SectionsMap`) gets its own page
(:mod:`bendmap.export.explorer_sections`): a (T_l, T_s) slider pair per section, and an inverse
mode (a target bend per section).

It lives in :mod:`bendmap.export` rather than :mod:`bendmap.viz` because it is an export of the
map's coefficients to another runtime, like the C source, and shares its tables and arithmetic;
the figures in :mod:`bendmap.viz` are matplotlib renderings of computed results.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.export.explorer_page import PAGE_TEMPLATE, page_from_data, slider_ranges
from bendmap.export.explorer_script import SCRIPT
from bendmap.export.explorer_sections import (
    explorer_data_from_sections_map,
    explorer_html_from_sections_map,
)
from bendmap.export.tables import c_tables_from_map
from bendmap.fileio import atomic_write_text
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.naming import DIRECTIONS, unit_names
from bendmap.statics.sections import SectionsMap
from bendmap.viz.palette import UNIT_COLOURS

__all__ = ["EXPLORER_FORMAT", "explorer_data_from_map", "explorer_html_from_map", "write_explorer"]

#: Format tag of the JSON the page embeds.
EXPLORER_FORMAT = "bendmap.explorer/1"

# colours of the units, as in the figures (one palette, no matplotlib import)
_UNIT_COLOURS = UNIT_COLOURS


def explorer_data_from_map(statics_map: Any, *, unit: UnitGeometry = PAPER_UNIT) -> dict[str, Any]:
    """The JSON-ready data the page embeds: the C tables, names, slider ranges, unit height.

    Parameters
    ----------
    statics_map : StaticsMap or SectionsMap
        A single-section map, or a multi-section one
        (:func:`~bendmap.export.explorer_sections.explorer_data_from_sections_map`).
    unit : UnitGeometry
        Unit dimensions for the drawing (``height_mm`` [mm]).
    """
    if isinstance(statics_map, SectionsMap):
        return explorer_data_from_sections_map(statics_map, unit=unit)
    if not hasattr(statics_map, "unit_maps"):
        raise DataError("explore: the explorer takes a statics map or a multi-section map; "
                        f"got {type(statics_map).__name__}")
    t = c_tables_from_map(statics_map)
    tables: dict[str, Any] = {name: getattr(t, name).tolist() for name in t.__dataclass_fields__}
    tables["nc"] = t.nc
    sizes = [n for n in statics_map.sizes() if statics_map.directions(n)]
    if not sizes:
        raise DataError("explore: the map has no robot size with curves for every unit")
    from bendmap import __version__

    return {
        "format": EXPLORER_FORMAT, "bendmap_version": __version__,
        "source": str(getattr(statics_map, "source", "?")),
        "source_sha256": getattr(statics_map, "source_sha256", "") or "unknown",
        "unit_height_mm": unit.height_mm, "max_bend_deg": unit.max_bend_deg,
        "direction_names": list(DIRECTIONS), "sizes": sizes,
        "units": {str(n): list(unit_names(n)) for n in sizes},
        "unit_colours": {str(n): [_UNIT_COLOURS.get(u, "gray") for u in unit_names(n)]
                         for n in sizes},
        "directions": {str(n): list(statics_map.directions(n)) for n in sizes},
        "ranges": {str(n): {d: slider_ranges(statics_map, n, d) for d in statics_map.directions(n)}
                   for n in sizes},
        "tables": tables,
    }


def explorer_html_from_map(statics_map: Any, *, unit: UnitGeometry = PAPER_UNIT) -> str:
    """The explorer page of ``statics_map`` (one self-contained HTML document, no network);
    a :class:`~bendmap.statics.sections.SectionsMap` gets the multi-section page."""
    if isinstance(statics_map, SectionsMap):
        return explorer_html_from_sections_map(statics_map, unit=unit)
    return page_from_data(PAGE_TEMPLATE, SCRIPT, explorer_data_from_map(statics_map, unit=unit))


def write_explorer(statics_map: Any, path: str | os.PathLike[str], *,
                   unit: UnitGeometry = PAPER_UNIT) -> Path:
    """Write the explorer page of ``statics_map`` to ``path`` atomically; return the path."""
    out = Path(path)
    if out.is_dir():
        raise DataError(f"explore: {out} is a folder; give the page's file name, e.g. "
                        f"{out / 'explore.html'}")
    atomic_write_text(out, explorer_html_from_map(statics_map, unit=unit))
    return out
