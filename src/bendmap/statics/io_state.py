"""The state of a multi-section robot (``bendmap.sections_state``) as versioned JSON: the
tensions applied per section and every joint's angle, predicted or measured; the commander
(:func:`~bendmap.statics.section_commander.command_from_state`) starts from it.

    {"schema": "bendmap.sections_state", "schema_version": 1,
     "tl_g": [T_l per section], "ts_g": [T_s per section],      # distal first [gf]
     "theta_deg": {"s1.distal": ..., ...}}                      # every joint [deg]

``theta_deg`` is keyed by the map's unit names, as ``bendmap forward --json`` prints its
``theta_deg`` (that object can be pasted in; the forward's other keys are not state fields),
or from a tracker's reading. Errors name the file and the field.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, json_from_file
from bendmap.statics.io import check_schema
from bendmap.statics.section_commander import SectionsState

__all__ = ["STATE_SCHEMA", "STATE_SCHEMA_VERSION", "state_to_dict", "state_from_dict",
           "save_state", "load_state"]

#: Schema of a multi-section robot's state, version 1.
STATE_SCHEMA = "bendmap.sections_state"
#: Version of :data:`STATE_SCHEMA` (its own: a new statics-map version leaves state files be).
STATE_SCHEMA_VERSION = 1
_KNOWN = ("schema", "schema_version", "tl_g", "ts_g", "theta_deg")


def state_to_dict(state: SectionsState, unit_names: Sequence[str]) -> dict[str, Any]:
    """The JSON-ready content of ``state`` (its angles keyed by ``unit_names``, distal first)."""
    if len(unit_names) != len(state.theta_deg):
        raise DataError(f"state_to_dict: {len(unit_names)} unit names for "
                        f"{len(state.theta_deg)} angles")
    return {"schema": STATE_SCHEMA, "schema_version": STATE_SCHEMA_VERSION,
            "tl_g": list(state.tl_g), "ts_g": list(state.ts_g),
            "theta_deg": dict(zip(unit_names, state.theta_deg, strict=True))}


def state_from_dict(d: Any, unit_names: Sequence[str], n_sections: int, *,
                    source: str = "<memory>") -> SectionsState:
    """The state of a map of ``n_sections`` sections and joints ``unit_names``; DataError
    names the source and the field."""
    f = check_schema(d, source, STATE_SCHEMA, "a sections state", (STATE_SCHEMA_VERSION,))
    extra = sorted(set(d) - set(_KNOWN))
    if extra:
        raise f.fail(extra[0], f"unknown field; known: {', '.join(_KNOWN)}")
    tens = {}
    for name in ("tl_g", "ts_g"):
        v = [f.check(x, f"{name}[{i}]", "float") for i, x in enumerate(f.get(d, name, "", "list"))]
        if len(v) != n_sections:
            raise f.fail(name, f"{len(v)} values for a map of {n_sections} sections (one per "
                               "section, distal first)")
        if min(v) < 0:
            raise f.fail(name, f"{min(v):g} g: a tendon tension must be >= 0 g")
        tens[name] = v
    theta = f.get(d, "theta_deg", "", "dict")
    unknown = sorted(set(theta) - set(unit_names))
    if unknown:
        raise f.fail(f"theta_deg.{unknown[0]}", f"unknown unit; the map's units: "
                                                f"{', '.join(unit_names)}")
    for u in unit_names:
        if u not in theta:
            raise f.fail(f"theta_deg.{u}", "missing (every joint's angle is needed)")
    th = [f.check(theta[u], f"theta_deg.{u}", "float") for u in unit_names]
    return SectionsState(tuple(tens["tl_g"]), tuple(tens["ts_g"]), tuple(th))


def save_state(state: SectionsState, unit_names: Sequence[str],
               path: str | os.PathLike[str]) -> None:
    """Write ``state`` as JSON, atomically."""
    atomic_write_json(path, state_to_dict(state, unit_names), allow_nan=False)


def load_state(path: str | os.PathLike[str], unit_names: Sequence[str], n_sections: int
               ) -> SectionsState:
    """Read a state written by :func:`save_state` (or by hand) for a map of ``n_sections``
    sections and joints ``unit_names``."""
    return state_from_dict(json_from_file(path, "state file"), unit_names, n_sections,
                           source=str(Path(path)))
