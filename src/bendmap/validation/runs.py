"""Ready-made robots, methods and the demo run of the validation (CLI and ``bendmap demo``).

- :func:`robot_for`: a robot by name (``twin``: :class:`bendmap.twin.robot.TwinRobot` with the
  shipped parameters, the twin's default scatter and noise scaled by ``noise_scale``, or none).
- :func:`method_for` (one) and :func:`methods_from_files` (several): ``paper`` (the statics
  map of the sweeps) or ``bendmap`` (the hysteresis map of the same sweeps, each branch on
  the interpolation its data justify, :func:`bendmap.hysteresis.selection.select_branch_models`).
- :func:`run_methods`: the protocol for sizes x approaches x methods on seeded twins.
- :func:`demo_validation` and :func:`demo_report`: the paper's protocol for 1, 2 and 3 units,
  both methods, bending and mixed approaches (the one validation loop of the demo, the report
  and ``bendmap plot validation``), as tables beside the published averages.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import replace
from functools import lru_cache
from typing import Any

from bendmap.errors import DataError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.methods import METHODS, BendmapMethod, Method, PaperMethod, check_method
from bendmap.robot import Robot
from bendmap.statics.io_hysteresis import HYSTERESIS_SCHEMA, hysteresis_map_from_dict
from bendmap.statics.map import StaticsMap
from bendmap.sweeps.io import read_sweeps
from bendmap.sweeps.table import Sweeps
from bendmap.validation.io import paper_comparison, render_markdown
from bendmap.validation.protocol import run_validation
from bendmap.validation.result import ValidationResult
from bendmap.validation.settings import ValidationSettings

__all__ = ["ROBOTS", "robot_for", "bench_robot_for", "closed_loop_method", "method_for",
           "methods_for_sweeps", "methods_from_files", "run_methods", "demo_validation", "demo_report"]

#: Robots ``--robot`` accepts.
ROBOTS: tuple[str, ...] = ("twin", "bench")


def bench_robot_for(config: str | os.PathLike[str], n_units: int, *, sim: bool = False) -> Any:
    """A :class:`bendmap.hardware.bench_robot.BenchRobot` for the bench of ``config``
    (``sim``: its simulated bench), opened; the caller closes it (T_s released)."""
    from bendmap.hardware.bench_robot import BenchRobot
    from bendmap.hardware.build import sim_bench_from_config
    from bendmap.hardware.config import load_config
    from bendmap.hardware.lab import lab_bench_from_config

    cfg = load_config(config, sim=sim)
    bench = sim_bench_from_config(cfg, n_units) if sim else lab_bench_from_config(cfg, n_units)
    robot = BenchRobot(bench, cfg.settings)
    robot.open()
    return robot


def robot_for(name: str, n_units: int, *, seed: int = 0, noise_free: bool = False,
              noise_scale: float = 1.0, config: str | os.PathLike[str] | None = None,
              sim: bool = False) -> Robot:
    """A robot by name: ``twin`` (a reassembled chain: seeded assembly and trial scatter and sensor
    noise, :data:`~bendmap.twin.noise.REASSEMBLED_NOISE`, or none) or ``bench``
    (the bench of ``config``, opened: :func:`bench_robot_for`; close it when done)."""
    if name not in ROBOTS:
        raise DataError(f"unknown robot {name!r}; valid: {', '.join(ROBOTS)}")
    if name == "bench":
        if config is None:
            raise DataError("--robot bench needs --config BENCH.toml (add --sim for the "
                            "simulated bench)")
        return bench_robot_for(config, n_units, sim=sim)  # type: ignore[no-any-return]
    if not (isinstance(seed, int) and 0 <= seed < 2**32):
        raise DataError(f"seed must be an integer in 0..{2**32 - 1}, got {seed!r}")
    from bendmap.twin.noise import NOISE_FREE, REASSEMBLED_NOISE
    from bendmap.twin.robot import TwinRobot

    noise = NOISE_FREE if noise_free else REASSEMBLED_NOISE.scaled(float(noise_scale))
    return TwinRobot(n_units, noise=noise, seed=seed)


def _bendmap_method(sweeps: Sweeps, statics: Any, recentre: bool = True,
                    halvings: int | None = None) -> BendmapMethod:
    from bendmap.hysteresis.points import BranchPoints
    from bendmap.hysteresis.recentre import recentre_gains_from_sweeps
    from bendmap.hysteresis.selection import select_branch_models

    points = BranchPoints(sweeps)  # each branch cut once for the surfaces and the selection
    surfaces = hysteresis_map_from_sweeps(sweeps, points=points)
    kw: dict[str, Any] = {} if halvings is None else {"halvings": halvings}
    gains = recentre_gains_from_sweeps(surfaces, sweeps, **kw) if recentre else None
    chosen = select_branch_models(surfaces, statics, sweeps, points=points)[0]
    return BendmapMethod(chosen, recentre=gains)


@lru_cache(maxsize=2)
def _reference_methods(recentre: bool) -> tuple[PaperMethod, BendmapMethod]:
    from bendmap.reference import reference_bendmap, reference_map

    hmap, gains = reference_bendmap()  # shipped, equal to a fresh fit (tests/test_reference.py)
    return PaperMethod(reference_map()), BendmapMethod(hmap, recentre=gains if recentre else None)


def methods_for_sweeps(sweeps: Sweeps | None = None, *, recentre: bool = True,
                       statics_map: StaticsMap | None = None,
                       recentre_halvings: int | None = None
                       ) -> tuple[PaperMethod, BendmapMethod]:
    """Both methods built from ``sweeps`` (default: the embedded reference sweeps, cached).

    ``recentre``: bendmap's commander re-centres on the offsets it measures, with gains
    estimated from the same sweeps (:func:`bendmap.hysteresis.recentre.recentre_gains_from_sweeps`).
    ``statics_map``: the map already built from ``sweeps`` (it is not built again).
    ``recentre_halvings``: the bisection halvings of the gains' residuals (default 48; the
    studies' fast fit, ``bendmap.studies.fit``, takes fewer).
    """
    if sweeps is None:
        return _reference_methods(bool(recentre))
    from bendmap.statics.map import map_from_sweeps

    statics = map_from_sweeps(sweeps) if statics_map is None else statics_map
    return PaperMethod(statics), _bendmap_method(sweeps, statics, recentre, recentre_halvings)


def methods_from_files(names: Sequence[str] | None = None, *,
                       map_path: str | os.PathLike[str] | None = None,
                       sweeps_path: str | os.PathLike[str] | None = None,
                       recentre: bool = True, control: Any = None) -> tuple[Method, ...]:
    """Methods built from a map file, a sweep file or the embedded reference, in ``names`` order.

    ``map_path`` may hold a statics map (``bendmap fit``; used by ``paper``, and by
    ``bendmap`` to choose the interpolation per branch) or a hysteresis map
    (:func:`bendmap.statics.io_hysteresis.save_hysteresis_map`; ``bendmap`` only). ``names=None``: every
    open-loop method the files support (both, or ``bendmap`` alone for a hysteresis map); a named method
    the map cannot serve raises :class:`~bendmap.errors.DataError`. ``closed-loop`` is built
    on bendmap's map (:func:`closed_loop_method`, ``control``: its ControlSettings).
    """
    open_loop = tuple(m for m in METHODS if m != "closed-loop")  # names=None: the open-loop ones
    wanted = tuple(check_method(n) for n in (open_loop if names is None else names))
    if "closed-loop" in wanted:
        base = [n for n in wanted if n != "closed-loop"]
        built = dict(zip(base, methods_from_files(base, map_path=map_path, sweeps_path=sweeps_path,
                                                   recentre=recentre) if base else (),
                         strict=True))
        if "bendmap" not in built:
            built["bendmap"] = methods_from_files(("bendmap",), map_path=map_path,
                                                  sweeps_path=sweeps_path, recentre=recentre)[0]
        return tuple(closed_loop_method(built["bendmap"], control) if n == "closed-loop"
                     else built[n] for n in wanted)
    sweeps = read_sweeps(sweeps_path) if sweeps_path is not None else None
    if map_path is None:
        paper, ours = methods_for_sweeps(sweeps, recentre=recentre)
        return tuple(paper if n == "paper" else ours for n in wanted)
    from bendmap.fileio import json_from_file
    from bendmap.statics.io import map_from_dict

    path = os.fspath(map_path)
    doc = json_from_file(path, "map")  # read once: its schema says which kind of map it is
    if isinstance(doc, dict) and doc.get("schema") == HYSTERESIS_SCHEMA:
        if names is not None and "paper" in wanted:
            raise DataError(f"{path}: a hysteresis map; the paper method needs a statics map "
                            "(bendmap fit SWEEPS.csv -o MAP.json)")
        return (BendmapMethod(hysteresis_map_from_dict(doc, source=path)),)
    statics = map_from_dict(doc, source=path)
    out: list[Method] = []
    for n in wanted:
        if n == "paper":
            out.append(PaperMethod(statics))
            continue
        if sweeps is None:
            from bendmap.reference import reference_sweeps

            sweeps = reference_sweeps()
        out.append(_bendmap_method(sweeps, statics, recentre))
    return tuple(out)


def closed_loop_method(bendmap: Method, control: Any = None) -> Method:
    """``closed-loop`` over bendmap's hysteresis map and re-centring gains
    (:class:`bendmap.control.method.ClosedLoopMethod`; ``control``: ControlSettings)."""
    from bendmap.control.method import ClosedLoopMethod
    from bendmap.control.settings import ControlSettings

    if not isinstance(bendmap, BendmapMethod):
        raise DataError(f"closed-loop needs bendmap's hysteresis map, got method "
                        f"{getattr(bendmap, 'name', bendmap)!r}")
    return ClosedLoopMethod(bendmap.hmap, control or ControlSettings(), bendmap.recentre)


def method_for(name: str, *, map_path: str | os.PathLike[str] | None = None,
               sweeps_path: str | os.PathLike[str] | None = None,
               recentre: bool = True, control: Any = None) -> Method:
    """The named method, from a map file, a sweep file or the embedded reference.

    See :func:`methods_from_files` for what ``map_path`` may hold.
    """
    return methods_from_files((name,), map_path=map_path, sweeps_path=sweeps_path,
                              recentre=recentre, control=control)[0]


def run_methods(methods: Sequence[Method], sizes: Sequence[int],
                approaches: Sequence[str] = ("bend",), *, seed: int = 0,
                noise_free: bool = False, noise_scale: float = 1.0,
                settings: ValidationSettings | None = None) -> list[ValidationResult]:
    """The paper's protocol on the twin for every size x approach x method, in that order.

    Every (size, approach) pair runs each method on a fresh twin with the same seed, so all
    methods meet the same trial scatter and sensor noise.
    """
    base = settings or ValidationSettings()
    meta = {"seed": seed, "noise_free": noise_free, "noise_scale": noise_scale}
    out = []
    for n in sizes:
        for approach in approaches:
            s = replace(base, approach=approach)
            for method in methods:
                robot = robot_for("twin", n, seed=seed, noise_free=noise_free,
                                  noise_scale=noise_scale)
                out.append(run_validation(robot, method, s, robot_name="twin", meta=dict(meta)))
    return out


def demo_validation(*, seed: int = 0, sizes: Sequence[int] = (1, 2, 3),
                    approaches: Sequence[str] = ("bend", "mixed"),
                    methods: Sequence[str] = ("paper", "bendmap"), noise_free: bool = False,
                    noise_scale: float = 1.0, recentre: bool = True,
                    settings: ValidationSettings | None = None, sweeps: Sweeps | None = None,
                    statics_map: StaticsMap | None = None) -> list[ValidationResult]:
    """The paper's protocol on the twin for every size, approach and method (:func:`run_methods`).

    ``bendmap demo``, ``bendmap report`` (through :func:`bendmap.pipeline.report_inputs`) and
    ``bendmap plot validation`` run it. The methods are built once, from ``sweeps`` (default:
    the embedded reference; ``statics_map``: the map already built from them,
    :func:`methods_for_sweeps`).
    """
    wanted = [check_method(name) for name in methods]
    paper, ours = methods_for_sweeps(sweeps, recentre=recentre, statics_map=statics_map)
    built: dict[str, Method] = {"paper": paper, "bendmap": ours}
    if "closed-loop" in wanted:
        built["closed-loop"] = closed_loop_method(ours)
    return run_methods([built[name] for name in wanted], sizes, approaches, seed=seed,
                       noise_free=noise_free, noise_scale=noise_scale, settings=settings)


def demo_report(results: Iterable[ValidationResult], *, tables: bool = True) -> str:
    """Markdown: the comparison with the published averages, then each run's table."""
    results = list(results)
    parts = ["## Validation (Section 3.1 protocol) beside the published averages", "",
             paper_comparison(results)]
    if tables:
        parts += [render_markdown(r) for r in results]
    return "\n".join(parts)
