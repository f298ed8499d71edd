"""The releasing branches of a multi-section map (``bendmap.sections_release``) as versioned
JSON: one entry per joint, distal first (:class:`~bendmap.statics.section_release.ReleaseBranch`).

The composed map itself is a separate file (:mod:`bendmap.statics.io_sections`); a
:class:`~bendmap.statics.section_release.SectionsRelease` is the two together. A sections map
of schema version 2 may also hold the same joints itself (``release_joints``).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_text, json_from_file
from bendmap.statics.io import SCHEMA_VERSION, check_schema

if TYPE_CHECKING:  # imported where used (the composed map imports scipy.optimize)
    from bendmap.statics.section_release import ReleaseBranch, SectionsRelease
    from bendmap.statics.sections import SectionsMap

__all__ = ["RELEASE_SCHEMA", "branches_to_dict", "branches_from_dict", "save_release",
           "load_release", "joints_to_list", "joints_from_list"]

#: Schema of the releasing branches of a multi-section map, version 1.
RELEASE_SCHEMA = "bendmap.sections_release"
_FIELDS = ("levels_g", "rest_deg", "slope_deg_per_g", "max_deg")


def joints_to_list(branches: tuple[ReleaseBranch, ...]) -> list[dict[str, list[float]]]:
    """Every joint's branch as four lists, distal first (the ``joints`` of this file and the
    ``release_joints`` of a sections map, version 2)."""
    return [{k: getattr(b, k).tolist() for k in _FIELDS} for b in branches]


def joints_from_list(f: Any, joints: list[Any], name: str = "joints"
                     ) -> tuple[ReleaseBranch, ...]:
    """:func:`joints_to_list` read back with the field reader ``f`` of
    :func:`~bendmap.statics.io.check_schema` (DataError names the field ``name[i]``)."""
    from bendmap.statics.section_release import ReleaseBranch

    out = []
    for i, j in enumerate(joints):
        where = f"{name}[{i}]"
        extra = sorted(set(f.check(j, where, "dict")) - set(_FIELDS))
        if extra:
            raise f.fail(f"{where}.{extra[0]}", f"unknown field; known: {', '.join(_FIELDS)}")
        vals = [[f.check(v, f"{where}.{k}[{n}]", "float")
                 for n, v in enumerate(f.get(j, k, where, "list"))] for k in _FIELDS]
        try:
            out.append(ReleaseBranch(*(np.array(v, float) for v in vals)))
        except DataError as exc:
            raise f.fail(where, str(exc)) from None
    return tuple(out)


def branches_to_dict(branches: tuple[ReleaseBranch, ...]) -> dict[str, Any]:
    """The JSON-ready content: every joint's branch as four lists, distal first."""
    return {"schema": RELEASE_SCHEMA, "schema_version": SCHEMA_VERSION,
            "joints": joints_to_list(branches)}


def branches_from_dict(d: Any, *, source: str = "<memory>") -> tuple[ReleaseBranch, ...]:
    """Rebuild the branches; DataError names the source and the field."""
    f = check_schema(d, source, RELEASE_SCHEMA, "a sections-release file")
    extra = sorted(set(d) - {"schema", "schema_version", "joints"})
    if extra:
        raise f.fail(extra[0], "unknown field; known: schema, schema_version, joints")
    return joints_from_list(f, f.get(d, "joints", "", "list"))


def save_release(rel: SectionsRelease, path: str | os.PathLike[str]) -> None:
    """Write the releasing branches of ``rel`` as JSON, atomically."""
    atomic_write_text(path, json.dumps(branches_to_dict(rel.branches), indent=1,
                                       allow_nan=False) + "\n")


def load_release(path: str | os.PathLike[str], smap: SectionsMap) -> SectionsRelease:
    """The map ``smap`` with the releasing branches read from ``path``."""
    from bendmap.statics.section_release import SectionsRelease

    branches = branches_from_dict(json_from_file(path, "release file"), source=str(Path(path)))
    try:
        return SectionsRelease(smap, branches)
    except DataError as exc:
        raise DataError(f"{Path(path)}: {exc}") from None
