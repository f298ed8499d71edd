"""The multi-section map (``bendmap.sections_map``: each section's statics map, the arms and
``mu``) as versioned JSON, and :func:`load_any_map`, which reads either map by its schema.

Each section's map is held in the statics-map form of :mod:`bendmap.statics.io`; loading checks
every field and rejects unknown schema versions; errors name the file and the field.
Version 2 adds ``release_joints``: the releasing branch of every joint, distal first (the form
of :mod:`bendmap.statics.io_release`), or null; the commander
(:func:`~bendmap.statics.section_commander.command_from_state`) needs them. Version 1 files
(no such field) are still read.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, json_from_file
from bendmap.statics.io import check_schema, map_from_dict, map_to_dict
from bendmap.statics.io_release import joints_from_list, joints_to_list
from bendmap.statics.map import StaticsMap

if TYPE_CHECKING:  # imported where used: it imports scipy.optimize (~0.5 s)
    from bendmap.statics.section_release import SectionsRelease
    from bendmap.statics.sections import SectionsMap

__all__ = ["SECTIONS_SCHEMA", "SECTIONS_SCHEMA_VERSION", "sections_map_to_dict",
           "sections_map_from_dict", "sections_release_from_dict", "save_sections_map",
           "load_sections_map", "load_sections_release", "load_any_map"]

#: Schema of a multi-section map (:class:`~bendmap.statics.sections.SectionsMap`).
SECTIONS_SCHEMA = "bendmap.sections_map"
#: The version written; every version in :data:`_READ_VERSIONS` is read.
SECTIONS_SCHEMA_VERSION = 2
_READ_VERSIONS = (1, 2)
_KNOWN_V1 = ("schema", "schema_version", "n_sections", "arm_mm", "mu", "fit_rms_deg",
             "section_maps")
_KNOWN_V2 = (*_KNOWN_V1, "release_joints", "calibration_wrap")


def sections_map_to_dict(smap: SectionsMap, release: SectionsRelease | None = None
                         ) -> dict[str, Any]:
    """The JSON-ready content of a multi-section map (version 2): every section's map in the
    statics-map form, the arms [mm], ``mu``, the fit's RMS residual (null when not fitted),
    the releasing branches of ``release`` (its map must be ``smap``; null without) and
    ``calibration_wrap`` where it is on (a file without it reads as false)."""
    if release is not None and release.smap is not smap:
        raise DataError("sections_map_to_dict: the releasing branches belong to another map")
    rms = smap.fit_rms_deg
    doc = {"schema": SECTIONS_SCHEMA, "schema_version": SECTIONS_SCHEMA_VERSION,
           "n_sections": smap.n_sections, "arm_mm": list(smap.arm_mm), "mu": smap.mu,
           "fit_rms_deg": rms if math.isfinite(rms) else None,
           "section_maps": [map_to_dict(m) for m in smap.section_maps],
           "release_joints": None if release is None else joints_to_list(release.branches)}
    if smap.calibration_wrap:  # written only when on: a map without it reads in older bendmaps
        doc["calibration_wrap"] = True
    return doc


def sections_map_from_dict(d: Any, *, source: str = "<memory>") -> SectionsMap:
    """Rebuild a multi-section map (version 1 or 2; the releasing branches of version 2 are
    checked but not kept: :func:`sections_release_from_dict`); DataError names the source and
    the field."""
    return _read(d, source)[0]


def sections_release_from_dict(d: Any, *, source: str = "<memory>") -> SectionsRelease | None:
    """The map with its releasing branches, or None where the document holds none (version 1,
    or ``release_joints`` null)."""
    return _read(d, source)[1]


def _read(d: Any, source: str) -> tuple[SectionsMap, SectionsRelease | None]:
    f = check_schema(d, source, SECTIONS_SCHEMA, "a sections map", versions=_READ_VERSIONS)
    version = f.get(d, "schema_version", "", "int")
    known = _KNOWN_V2 if version >= 2 else _KNOWN_V1
    extra = sorted(set(d) - set(known))
    if extra:
        raise f.fail(extra[0], f"unknown field; known: {', '.join(known)}")
    n = f.get(d, "n_sections", "", "int")
    arms = tuple(f.check(v, f"arm_mm[{i}]", "float")
                 for i, v in enumerate(f.get(d, "arm_mm", "", "list")))
    maps = tuple(map_from_dict(m, source=f"{source}: section_maps[{i}]")
                 for i, m in enumerate(f.get(d, "section_maps", "", "list")))
    for name, got in (("arm_mm", len(arms)), ("section_maps", len(maps))):
        if got != n:
            raise f.fail(name, f"{got} entries for n_sections = {n}")
    if "fit_rms_deg" not in d:
        raise f.fail("fit_rms_deg", "missing")
    rms = f.check(d["fit_rms_deg"], "fit_rms_deg", "float?")
    from bendmap.statics.section_release import SectionsRelease
    from bendmap.statics.sections import SectionsMap

    if version >= 2 and "release_joints" not in d:
        raise f.fail("release_joints", "missing (null where the map has no releasing branches)")
    joints = d.get("release_joints")
    branches = None if joints is None else joints_from_list(
        f, f.check(joints, "release_joints", "list"), "release_joints")
    # absent (files written before it): off, the map's old behaviour
    wrap = f.check(d["calibration_wrap"], "calibration_wrap", "bool") if "calibration_wrap" in d \
        else False
    try:
        smap = SectionsMap(maps, arms, f.get(d, "mu", "", "float"),
                           float("nan") if rms is None else rms, wrap)
    except DataError as exc:
        raise DataError(f"{source}: {exc}") from None
    try:
        return smap, None if branches is None else SectionsRelease(smap, branches)
    except DataError as exc:
        raise f.fail("release_joints", str(exc)) from None


def save_sections_map(smap: SectionsMap, path: str | os.PathLike[str],
                      release: SectionsRelease | None = None) -> None:
    """Write a multi-section map (with the releasing branches of ``release``) as JSON,
    atomically."""
    atomic_write_json(path, sections_map_to_dict(smap, release), allow_nan=False)


def load_sections_release(path: str | os.PathLike[str]) -> SectionsRelease:
    """The map of ``path`` with the releasing branches it holds (DataError where it holds
    none: a version-1 file, or one written without them)."""
    rel = sections_release_from_dict(json_from_file(path, "map file"), source=str(Path(path)))
    if rel is None:
        raise DataError(f"{Path(path)}: field 'release_joints': the map holds no releasing "
                        "branches (schema version 1, or saved without them); refit it with "
                        "bendmap fit SWEEPS.csv -o MAP.json")
    return rel


def load_sections_map(path: str | os.PathLike[str]) -> SectionsMap:
    """Read a map written by :func:`save_sections_map` (DataError names file and field)."""
    return sections_map_from_dict(json_from_file(path, "map file"), source=str(Path(path)))


def load_any_map(path: str | os.PathLike[str]) -> StaticsMap | SectionsMap:
    """A statics map or a multi-section map, by the file's ``schema`` field."""
    d = json_from_file(path, "map file")
    if isinstance(d, dict) and d.get("schema") == SECTIONS_SCHEMA:
        return sections_map_from_dict(d, source=str(Path(path)))
    return map_from_dict(d, source=str(Path(path)))
