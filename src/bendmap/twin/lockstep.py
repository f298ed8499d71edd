"""Several protocols on twins in lock step: their slow moves stepped together.

A protocol (the validation of Section 3.1, a plan's verification) drives its robot move by
move and decides each move from what it measured, so one protocol cannot hand the batched
twin more than one chain at a time. :func:`run_in_lockstep` runs several protocols, each on
its own :class:`LockstepRobot` (or several), as cooperative threads: exactly one of them
runs at a time, until it asks for a move (``apply``) or ends; when every live protocol waits
on a move, all the moves are stepped by one :func:`bendmap.twin.batch.theta_from_ramps` call
over every chain, and the protocols resume one by one, in the order they were given.

``theta_from_ramps`` gives every chain the same bits whatever the other chains of its batch
(each chain jumps to its own slip events), every robot keeps its own random generator, and
only one thread runs at a time, so every protocol returns exactly what it returns run alone
on a :class:`~bendmap.twin.robot.TwinRobot` (``tests/test_twin_lockstep.py``).

With the compiled twin (:mod:`bendmap.twin.kernel`) a move costs too little for the turn-taking
to pay: the protocols then run one after the other in the calling thread, each move stepped
at once (``Lockstep(alone=True)``), with the same results.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.twin.batch import theta_from_ramps
from bendmap.twin.chain import StepResult
from bendmap.twin.joints import JointSet
from bendmap.twin.noise import NOISE_FREE, NoiseModel
from bendmap.twin.params import TwinParams
from bendmap.twin.robot import TwinRobot

__all__ = ["Lockstep", "LockstepRobot", "Outcome", "run_in_lockstep", "joint_set_from_sets"]


def joint_set_from_sets(sets: Sequence[JointSet]) -> JointSet:
    """The joints of ``sets`` one after the other, as one joint set (their scalars must be
    equal: :func:`theta_from_ramps` takes one value of each)."""
    arrays: dict[str, Any] = {}
    scalars: dict[str, Any] = {}
    for f in fields(JointSet):
        vals = [getattr(s, f.name) for s in sets]
        if isinstance(vals[0], np.ndarray):
            arrays[f.name] = np.concatenate(vals)
        elif any(v != vals[0] for v in vals):
            raise DataError(f"joint sets differ in {f.name} ({sorted(set(vals))}); only sets "
                            "with the same scalars can be stepped together")
        else:
            scalars[f.name] = vals[0]
    return JointSet(**arrays, **scalars)


def _scalar_key(robot: LockstepRobot) -> tuple[Any, ...]:
    js = robot.joint_set
    return (robot.step_g, *(getattr(js, f.name) for f in fields(JointSet)
                            if not isinstance(getattr(js, f.name), np.ndarray)))


class _Move:
    """One robot's pending ramp, and the semaphore its protocol thread waits on."""

    def __init__(self, robot: LockstepRobot, start: np.ndarray, end: np.ndarray) -> None:
        self.robot, self.start, self.end = robot, start, end
        self.result: StepResult | None = None
        self.error: BaseException | None = None
        self.wake = threading.Semaphore(0)


class Lockstep:
    """The turn-taking of :func:`run_in_lockstep` (one per call; robots are made on it)."""

    def __init__(self, *, alone: bool = False) -> None:
        self.alone = alone  # step every move at once, in the caller's thread
        self._pending: list[_Move] = []
        self._back = threading.Semaphore(0)  # a protocol thread hands the turn back
        self.batches = 0  # number of batched steps taken (diagnostics)
        self.threads: set[int] = set()  # idents of the protocol threads

    def ramp(self, robot: LockstepRobot, start: np.ndarray, end: np.ndarray) -> StepResult:
        """Called from a protocol thread: queue the move, give the turn back, wait."""
        if threading.get_ident() not in self.threads:
            raise DataError("a LockstepRobot moves only inside the job run_in_lockstep gave "
                            "it (use TwinRobot elsewhere)")
        move = _Move(robot, start, end)
        if self.alone:
            self._step_group([move])
            self.batches += 1
            assert move.result is not None  # set by _step_group
            return move.result
        self._pending.append(move)
        self._back.release()
        move.wake.acquire()
        if move.error is not None:
            raise move.error
        assert move.result is not None  # set by _step_pending before wake
        return move.result

    def _step_pending(self) -> list[_Move]:
        moves, self._pending = self._pending, []
        groups: dict[tuple[Any, ...], list[_Move]] = {}
        for m in moves:
            groups.setdefault(_scalar_key(m.robot), []).append(m)
        for group in groups.values():
            try:
                self._step_group(group)
            except Exception as exc:  # noqa: BLE001 - handed to every protocol of the group
                for m in group:
                    m.error = exc
        self.batches += 1
        return moves

    @staticmethod
    def _step_group(group: list[_Move]) -> None:
        robots = [m.robot for m in group]
        sizes = [r.n_units for r in robots]
        js = robots[0].joint_set if len(robots) == 1 else \
            joint_set_from_sets([r.joint_set for r in robots])
        theta = np.concatenate([r.state.theta_deg for r in robots])
        res = theta_from_ramps(js, sizes, theta, np.concatenate([m.start for m in group]),
                               np.concatenate([m.end for m in group]),
                               step_g=robots[0].step_g)
        at = 0
        for m, n in zip(group, sizes, strict=True):
            cut = slice(at, at + n)
            m.result = StepResult(res.theta_deg[cut], res.slipped[cut], res.m_t[cut],
                                  res.normal_n[cut])
            at += n


class LockstepRobot(TwinRobot):
    """A :class:`~bendmap.twin.robot.TwinRobot` whose slow moves are stepped together with
    those of the other protocols of its :class:`Lockstep` (use it inside
    :func:`run_in_lockstep` only)."""

    def __init__(self, lockstep: Lockstep, n_units: int, params: TwinParams | None = None, *,
                 noise: NoiseModel = NOISE_FREE, seed: int | None = None,
                 step_g: float = 1.0) -> None:
        self._lockstep = lockstep
        super().__init__(n_units, params, noise=noise, seed=seed, step_g=step_g)

    @property
    def step_g(self) -> float:
        """Largest tension increment of a slow move [gf]."""
        return self._step_g

    @property
    def state(self) -> StepResult:
        """The present state of every joint."""
        return self._state

    def _ramp(self, start: np.ndarray, end: np.ndarray) -> StepResult:
        return self._lockstep.ramp(self, start, end)


@dataclass(frozen=True)
class Outcome:
    """What one protocol of :func:`run_in_lockstep` returned, or the exception it raised."""

    value: Any = None
    error: BaseException | None = None

    def get(self) -> Any:
        """The value, or raise the protocol's exception."""
        if self.error is not None:
            raise self.error
        return self.value


def run_in_lockstep(jobs: Sequence[Callable[[Lockstep], Any]]) -> list[Outcome]:
    """Run ``job(lockstep)`` for every job, their twins' moves stepped together (module
    docstring); one :class:`Outcome` per job, in order. A job makes its robots with
    ``LockstepRobot(lockstep, ...)``. With the compiled twin the jobs run one after the other
    in this thread (module docstring)."""
    from bendmap._compiled import compiled

    if compiled():
        return _one_by_one(jobs)
    ls = Lockstep()
    outcomes: list[Outcome | None] = [None] * len(jobs)
    gates = [threading.Semaphore(0) for _ in jobs]

    def body(k: int) -> None:
        ls.threads.add(threading.get_ident())
        gates[k].acquire()
        try:
            outcomes[k] = Outcome(value=jobs[k](ls))
        except BaseException as exc:  # noqa: BLE001 - reported through the outcome
            outcomes[k] = Outcome(error=exc)
        finally:
            ls._back.release()

    threads = [threading.Thread(target=body, args=(k,), daemon=True) for k in range(len(jobs))]
    for t, gate in zip(threads, gates, strict=True):
        t.start()
        gate.release()
        ls._back.acquire()  # until it asks for its first move or ends
    while ls._pending:
        for move in ls._step_pending():
            move.wake.release()
            ls._back.acquire()  # until it asks for its next move or ends
    for t in threads:
        t.join()
    return [o if o is not None else Outcome(error=RuntimeError("job did not run"))
            for o in outcomes]


def _one_by_one(jobs: Sequence[Callable[[Lockstep], Any]]) -> list[Outcome]:
    """:func:`run_in_lockstep` without threads: each job alone, every move stepped at once."""
    ls = Lockstep(alone=True)
    ls.threads.add(threading.get_ident())
    outcomes = []
    try:
        for job in jobs:
            try:
                outcomes.append(Outcome(value=job(ls)))
            except Exception as exc:  # noqa: BLE001 - reported through the outcome
                outcomes.append(Outcome(error=exc))
    finally:
        ls.threads.discard(threading.get_ident())
    return outcomes
