"""The validation protocol of Section 3.1 and its error tables (the analogue of Tables 4-6).

For every (unit, theta, T_l) point of the grid and every repetition, against any
:class:`~bendmap.robot.Robot` (the digital twin or a bench):

1. bring the robot to the defined start state (``relax()``: T_s = T_l, straight) and apply T_l;
2. ``approach="bend"``: ramp T_s up to the method's value for the target (the paper's protocol);
   ``approach="release"``: first bend past the target by ``overshoot_deg`` (commanded by the
   same method, then measured), then go to the method's value for the target from above, as a
   surgeon's correction would; ``approach="mixed"``: every point both ways;
   ``approach="sequence"``: per unit and T_l, one trial that visits the targets up the grid
   and back down (8, 12, 16, 12, 8 deg for the paper's grid) without relaxing in between,
   each target reached from the state the previous one left (the method sees that state);
3. settle (``settle_s`` of waiting and ``settle_samples`` discarded readings), measure theta
   averaged over ``window_samples`` readings, and record target, commanded T_s, measured
   theta, absolute and percentage error.

Points the method cannot command (outside its calibrated domain) are recorded with their
reason and left out of the averages, never dropped. The settings are
:class:`~bendmap.validation.settings.ValidationSettings`, the rows and the result
:mod:`bendmap.validation.result`; tables, files and the comparison with the published averages:
:mod:`bendmap.validation.io`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Mapping
from typing import Any

from bendmap.errors import InfeasibleError
from bendmap.hysteresis.methods import Method
from bendmap.naming import check_unit, unit_names
from bendmap.robot import Robot
from bendmap.validation.result import ValidationResult, ValidationRow
from bendmap.validation.settings import ValidationSettings

log = logging.getLogger(__name__)

__all__ = ["run_validation"]


def _measure(robot: Robot, s: ValidationSettings, sleep: Callable[[float], None]
             ) -> dict[str, float]:
    if s.settle_s > 0:
        sleep(s.settle_s)
    if s.settle_samples:
        robot.measure_theta_deg(s.settle_samples)
    return robot.measure_theta_deg(s.window_samples)


def _execute(robot: Robot, command: Any) -> None:
    if command.relax_first:
        robot.relax()
        robot.apply(command.tl_g, command.tl_g)
    for tl, ts in command.steps:
        robot.apply(tl, ts)


def _step(robot: Robot, cmdr: Any, unit: str, theta: float, tl: float,
          s: ValidationSettings, sleep: Callable[[float], None]) -> tuple[Any, dict[str, float]]:
    """Command, apply, settle, measure and commit one target; returns (command, measured).

    A closed-loop commander (one with ``reach``, :mod:`bendmap.control.method`) drives the
    robot itself, measuring as the protocol does; its result stands for the command.
    """
    if hasattr(cmdr, "reach"):
        res = cmdr.reach(robot, unit, theta, tl, measure=lambda: _measure(robot, s, sleep))
        if res.commands == 0:
            raise InfeasibleError(res.message, reason=res.reason)
        return res, dict(res.theta_deg)
    c = cmdr.command(unit, theta, tl)
    _execute(robot, c)
    measured = _measure(robot, s, sleep)
    cmdr.commit(c, measured)
    return c, measured


def _row(robot: Robot, unit: str, approach: str, rep: int, theta: float, tl: float,
         start: float, c: Any = None, measured: Mapping[str, float] | None = None,
         status: str = "ok") -> ValidationRow:
    nan = float("nan")
    if c is None or measured is None:
        return ValidationRow(n_units=robot.n_units, unit=unit, approach=approach,
                             repetition=rep, theta_target_deg=theta, tl_g=tl, ts_g=nan,
                             branch="", theta_start_deg=start, theta_measured_deg=nan,
                             abs_error_deg=nan, pct_error=nan, status=status)
    got = float(measured[unit])
    err = abs(theta - got)
    return ValidationRow(n_units=robot.n_units, unit=unit, approach=approach, repetition=rep,
                         theta_target_deg=theta, tl_g=tl, ts_g=c.ts_g, branch=c.branch,
                         theta_start_deg=start, theta_measured_deg=got, abs_error_deg=err,
                         pct_error=100.0 * err / theta,
                         commands=int(c.commands if hasattr(c, "commands") else len(c.steps)))


def _start(robot: Robot, cmdr: Any, tl: float) -> None:
    robot.relax()
    robot.apply(tl, tl)
    cmdr.reset(tl)


def _trial(robot: Robot, cmdr: Any, unit: str, theta: float, tl: float, approach: str,
           rep: int, s: ValidationSettings, sleep: Callable[[float], None]) -> ValidationRow:
    _start(robot, cmdr, tl)
    start = 0.0
    try:
        if approach == "release":
            over = theta + s.overshoot_deg
            try:
                cmdr.command(unit, over, tl)
            except InfeasibleError as exc:
                if exc.reason != "above_max" or not exc.closest:
                    raise
                over = float(exc.closest["theta_deg"])
            start = _step(robot, cmdr, unit, over, tl, s, sleep)[1][unit]
        c, measured = _step(robot, cmdr, unit, theta, tl, s, sleep)
    except InfeasibleError as exc:
        return _row(robot, unit, approach, rep, theta, tl, start, status=exc.reason)
    return _row(robot, unit, approach, rep, theta, tl, start, c, measured)


def _sequence(robot: Robot, cmdr: Any, unit: str, tl: float, rep: int,
              s: ValidationSettings, sleep: Callable[[float], None]) -> list[ValidationRow]:
    _start(robot, cmdr, tl)
    rows, start = [], 0.0
    for theta in s.theta_deg + tuple(reversed(s.theta_deg[:-1])):
        try:
            c, measured = _step(robot, cmdr, unit, theta, tl, s, sleep)
        except InfeasibleError as exc:
            rows.append(_row(robot, unit, "sequence", rep, theta, tl, start, status=exc.reason))
            continue
        rows.append(_row(robot, unit, "sequence", rep, theta, tl, start, c, measured))
        start = float(measured[unit])
    return rows


def run_validation(robot: Robot, method: Method, settings: ValidationSettings | None = None,
                   *, robot_name: str = "robot", meta: Mapping[str, Any] | None = None,
                   sleep: Callable[[float], None] = time.sleep) -> ValidationResult:
    """Run the validation protocol (module docstring) on ``robot`` with ``method``.

    Parameters
    ----------
    robot : Robot
        Anything implementing :class:`bendmap.robot.Robot`.
    method : Method
        ``PaperMethod`` or ``BendmapMethod`` (:mod:`bendmap.hysteresis.methods`).
    settings : ValidationSettings, optional
        The grid and options (default: the paper's).
    robot_name, meta
        Recorded with the result (e.g. ``"twin"`` and the seed).
    sleep : callable
        Used for ``settle_s`` (tests pass a fake).

    Returns
    -------
    ValidationResult
        Rows ordered unit (distal first), theta, T_l, repetition, approach; for
        ``sequence``: unit, T_l, repetition, then the visiting order.
    """
    s = settings or ValidationSettings()
    n = robot.n_units
    units = s.units if s.units is not None else unit_names(n)
    units = tuple(check_unit(n, u) for u in units)
    approaches = ("bend", "release") if s.approach == "mixed" else (s.approach,)
    cmdr = method.commander(n)
    if s.approach == "sequence":
        seq = [row for u in units for tl in s.tl_g for rep in range(s.repetitions)
               for row in _sequence(robot, cmdr, u, tl, rep, s, sleep)]
        return ValidationResult(n_units=n, method=method.name, robot=robot_name, settings=s,
                                rows=tuple(seq), meta=dict(meta or {}))
    trials = [(u, th, tl, a, rep) for u in units for th in s.theta_deg for tl in s.tl_g
              for rep in range(s.repetitions) for a in approaches]
    log.info("validating %s on %s (n_units=%d, approach %s): %d trials", method.name,
             robot_name, n, s.approach, len(trials))
    rows = []
    for k, (u, th, tl, a, rep) in enumerate(trials, 1):
        rows.append(_trial(robot, cmdr, u, th, tl, a, rep, s, sleep))
        log.debug("validate %s: %s theta=%g deg T_l=%g g %s", method.name, u, th, tl, a,
                  extra={"progress": (k, len(trials))})
    return ValidationResult(n_units=n, method=method.name, robot=robot_name, settings=s,
                            rows=tuple(rows), meta=dict(meta or {}))
