"""Multi-section planners by name, the composed map a plan uses, and one planning run.

A planner is ``planner(path, smap, desc, *, step_mm) -> SectionsPlan``. Without a map file the
map is fitted from twin sweeps of the robot and cached on disk, keyed by the robot description,
the bendmap version and everything the twin-fitted map is made from: the shipped twin
parameters, the propagation and sweep noise defaults, the sweep seed and the fit settings
(:func:`cached_sections_map`); the history-aware planner also needs the
releasing branches of the same sweeps (:func:`cached_sections_release`), kept in the same file.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
from collections.abc import Callable
from functools import partial
from pathlib import Path

from bendmap.errors import DataError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.sections_algorithm1 import sections_algorithm1
from bendmap.planning.sections_bound import sections_free_joint_bound
from bendmap.planning.sections_checks import kink_warnings, kinks_from_path
from bendmap.planning.sections_ftl import sections_ftl_planner
from bendmap.planning.sections_history import sections_history_planner
from bendmap.planning.sections_planners import sections_straight, sections_warm_planner
from bendmap.planning.sections_result import SectionsPlan
from bendmap.planning.sections_verify import verify_sections_plan
from bendmap.robot import RobotDescription
from bendmap.statics.section_release import SectionsRelease
from bendmap.statics.sections import SectionsMap

__all__ = ["SECTIONS_PLANNERS", "SMOOTH_MAX_DT_G", "get_sections_planner",
           "cached_sections_map", "cached_sections_release", "plan_sections",
           "needs_release", "PLANNING_CALIBRATION_WRAP", "with_calibration_wrap",
           "default_cache_folder"]

#: Largest tension change per step of the ``sections-warm-smooth`` planner [gf].
SMOOTH_MAX_DT_G = 400.0
#: Whether a planning map fitted from twin sweeps (no MAP.json) takes every joint's pair at its
#: section's calibration wrap (:mod:`bendmap.statics.section_wrap`): on, since it lowered
#: ``sections-history``'s reached rss on all four benchmark paths (``docs/planning.md``).
PLANNING_CALIBRATION_WRAP = True

SECTIONS_PLANNERS: dict[str, tuple[str, Callable[..., SectionsPlan]]] = {
    "sections-algorithm1": ("the paper's Algorithm 1 generalised: 17 x 17 grid over the origin "
                            "section's driving angle and T_l, the others held", sections_algorithm1),
    "sections-warm": ("every active section's (T_l, T_s) together, warm-started bounded least "
                      "squares per step, tensions <= 6 kg", sections_warm_planner),
    "sections-warm-smooth": (f"sections-warm with |dT| <= {SMOOTH_MAX_DT_G:g} g per step",
                             partial(sections_warm_planner, max_dt_g=SMOOTH_MAX_DT_G,
                                     name="sections-warm-smooth")),
    "sections-ftl": ("every active section's (T_l, T_s), every step solved at once: batched "
                     "multi-start Levenberg-Marquardt, then follow-the-leader exchange between "
                     "neighbouring steps, tensions <= 6 kg", sections_ftl_planner),
    "sections-ftl-smooth": (f"sections-ftl with |dT| <= {SMOOTH_MAX_DT_G:g} g per step",
                            partial(sections_ftl_planner, max_dt_g=SMOOTH_MAX_DT_G,
                                    name="sections-ftl-smooth")),
    "sections-history": ("sections-ftl, then every step re-planned on the history-aware "
                         "forward (bending and releasing branches, the ramp from the step "
                         "before), executed relaxing before each advance (relax-insert); "
                         "needs the releasing branches (a schema-2 MAP.json, or none)",
                         sections_history_planner),
    "straight": ("every section relaxed (T_s = T_l): the trivial schedule", sections_straight),
}


def get_sections_planner(name: str) -> Callable[..., SectionsPlan]:
    """The multi-section planner ``name``; DataError listing the valid names otherwise."""
    try:
        return SECTIONS_PLANNERS[name][1]
    except KeyError:
        raise DataError(f"unknown planner {name!r} for a multi-section robot; valid: "
                        f"{', '.join(SECTIONS_PLANNERS)}") from None


#: Planners that take a :class:`SectionsRelease` (a map with releasing branches).
_RELEASE_PLANNERS = ("sections-history",)


def needs_release(name: str) -> bool:
    """Whether planner ``name`` needs the releasing branches (:func:`cached_sections_release`)."""
    return name in _RELEASE_PLANNERS


def with_calibration_wrap(smap: object, on: bool) -> object:
    """``smap`` (a :class:`SectionsMap` or a :class:`SectionsRelease`) with its map's
    ``calibration_wrap`` set to ``on`` (the same object when it already is). The setting is
    not part of the fit, so a cached map serves both."""
    if isinstance(smap, SectionsRelease):
        if smap.smap.calibration_wrap == on:
            return smap
        return SectionsRelease(dataclasses.replace(smap.smap, calibration_wrap=on), smap.branches,
                               smap.onset_shift)
    if not isinstance(smap, SectionsMap):
        raise DataError(f"with_calibration_wrap takes a sections map, got {type(smap).__name__}")
    return smap if smap.calibration_wrap == on else dataclasses.replace(smap, calibration_wrap=on)


def _fit_from_twin(desc: RobotDescription, smap: SectionsMap | None = None) -> SectionsRelease:
    """The composed map (unless given) and its releasing branches from one set of sweeps."""
    from bendmap.statics.section_release import sections_release_from_sweeps
    from bendmap.statics.sections import sections_map_from_sweeps
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    sweeps = section_sweeps_from_twin(desc)
    if smap is None:
        smap = sections_map_from_sweeps(sweeps, desc.hole_radius_mm)
    return sections_release_from_sweeps(sweeps, smap)


def _fit_inputs() -> str:
    """What, besides the robot, the twin-fitted map depends on: the shipped twin parameters
    (``bendmap/data/twin_params.json``), the tendon propagation and the sweeps' noise defaults,
    the sweeps' seed and the default fit and onset settings. A re-calibrated twin gives a new
    key, so a cache filled by the old twin is never served."""
    import json

    from bendmap.statics.fit_settings import FitSettings
    from bendmap.sweeps.onset import OnsetSettings
    from bendmap.twin.generate import REFERENCE_SEED
    from bendmap.twin.noise import DEFAULT_NOISE
    from bendmap.twin.params import dict_from_params, shipped_twin_params
    from bendmap.twin.propagation import PropagationParams

    twin = json.dumps(dict_from_params(shipped_twin_params()), sort_keys=True)
    return "|".join((twin, repr(PropagationParams()), repr(DEFAULT_NOISE), str(REFERENCE_SEED),
                     repr(FitSettings()), repr(OnsetSettings())))


def default_cache_folder() -> Path:
    """The folder of the planners' cached maps: ``$BENDMAP_CACHE/bendmap``, else
    ``$XDG_CACHE_HOME/bendmap``, else ``~/.cache/bendmap``."""
    root = os.environ.get("BENDMAP_CACHE") or os.environ.get("XDG_CACHE_HOME")
    return Path(root) / "bendmap" if root else Path.home() / ".cache" / "bendmap"


def _cache_key(desc: RobotDescription) -> str:
    from bendmap import __version__

    text = f"{__version__}|{desc!r}|{_fit_inputs()}"
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _cache_path(desc: RobotDescription, folder: str | os.PathLike[str]) -> Path:
    return Path(folder) / f"sections-map-{_cache_key(desc)}.json"


def cached_sections_map(desc: RobotDescription, folder: str | os.PathLike[str]) -> SectionsMap:
    """The composed map fitted from twin sweeps of ``desc``, cached in ``folder`` as a
    sections-map JSON file (never a pickle) keyed by the description, the bendmap version and the
    twin's inputs (:func:`_fit_inputs`: a re-calibrated twin refits); a
    second call with the same robot reads the file instead of refitting. A first call writes the file of
    :func:`cached_sections_release` (the map with its releasing branches)."""
    from bendmap.statics.io_sections import load_sections_map

    path = _cache_path(desc, folder)
    if path.is_file():
        return load_sections_map(path)
    return cached_sections_release(desc, folder).smap


def cached_sections_release(desc: RobotDescription, folder: str | os.PathLike[str]
                            ) -> SectionsRelease:
    """The map of :func:`cached_sections_map` with the releasing branches of the same sweeps,
    both in the one cached file (sections-map schema 2, ``release_joints``). A cached map
    without branches (written by an older bendmap) is read and only its branches are fitted."""
    from bendmap.fileio import folder_for_output, json_from_file
    from bendmap.statics.io_sections import (
        save_sections_map,
        sections_map_from_dict,
        sections_release_from_dict,
    )

    path = _cache_path(desc, folder)
    smap = None
    if path.is_file():
        d = json_from_file(path, "map cache file")
        rel = sections_release_from_dict(d, source=str(path))
        if rel is not None:
            return rel
        smap = sections_map_from_dict(d, source=str(path))
    rel = _fit_from_twin(desc, smap)
    folder_for_output(path.parent, "map cache folder")
    save_sections_map(rel.smap, path, rel)
    return rel


def plan_sections(name: str, path: ReferencePath, smap: object, desc: RobotDescription, *,
                  step_mm: float | None = None, verify: bool = True,
                  approach: str | None = None) -> SectionsPlan:
    """Plan with ``name``, add the free-joint bound, a warning for every stretch of the path the
    robot cannot follow (:func:`kinks_from_path`) and (optionally) the twin's reached scores
    with ``approach`` (:func:`verify_sections_plan`; default: the one the planner planned for,
    ``plan.info["approach"]``, else ``auto``)."""
    plan = get_sections_planner(name)(path, smap, desc, step_mm=step_mm)
    plan = plan.with_bound(list(sections_free_joint_bound(path, desc, step_mm=step_mm)))
    warnings = kink_warnings(kinks_from_path(path, desc, step_mm=step_mm), plan)
    plan = dataclasses.replace(plan, warnings=plan.warnings + warnings)
    if not verify:
        return plan
    approach = approach or str(plan.info.get("approach", "auto"))
    return verify_sections_plan(plan, path, desc, step_mm=step_mm, approach=approach)
