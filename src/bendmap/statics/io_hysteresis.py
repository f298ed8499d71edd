"""The hysteresis map (:class:`~bendmap.hysteresis.branchmap.HysteresisMap`) as versioned JSON.

The file holds the schema name and, per unit, its bend and release surfaces (orders, sample
count, RMS residual, coefficients) and level ranges. Loading checks every field and every unit
(:func:`bendmap.statics.mapcheck.check_unit_branches`); errors name the file and the field.
"""

from __future__ import annotations

import os
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, json_from_file
from bendmap.hysteresis.branchmap import RANGE_FIELDS, HysteresisMap, UnitBranches
from bendmap.statics.io import _Fields, _names
from bendmap.statics.mapcheck import check_unit_branches

__all__ = ["HYSTERESIS_SCHEMA", "save_hysteresis_map", "load_hysteresis_map",
           "hysteresis_map_from_dict"]

HYSTERESIS_SCHEMA = "bendmap.hysteresis/1"


def save_hysteresis_map(path: str | os.PathLike[str], hmap: HysteresisMap) -> None:
    """Write the map as versioned JSON, atomically."""
    doc = {"schema": HYSTERESIS_SCHEMA, "units": [u.to_dict() for _, u in sorted(hmap.units.items())]}
    atomic_write_json(path, doc)


def load_hysteresis_map(path: str | os.PathLike[str]) -> HysteresisMap:
    """Read a map written by :func:`save_hysteresis_map` (DataError on anything malformed)."""
    return hysteresis_map_from_dict(json_from_file(path, "hysteresis map"), source=str(path))


def hysteresis_map_from_dict(doc: Any, *, source: str = "<memory>") -> HysteresisMap:
    """The map of a parsed hysteresis-map document (``source`` names it in errors); every
    unit is checked (:func:`bendmap.statics.mapcheck.check_unit_branches`)."""
    if not isinstance(doc, dict) or doc.get("schema") != HYSTERESIS_SCHEMA:
        got = doc.get("schema") if isinstance(doc, dict) else type(doc).__name__
        raise DataError(f"{source}: field 'schema' is {got!r}; expected {HYSTERESIS_SCHEMA!r}")
    f = _Fields(source)
    units: dict[tuple[int, str], UnitBranches] = {}
    for i, d in enumerate(f.get(doc, "units", "", "list")):
        w = f"units[{i}]"
        n, unit, _ = _names(d, f, w, with_direction=False)
        for branch in ("bend", "release"):
            s = f.get(d, branch, w, "dict")
            for key, kind in (("theta_order", "int"), ("tl_order", "int"),
                              ("n_samples", "int"), ("rms_g", "float")):
                f.get(s, key, f"{w}.{branch}", kind)
            for k, v in enumerate(f.get(s, "coef", f"{w}.{branch}", "list")):
                f.check(v, f"{w}.{branch}.coef[{k}]", "float")
        for key in ("levels_g", *RANGE_FIELDS):
            if key in d or key == "levels_g":  # (files before the rename: other range keys)
                for k, v in enumerate(f.get(d, key, w, "list")):
                    f.check(v, f"{w}.{key}[{k}]", "float")
        try:
            ub = UnitBranches.from_dict(d)
        except DataError as exc:
            raise f.fail(w, str(exc)) from None
        if (n, unit) in units:
            raise f.fail(w, f"duplicate unit n_units={n}, unit={unit}")
        units[(n, unit)] = check_unit_branches(ub, source, w)
    return HysteresisMap(units=units)
