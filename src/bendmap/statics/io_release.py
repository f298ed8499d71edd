"""The releasing branches of a multi-section map as JSON lists: one entry per joint, distal
first (:class:`~bendmap.statics.section_release.ReleaseBranch`), the ``release_joints`` of a
sections map of schema version 2 (:mod:`bendmap.statics.io_sections`, which reads and writes
the file; a :class:`~bendmap.statics.section_release.SectionsRelease` is the map and its
branches together).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from bendmap.errors import DataError

if TYPE_CHECKING:  # imported where used (the composed map imports scipy.optimize)
    from bendmap.statics.section_release import ReleaseBranch

__all__ = ["joints_to_list", "joints_from_list"]

_FIELDS = ("levels_g", "rest_deg", "slope_deg_per_g", "max_deg")


def joints_to_list(branches: tuple[ReleaseBranch, ...]) -> list[dict[str, list[float]]]:
    """Every joint's branch as four lists, distal first (the ``release_joints`` of a sections
    map, version 2)."""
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
