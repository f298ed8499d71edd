"""The experiment runner: the paper's Section 2.3 sweeps on a bench (real or simulated).

For each planned sweep (a robot size and a T_l level): set T_l (the robot straight, T_s =
T_l), ramp T_s up in steps of ``ramp_rate * sample_period`` while recording synchronised
samples (T_s and every unit's angle from one tracker frame), stop rising when every unit has
reached ``stop_angle_deg`` or T_s reaches ``ts_max_g``, ramp back down to T_l recording the
releasing branch, and mark the sweep complete. Samples go to a
:class:`~bendmap.hardware.recorder.SweepRecorder` as they are taken.

Safety: the plan is checked against the limits before a device opens (every T_l level below
the tension limit), and every reading is checked (T_s limit, commanded-vs-measured jump, angle
limit with margin, lost or poor-quality tracker poses). On any fault, limit, exception of any
type, Ctrl-C or SIGTERM the runner stops pulling (feed hold), moves the guide to its safe
position (T_s released, with further signals deferred until it is), syncs the file and raises
:class:`~bendmap.hardware.safety.AcquisitionFault` with a report.

Resuming: a sweep interrupted earlier is continued where it stopped: its loading history is
replayed without recording (T_s up to the recorded peak, then down to the last recorded T_s
on the releasing branch), and recording carries on with the next sample number.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.angles import AngleReading, theta_from_frame
from bendmap.hardware.bench import Bench
from bendmap.hardware.recorder import (
    AcquisitionPlan,
    PlannedSweep,
    RecordedSample,
    ResumeState,
    SweepProgress,
    SweepRecorder,
)
from bendmap.hardware.safety import (
    AcquisitionFault,
    FaultReport,
    RunSettings,
    cause_of,
    check_plan_limits,
    signals_deferred,
    terminate_raises,
)
from bendmap.naming import unit_names

__all__ = ["ProgressEvent", "RunReport", "ExperimentRunner"]


@dataclass(frozen=True)
class ProgressEvent:
    """A progress report: ``kind`` is sweep_start, sample, sweep_end, synced, bad_frame."""

    kind: str
    sweep_id: int | None = None
    n_units: int | None = None
    tl_g: float | None = None
    sample: int | None = None
    direction: str | None = None
    ts_g: float | None = None
    theta_deg: dict[str, float] | None = None
    samples_synced: int | None = None
    message: str = ""


@dataclass
class RunReport:
    """What a completed run did."""

    sweeps_completed: list[int] = field(default_factory=list)
    samples_recorded: int = 0
    bad_frames: dict[str, int] = field(default_factory=dict)
    tension_limited: dict[int, tuple[str, ...]] = field(default_factory=dict)
    repaired: tuple[str, ...] = ()


class ExperimentRunner:
    """Runs a :class:`~bendmap.hardware.recorder.AcquisitionPlan` on benches built by ``open_bench(n)``."""

    def __init__(self, plan: AcquisitionPlan, settings: RunSettings, recorder: SweepRecorder,
                 open_bench: Callable[[int], Bench], *,
                 progress: Callable[[ProgressEvent], None] | None = None,
                 clock: Callable[[], float] = time.monotonic,
                 sleep: Callable[[float], None] = time.sleep) -> None:
        self.plan = plan
        self.settings = settings
        self.recorder = recorder
        self.open_bench = open_bench
        self.progress = progress or (lambda event: None)
        self.clock = clock
        self.sleep = sleep
        self.report = RunReport()
        self._where: dict[str, object] = {}
        self._next_time = 0.0

    # -- the run ------------------------------------------------------------------------
    def run(self, resume: ResumeState | None = None) -> RunReport:
        """Record every planned sweep not yet complete; returns the report or raises a fault.

        The plan is checked against the limits before any device is opened. Whatever ends a
        robot size early (a device fault, a limit, any other exception in a driver or the robot,
        Ctrl-C or SIGTERM at any moment, also while a bench opens or between sizes) halts the
        guide, releases T_s to the safe position and raises :class:`AcquisitionFault`.
        """
        check_plan_limits(self.plan, self.settings)
        done = set(resume.completed) if resume else set()
        partial = resume.partial if resume else None
        self.report.repaired = resume.repaired if resume else ()
        todo = [s for s in self.plan.sweeps if s.sweep_id not in done]
        if partial is not None and todo and todo[0].sweep_id != partial.sweep_id:
            raise DataError(f"the interrupted sweep {partial.sweep_id} is not the next one of the "
                            f"plan ({todo[0].sweep_id}); cannot resume")
        with terminate_raises():
            for n_units in dict.fromkeys(s.n_units for s in todo):
                self._run_size(n_units, [s for s in todo if s.n_units == n_units], partial)
        return self.report

    def _at(self, n_units: int, sweep: PlannedSweep | None = None) -> None:
        """Where the run is, for the fault report: a size, and the sweep if one is under way."""
        self._where = {"sweep_id": None if sweep is None else sweep.sweep_id, "n_units": n_units,
                       "tl_g": None if sweep is None else sweep.tl_g, "sample": None,
                       "last_ts_g": None}

    def _run_size(self, n_units: int, sweeps: list[PlannedSweep],
                  partial: SweepProgress | None) -> None:
        bench: Bench | None = None
        opened = False
        self._at(n_units)
        try:
            bench = self.open_bench(n_units)
            bench.open()
            opened = True
            for sweep in sweeps:
                self._at(sweep.n_units, sweep)
                carry = partial if partial and partial.sweep_id == sweep.sweep_id else None
                self._sweep(bench, sweep, carry)
            self._at(n_units)  # between sweeps: the final release of this size
            try:
                bench.actuator.move_to(bench.safe_position_mm)
            except Exception as exc:
                raise DeviceError(f"could not release at the end: {exc}") from exc
        except BaseException as exc:  # every exit path releases: faults, bugs, signals
            with signals_deferred():
                self._fault(bench, cause_of(exc), exc, opened=opened)
        finally:
            if bench is not None:
                bench.close()

    def _fault(self, bench: Bench | None, cause: str, exc: BaseException, *,
               opened: bool = True) -> None:
        """Halt, release T_s, sync the file and raise the fault report.

        A bench that was still opening had not been pulled: if its guide cannot be reached, the
        report says so and the bench counts as safe (nothing was moved).
        """
        actions = []
        safe = True
        if bench is None:
            actions.append("the bench could not be built; no device was moved")
        elif not opened:
            try:
                bench.actuator.move_to(bench.safe_position_mm)
                actions.append(f"guide moved to its safe position {bench.safe_position_mm:g} mm "
                               "(T_s released)")
            except Exception:
                actions.append("the bench was still opening: no tension had been applied and the "
                               "guide was not moved")
        else:
            try:
                bench.actuator.halt()
                actions.append("guide halted (feed hold)")
            except Exception as err:
                actions.append(f"halt failed ({err or type(err).__name__})")
            try:
                bench.actuator.move_to(bench.safe_position_mm)
                actions.append(f"guide moved to its safe position {bench.safe_position_mm:g} mm "
                               "(T_s released)")
            except Exception as err:
                safe = False
                actions.append(f"release failed ({err or type(err).__name__})")
        self.recorder.sync()
        w = self._where
        report = FaultReport(cause=cause, actions=tuple(actions), safe=safe,
                             samples_synced=self.recorder.samples_synced,
                             path=str(self.recorder.path), **w)  # type: ignore[arg-type]
        raise AcquisitionFault(report) from exc

    # -- one sweep ----------------------------------------------------------------------
    def _sweep(self, bench: Bench, sweep: PlannedSweep, carry: SweepProgress | None) -> None:
        """Commanded T_s is ``tl + k * step`` for integer k: bend k = 0, 1, ..., release back to 0."""
        st = self.settings
        tl, step = sweep.tl_g, st.step_g
        self.progress(ProgressEvent("sweep_start", sweep.sweep_id, sweep.n_units, tl))
        bench.tl_source.set_tl(tl)
        bench.loop.pull_to(tl)
        self._next_time = self.clock()
        names = unit_names(sweep.n_units)
        reached: set[str] = set()
        sample, direction, k = 0, "bend", 0
        if carry is not None:
            k_peak = round((carry.peak_ts_g - tl) / step)
            k_last = round((carry.last_ts_g - tl) / step)
            self._replay(bench, tl, step, k_peak, k_last, carry.last_direction)
            sample, direction = carry.last_sample + 1, carry.last_direction
            reached = {u for u, th in carry.max_theta_deg.items() if th >= st.stop_angle_deg}
            k = k_last + 1 if direction == "bend" else k_last - 1
        if direction == "bend":
            while len(reached) < len(names):
                if tl + k * step > st.ts_max_g:
                    self.report.tension_limited[sweep.sweep_id] = tuple(
                        u for u in names if u not in reached)
                    break
                rec = self._take(bench, sweep, sample, "bend", tl + k * step)
                reached |= {u for u, th in rec.theta_deg.items() if th >= st.stop_angle_deg}
                sample, k = sample + 1, k + 1
            k -= 2  # the first releasing sample is one step below the peak
        while k >= 0:
            self._take(bench, sweep, sample, "release", tl + k * step)
            sample, k = sample + 1, k - 1
        bench.loop.pull_to(tl)
        self.recorder.end_sweep(sweep.sweep_id)
        self.report.sweeps_completed.append(sweep.sweep_id)
        self.progress(ProgressEvent("sweep_end", sweep.sweep_id, sweep.n_units, tl, sample))

    def _replay(self, bench: Bench, tl: float, step: float, k_peak: int, k_last: int,
                direction: str) -> None:
        """Reproduce the loading history of an interrupted sweep, without recording."""
        top = k_peak if direction == "release" else k_last
        for k in range(1, top + 1):
            bench.loop.pull_to(tl + k * step)
        if direction == "release":
            for k in range(k_peak - 1, k_last - 1, -1):
                bench.loop.pull_to(tl + k * step)

    def _pace(self) -> None:
        if not self.settings.realtime:
            return
        self._next_time += self.settings.sample_period_s
        wait = self._next_time - self.clock()
        if wait > 0:
            self.sleep(wait)

    def _take(self, bench: Bench, sweep: PlannedSweep, sample: int, direction: str,
              target: float) -> RecordedSample:
        st = self.settings
        self._where.update(sample=sample, last_ts_g=target)
        self._pace()
        ts = bench.loop.pull_to(target)
        if ts.ts_g > st.ts_max_g + st.ts_jump_g:
            raise DeviceError(f"T_s = {ts.ts_g:.1f} g exceeds the tension limit "
                              f"{st.ts_max_g:g} g (+{st.ts_jump_g:g} g)")
        if abs(ts.ts_g - target) > st.ts_jump_g:
            raise DeviceError(f"T_s read {ts.ts_g:.1f} g where {target:.1f} g was commanded "
                              f"(more than {st.ts_jump_g:g} g off): tendon slip or sensor fault")
        reading = self._read_angles(bench)
        for unit, th in reading.theta_deg.items():
            if abs(th) > st.angle_limit_deg:
                raise DeviceError(f"unit {unit} at {th:.2f} deg is beyond the angle limit "
                                  f"+/-{st.angle_limit_deg:g} deg: sensor loose or joint broken?")
        rec = RecordedSample(sweep_id=sweep.sweep_id, sample=sample, n_units=sweep.n_units,
                             direction=direction, tl_g=sweep.tl_g, ts_g=ts.ts_g,
                             theta_deg={u: reading.theta_deg[u] for u in unit_names(sweep.n_units)},
                             host_time_s=reading.host_time_s, device_frame=reading.frame_number)
        self.recorder.record(rec)
        self.report.samples_recorded += 1
        self.progress(ProgressEvent("sample", sweep.sweep_id, sweep.n_units, sweep.tl_g, sample,
                                    direction, ts.ts_g, dict(rec.theta_deg)))
        return rec

    def _read_angles(self, bench: Bench) -> AngleReading:
        st = self.settings
        problems = []
        for _ in range(st.max_bad_frames):
            frame = bench.tracker.read_frame()
            reading = theta_from_frame(frame, bench.calibration, max_quality=st.max_quality)
            if reading.complete:
                return reading
            what = ([f"{u} missing" for u in reading.missing]
                    + [f"{u} quality > {st.max_quality:g}" for u in reading.rejected])
            for w in what:
                self.report.bad_frames[w] = self.report.bad_frames.get(w, 0) + 1
            problems.append(f"frame {frame.frame_number}: {', '.join(what)}")
            self.progress(ProgressEvent("bad_frame", message=problems[-1]))
        raise DeviceError(f"tracker: {st.max_bad_frames} bad frames in a row (lost sensor?): "
                          f"{problems[-1]}")

