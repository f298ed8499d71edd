"""The explorer page of a multi-section map (:class:`~bendmap.statics.sections.SectionsMap`):
one (T_l, T_s) slider pair per section, the composed forward evaluated in the browser.

The page embeds every section's flat tables (:func:`~bendmap.export.tables.c_tables_from_map`,
the arrays the C export compiles in), the arms [mm] and the fitted capstan ``mu``, and
:mod:`bendmap.export.explorer_sections_script` ports
:func:`~bendmap.statics.section_chain.theta_from_chain` operation for operation: for every joint,
base outward, the equivalent tendon pair of the capstan-propagated tensions of every section
whose tendons pass it, then its section's unit map (the C arithmetic of
:mod:`bendmap.export.explorer_core`), at the tendons' directions on the ramp from
``T_s = T_l``. It
draws the whole robot (sections coloured, distal first as in ``docs/conventions.md``) and lists
every unit's angle and each section's bend. Its inverse mode (a target bend and T_l per section
-> T_s per section) is :mod:`bendmap.export.explorer_sections_inverse`.
"""

from __future__ import annotations

from typing import Any

from bendmap.errors import DataError
from bendmap.export.explorer_page import SECTIONS_TEMPLATE, page_from_data, slider_ranges
from bendmap.export.explorer_sections_script import SECTIONS_SCRIPT
from bendmap.export.tables import c_tables_from_map
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.naming import DIRECTIONS, section_names, unit_names
from bendmap.statics.sections import SectionsMap
from bendmap.viz.palette import SECTION_COLOURS

__all__ = ["SECTIONS_EXPLORER_FORMAT", "explorer_data_from_sections_map",
           "explorer_html_from_sections_map"]

#: Format tag of the JSON the multi-section page embeds.
SECTIONS_EXPLORER_FORMAT = "bendmap.explorer_sections/1"


def _section_data(smap: Any, k: int) -> dict[str, Any]:
    """One section's part of the page: its C tables, unit names and slider ranges."""
    t = c_tables_from_map(smap)
    tables: dict[str, Any] = {name: getattr(t, name).tolist() for name in t.__dataclass_fields__}
    tables["nc"] = t.nc
    tables["ts_on"] = [float(v) for um in smap.unit_maps for v in um.ts_onset_g]  # first_stair
    return {"n_units": k, "units": list(unit_names(k)), "tables": tables,
            "ranges": slider_ranges(smap, k, "bend")}


def explorer_data_from_sections_map(sections_map: SectionsMap, *,
                                    unit: UnitGeometry = PAPER_UNIT) -> dict[str, Any]:
    """The JSON-ready data the multi-section page embeds (sections distal first).

    Parameters
    ----------
    sections_map : SectionsMap
        The composed map: every section's map (its ``bend`` unit maps), arms [mm], ``mu`` [-].
    unit : UnitGeometry
        Unit dimensions for the drawing (``height_mm`` [mm]).
    """
    if not isinstance(sections_map, SectionsMap):
        raise DataError("explore: explorer_data_from_sections_map takes a SectionsMap; got "
                        f"{type(sections_map).__name__}")
    if sections_map.calibration_wrap:
        raise DataError("explore: the page computes the composed map without the "
                        "calibration-wrap correction; explore the map with calibration_wrap "
                        "false")
    from bendmap import __version__

    first = sections_map.section_maps[0]
    names = section_names(sections_map.n_sections)
    sections = [dict(_section_data(m, k), name=name,
                     colour=SECTION_COLOURS[j % len(SECTION_COLOURS)])
                for j, (m, k, name) in enumerate(zip(sections_map.section_maps,
                                                     sections_map.units_per_section, names,
                                                     strict=True))]
    return {
        "format": SECTIONS_EXPLORER_FORMAT, "bendmap_version": __version__,
        "source": str(getattr(sections_map, "source", None) or getattr(first, "source", "?")),
        "source_sha256": getattr(first, "source_sha256", "") or "unknown",
        "unit_height_mm": unit.height_mm, "direction_names": list(DIRECTIONS),
        "arm_mm": [float(a) for a in sections_map.arm_mm], "mu": float(sections_map.mu),
        "unit_names": list(sections_map.unit_names), "sections": sections,
    }


def explorer_html_from_sections_map(sections_map: SectionsMap, *,
                                    unit: UnitGeometry = PAPER_UNIT) -> str:
    """The explorer page of a multi-section map (one self-contained HTML document)."""
    return page_from_data(SECTIONS_TEMPLATE, SECTIONS_SCRIPT,
                          explorer_data_from_sections_map(sections_map, unit=unit))
