"""One virtual robot of a Monte-Carlo study, stage by stage.

:func:`robot_row` draws robot ``index`` of a study from the as-built scatter model
(:mod:`bendmap.studies.scatter`), then runs on it what a lab runs on a new robot:

1. ``sweeps``: the paper's calibration sweeps of the 1 .. N-unit assemblies
   (:func:`bendmap.twin.generate.sweeps_from_twin`, the twin's trial scatter and sensor noise);
2. ``fit``: the statics map (:func:`bendmap.statics.map.map_from_sweeps`) and, for the bendmap
   method, the hysteresis map of the same sweeps (:func:`bendmap.validation.runs.methods_for_sweeps`);
3. ``validation``: the protocol of Section 3.1 on the N-unit robot for every method and approach
   of the :class:`~bendmap.studies.protocol.StudyProtocol`;
4. ``plan``: the R = 40 mm arc planned on the map and verified on the robot ("as reached").

Every random draw comes from the robot's own seed sequence, so a row depends only on the study
seed and the index, never on which worker ran it or when. A stage that fails (a map that
cannot be fitted, a plan with no feasible cell) leaves its values NaN and says why in
``status``; the robot is not dropped.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bendmap.errors import BendmapError, DataError
from bendmap.studies.protocol import PAPER_PROTOCOL, StudyProtocol
from bendmap.studies.scatter import DEFAULT_AS_BUILT, AsBuiltScatter, params_from_scatter, robot_seeds
from bendmap.twin.params import TwinParams

__all__ = ["RobotRow", "MonteCarloConfig", "robot_row", "montecarlo_columns", "HEADLINE",
           "calibrate", "methods_from_sweeps", "validation_errors", "validation_jobs",
           "robot_rows", "plan_error_mm", "STAGES"]

#: Stages of one robot, in order; ``time_<stage>_s`` columns time them.
STAGES: tuple[str, ...] = ("sweeps", "fit", "validation", "plan")


@dataclass(frozen=True)
class MonteCarloConfig:
    """A Monte-Carlo study: robot size, number of robots, seed, scatter and protocol."""

    n_units: int = 3
    robots: int = 100
    seed: int = 0
    scatter: AsBuiltScatter = DEFAULT_AS_BUILT
    protocol: StudyProtocol = PAPER_PROTOCOL
    base: TwinParams | None = None
    fit: str = "fast"

    def __post_init__(self) -> None:
        from bendmap.naming import check_n_units
        from bendmap.studies.fit import fit_settings

        check_n_units(self.n_units)
        fit_settings(self.fit)  # validates the fit
        if isinstance(self.robots, bool) or not isinstance(self.robots, int) or self.robots < 1:
            raise DataError(f"a study needs at least one robot, got --robots {self.robots!r}")
        robot_seeds(self.seed, 0)  # validates the seed

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description (the resume check compares it): with every setting of the
        fit, so a folder begun under another fit (e.g. before the fast fit's solver changed) is
        refused instead of mixing rows of two fits."""
        from dataclasses import asdict

        from bendmap.studies.fit import RECENTRE_HALVINGS, fit_settings

        fit = {**asdict(fit_settings(self.fit)), "recentre_halvings": RECENTRE_HALVINGS[self.fit]}
        return {"n_units": self.n_units, "robots": self.robots, "seed": self.seed,
                "scatter": dict(self.scatter.__dict__), "protocol": self.protocol.to_dict(),
                "base": None if self.base is None else "custom", "fit": self.fit,
                "fit_settings": fit}


@dataclass(frozen=True)
class RobotRow:
    """The results of one robot: ``values`` by column name (NaN where a stage failed) and
    the warnings its computation logged (:mod:`bendmap.studies.capture`; their number is
    the ``warnings`` column; not kept in ``rows.csv``)."""

    index: int
    status: str
    values: Mapping[str, float] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()


def calibrate(params: TwinParams, n_units: int, protocol: StudyProtocol, seed: int) -> Any:
    """The calibration sweeps of the 1 .. ``n_units`` assemblies (a ``Sweeps`` table)."""
    from bendmap.twin.generate import sweeps_from_twin

    return sweeps_from_twin(params, sizes=tuple(range(1, n_units + 1)),
                            tl_levels_g=protocol.tl_levels_g, seed=seed,
                            step_g=protocol.sweep_step_g, record_every_g=protocol.record_every_g)


def methods_from_sweeps(sweeps: Any, protocol: StudyProtocol, fit: str = "exact"
                        ) -> tuple[Any, dict[str, Any]]:
    """The statics map of ``sweeps`` (study fit ``fit``, :mod:`bendmap.studies.fit`) and the
    methods of ``protocol`` built on it."""
    from bendmap.statics.map import map_from_sweeps
    from bendmap.studies.fit import RECENTRE_HALVINGS, fit_settings
    from bendmap.validation.runs import methods_for_sweeps

    statics = map_from_sweeps(sweeps, fit_settings(fit))
    if "bendmap" not in protocol.methods:
        from bendmap.hysteresis.methods import PaperMethod

        return statics, {"paper": PaperMethod(statics)}
    paper, ours = methods_for_sweeps(sweeps, statics_map=statics,
                                     recentre_halvings=RECENTRE_HALVINGS[fit])
    return statics, {"paper": paper, "bendmap": ours}


def validation_errors(params: TwinParams, n_units: int, methods: Mapping[str, Any],
                      protocol: StudyProtocol, seed: int) -> dict[str, float]:
    """Mean % error of every method x approach, ``validation_<method>_<approach>_pct``; every
    run starts a fresh twin with the same seed (all methods meet the same scatter).

    The runs go in lock step (:func:`bendmap.twin.lockstep.run_in_lockstep`): their twins'
    moves are stepped together, with the same results as one run after the other."""
    from bendmap.twin.lockstep import run_in_lockstep

    jobs = validation_jobs(params, n_units, methods, protocol, seed)
    return _errors_of(protocol, run_in_lockstep(list(jobs.values())))


def validation_jobs(params: TwinParams, n_units: int, methods: Mapping[str, Any],
                    protocol: StudyProtocol, seed: int) -> dict[str, Callable[[Any], float]]:
    """The validation runs of one robot as :func:`~bendmap.twin.lockstep.run_in_lockstep`
    jobs, by column (``validation_<method>_<approach>_pct``): each its mean % error."""
    from bendmap.twin.lockstep import Lockstep, LockstepRobot
    from bendmap.twin.noise import DEFAULT_NOISE
    from bendmap.validation.protocol import run_validation

    def job(method: Any, approach: str) -> Callable[[Lockstep], float]:
        def run(lockstep: Lockstep) -> float:
            robot = LockstepRobot(lockstep, n_units, params, noise=DEFAULT_NOISE, seed=seed)
            res = run_validation(robot, method, protocol.validation(approach))
            return float(res.summary()["mean_pct_error"])
        return run

    return {f"validation_{m}_{a}_pct": job(methods[m], a)
            for m in protocol.methods for a in protocol.approaches}


def _errors_of(protocol: StudyProtocol, outcomes: Sequence[Any]) -> dict[str, float]:
    """The columns of one robot's validation outcomes (raises the first run's error)."""
    cols = [f"validation_{m}_{a}_pct" for m in protocol.methods for a in protocol.approaches]
    return {c: float(o.get()) for c, o in zip(cols, outcomes, strict=True)}


def plan_error_mm(params: TwinParams, statics: Any, n_units: int, planner: str, seed: int,
                  unit: Any = None) -> dict[str, float]:
    """The R = 40 mm arc planned on ``statics`` and verified on seeded twins: the planned and
    reached mean and max root-sum-square distance [mm] (``bendmap.planning.result``)."""
    from bendmap.planning.paths import arc_path
    from bendmap.planning.registry import get_planner
    from bendmap.planning.standard import ARC_ANGLE_DEG, ARC_RADIUS_MM
    from bendmap.planning.verify import verify_plan
    from bendmap.twin.noise import DEFAULT_NOISE
    from bendmap.twin.robot import TwinRobot

    def robot_for(k: int) -> TwinRobot:
        return TwinRobot(k, params, noise=DEFAULT_NOISE, seed=(seed + k) % 2**32)

    path = arc_path(ARC_RADIUS_MM, ARC_ANGLE_DEG)
    kw = {} if unit is None else {"unit": unit}
    plan = get_planner(planner)(path, statics, n_units=n_units, **kw)
    plan = verify_plan(plan, path, robot_for, **kw)
    s = plan.summary()
    return {"plan_rss_mean_mm": s["rss_mean_mm"],
            "plan_reached_mean_rss_mm": s.get("reached_rss_mean_mm", math.nan),
            "plan_reached_max_rss_mm": s.get("reached_rss_max_mm", math.nan)}


def _timed(values: dict[str, float], stage: str, compute: Callable[..., Any], *args: Any
           ) -> Any:
    t0 = time.perf_counter()
    try:
        return compute(*args)
    finally:
        values[f"time_{stage}_s"] = time.perf_counter() - t0


def _headline(values: dict[str, float], protocol: StudyProtocol) -> None:
    """``validation_mean_pct_error``: bendmap's mixed-approach error when run, else the first."""
    keys = [k for k in values if k.startswith("validation_") and k.endswith("_pct")]
    pick = "validation_bendmap_mixed_pct"
    values["validation_mean_pct_error"] = values[pick] if pick in values else \
        (values[keys[0]] if keys else math.nan)


#: Columns of the JSON summary's headline (percentiles).
HEADLINE: tuple[str, ...] = ("validation_mean_pct_error", "plan_reached_mean_rss_mm")


def montecarlo_columns(protocol: StudyProtocol) -> list[str]:
    """Every value column of a robot row under ``protocol``, in CSV order."""
    val = [f"validation_{m}_{a}_pct" for m in protocol.methods for a in protocol.approaches]
    return ["friction_scale_mean", "rod_scale_mean", "clearance_deg", *HEADLINE, *val,
            "plan_rss_mean_mm", "plan_reached_max_rss_mm", "warnings",
            *(f"time_{s}_s" for s in STAGES)]


def robot_row(index: int, config: MonteCarloConfig) -> RobotRow:
    """Draw robot ``index`` of the study and run every stage (module docstring) on it."""
    return robot_rows([index], config)[0]


@dataclass
class _Fitted:
    """A robot of :func:`robot_rows` between its fit and its validation."""

    index: int
    params: TwinParams
    seeds: tuple[int, int, int]
    values: dict[str, float]
    statics: Any = None
    methods: Any = None


def _failed(robot: _Fitted, stage: str, exc: BendmapError) -> RobotRow:
    return RobotRow(robot.index, f"{stage}: {exc}".replace("\n", " "), robot.values)


def _fitted(index: int, config: MonteCarloConfig) -> _Fitted | RobotRow:
    """Robot ``index`` drawn, swept and fitted (or its row if a stage failed)."""
    from bendmap.twin.params import shipped_twin_params

    s_params, s_sweeps, s_val, s_plan = (int(v) for v in
                                         robot_seeds(config.seed, index).generate_state(4))
    base = config.base or shipped_twin_params()
    params = params_from_scatter(base, config.scatter, np.random.default_rng(s_params))
    robot = _Fitted(index, params, (s_sweeps, s_val, s_plan), {
        "friction_scale_mean": float(np.mean(params.friction_scale)),
        "rod_scale_mean": float(np.mean(params.rod_scale)),
        "clearance_deg": params.clearance_deg})
    stage = "sweeps"
    try:
        sweeps = _timed(robot.values, stage, calibrate, params, config.n_units,
                        config.protocol, s_sweeps)
        stage = "fit"
        robot.statics, robot.methods = _timed(robot.values, stage, methods_from_sweeps,
                                              sweeps, config.protocol, config.fit)
    except BendmapError as exc:
        return _failed(robot, stage, exc)
    return robot


def robot_rows(indices: Sequence[int], config: MonteCarloConfig) -> list[RobotRow]:
    """The rows of robots ``indices``, each the same as if run alone (one Dask task).

    Every robot is swept and fitted on its own; then the validation runs of all of them go in
    lock step (:func:`bendmap.twin.lockstep.run_in_lockstep`: the twins' moves of every run
    of every robot stepped together); then each plan. ``time_validation_s`` is the lock-step
    time shared out evenly over the robots. The warnings logged while a robot is swept,
    fitted and planned go into its row (``warnings``), not to the terminal."""
    from bendmap.studies.capture import collected
    from bendmap.twin.lockstep import run_in_lockstep

    n, proto = config.n_units, config.protocol
    done: dict[int, RobotRow] = {}
    live: list[_Fitted] = []
    said: dict[int, list[str]] = {}
    for index in indices:
        with collected() as said[index]:
            got = _fitted(index, config)
        if isinstance(got, RobotRow):
            done[index] = got
        else:
            live.append(got)
    jobs = [list(validation_jobs(r.params, n, r.methods, proto, r.seeds[1]).values())
            for r in live]
    t0 = time.perf_counter()
    outcomes = run_in_lockstep([j for per_robot in jobs for j in per_robot])
    share = (time.perf_counter() - t0) / max(len(live), 1)
    per_robot = iter(outcomes)
    for robot, robot_jobs in zip(live, jobs, strict=True):
        robot.values["time_validation_s"] = share
        mine = [next(per_robot) for _ in robot_jobs]
        stage = "validation"
        try:
            robot.values.update(_errors_of(proto, mine))
            _headline(robot.values, proto)
            stage = "plan"
            with collected(said[robot.index]):
                robot.values.update(_timed(robot.values, stage, plan_error_mm, robot.params,
                                           robot.statics, n, proto.planner, robot.seeds[2]))
        except BendmapError as exc:
            done[robot.index] = _failed(robot, stage, exc)
            continue
        done[robot.index] = RobotRow(robot.index, "ok", robot.values)
    return [RobotRow(i, done[i].status, {**done[i].values, "warnings": float(len(said[i]))},
                     tuple(said[i])) for i in indices]
