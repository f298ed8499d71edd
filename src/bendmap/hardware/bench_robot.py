"""``BenchRobot``: a hardware bench behind the :class:`bendmap.robot.Robot` protocol.

The validation protocol, plan verification and closed-loop control (:mod:`bendmap.control`)
take a ``Robot``; this adapter gives them the bench (tracker + T_s tension loop + T_l source,
:class:`~bendmap.hardware.bench.Bench`, real or simulated), so the twin and the bench are the
same call (``bendmap validate --robot bench --config BENCH.toml [--sim]``).

- :meth:`BenchRobot.apply` refuses a T_s above the tension limit before moving, then ramps
  T_s in steps of ``RunSettings.step_g`` through the closed tension loop, checking every
  reading against the limits (tension limit, commanded-vs-measured jump), as the runner does;
  a new T_l goes through :meth:`relax` (the map's start state at that T_l).
- :meth:`BenchRobot.measure_theta_deg` averages tracker frames; every frame must be complete
  (``max_bad_frames`` bad frames in a row fault), every angle inside the angle limit, and the
  readings must be alive: ``frozen_frames`` frames in a row with the same frame number or the
  very same angles are a frozen tracker.
- On **any** fault or exception (also Ctrl-C) the guide is halted and moved to its safe position
  (T_s released), and :class:`~bendmap.hardware.safety.AcquisitionFault` is raised with a
  report; :meth:`close` releases too.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from bendmap.errors import DataError, DeviceError
from bendmap.hardware.angles import theta_from_frame
from bendmap.hardware.bench import Bench
from bendmap.hardware.safety import (
    AcquisitionFault,
    FaultReport,
    RunSettings,
    cause_of,
    signals_deferred,
)
from bendmap.naming import unit_names

__all__ = ["BenchRobot"]


class BenchRobot:
    """A :class:`bendmap.robot.Robot` over a :class:`~bendmap.hardware.bench.Bench`.

    Parameters
    ----------
    bench : Bench
        The devices (not yet opened: :meth:`open` opens them).
    settings : RunSettings
        Limits (``ts_max_g``, ``ts_jump_g``, ``angle_limit_deg``, ``max_bad_frames``,
        ``max_quality``) and the ramp step (``step_g``).
    frozen_frames : int
        Frames in a row with an unchanged frame number or identical angles that count as a
        frozen tracker (2..1000).
    """

    def __init__(self, bench: Bench, settings: RunSettings, *, frozen_frames: int = 5) -> None:
        if not (isinstance(frozen_frames, int) and 2 <= frozen_frames <= 1000):
            raise DataError(f"frozen_frames must be an integer in 2..1000, got {frozen_frames!r}")
        self.bench, self.settings, self.frozen_frames = bench, settings, frozen_frames
        self._tl = math.nan
        self._ts = math.nan
        self._opened = False
        self._last: tuple[int, tuple[float, ...]] | None = None
        self._same = 0

    # -- life cycle ---------------------------------------------------------------------
    def open(self) -> None:
        """Open every device (nothing is pulled yet)."""
        self.bench.open()
        self._opened = True

    def close(self) -> None:
        """Release T_s (safe position) and close every device."""
        try:
            if self._opened:
                self.bench.actuator.move_to(self.bench.safe_position_mm)
        finally:
            self._opened = False
            self.bench.close()

    def __enter__(self) -> BenchRobot:
        self.open()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- the Robot protocol -------------------------------------------------------------
    @property
    def n_units(self) -> int:
        """Number of serial units."""
        return self.bench.n_units

    @property
    def unit_names(self) -> tuple[str, ...]:
        """Unit names, distal first."""
        return unit_names(self.bench.n_units)

    @property
    def tensions_g(self) -> tuple[float, float]:
        """The last commanded ``(tl_g, ts_g)`` [gf] (NaN before the first)."""
        return (self._tl, self._ts)

    def relax(self) -> None:
        """T_s back to T_l, then the T_l source sets T_l again (robot straight, a new trial)."""
        if math.isnan(self._tl):
            return
        self._guarded(self._relax)

    def apply(self, tl_g: float, ts_g: float) -> None:
        """Ramp to ``(tl_g, ts_g)`` [gf] (module docstring); a limit refuses before moving."""
        st = self.settings
        for name, v in (("tl_g", tl_g), ("ts_g", ts_g)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0 < v <= st.ts_max_g):
                raise DataError(f"bench: {name} = {v!r} is outside (0, {st.ts_max_g:g}] g, the "
                                "tension limit ts_max_g; nothing was pulled")
        self._guarded(lambda: self._apply(float(tl_g), float(ts_g)))

    def measure_theta_deg(self, n_samples: int = 1) -> dict[str, float]:
        """Mean of ``n_samples`` checked tracker frames, every unit [deg]."""
        if isinstance(n_samples, bool) or not isinstance(n_samples, (int, np.integer)) \
                or n_samples < 1:
            raise DataError(f"n_samples must be an integer >= 1, got {n_samples!r}")
        return self._guarded(lambda: self._measure(int(n_samples)))  # type: ignore[no-any-return]

    # -- internals ----------------------------------------------------------------------
    def _relax(self) -> None:
        self.bench.loop.pull_to(self._tl)
        self.bench.tl_source.set_tl(self._tl)
        self.bench.loop.pull_to(self._tl)
        self._ts = self._tl

    def _apply(self, tl: float, ts: float) -> None:
        if tl != self._tl:
            self._tl = tl
            self._relax()
        step = self.settings.step_g
        n = max(1, math.ceil(abs(ts - self._ts) / step))
        for target in np.linspace(self._ts, ts, n + 1)[1:]:
            self._pull(float(target))
            self._ts = float(target)

    def _pull(self, target: float) -> None:
        st = self.settings
        got = self.bench.loop.pull_to(target).ts_g
        if got > st.ts_max_g + st.ts_jump_g:
            raise DeviceError(f"T_s = {got:.1f} g exceeds the tension limit {st.ts_max_g:g} g "
                              f"(+{st.ts_jump_g:g} g)")
        if abs(got - target) > st.ts_jump_g:
            raise DeviceError(f"T_s read {got:.1f} g where {target:.1f} g was commanded (more "
                              f"than {st.ts_jump_g:g} g off): tendon slip or sensor fault")

    def _frame_angles(self) -> dict[str, float]:
        st, b = self.settings, self.bench
        problems = []
        for _ in range(st.max_bad_frames):
            frame = b.tracker.read_frame()
            r = theta_from_frame(frame, b.calibration, max_quality=st.max_quality)
            if r.complete:
                angles = {u: float(r.theta_deg[u]) for u in self.unit_names}
                self._check_alive(r.frame_number, tuple(angles.values()))
                return angles
            problems.append(f"frame {frame.frame_number}: missing {list(r.missing)}, "
                            f"rejected {list(r.rejected)}")
        raise DeviceError(f"tracker: {st.max_bad_frames} bad frames in a row (lost sensor?): "
                          f"{problems[-1]}")

    def _check_alive(self, frame: int, angles: tuple[float, ...]) -> None:
        last = self._last
        same = last is not None and (frame == last[0] or angles == last[1])
        self._same = self._same + 1 if same else 0
        self._last = (frame, angles)
        if self._same + 1 >= self.frozen_frames:
            raise DeviceError(f"tracker: {self.frozen_frames} frames in a row with the same "
                              f"frame number or the very same angles (frame {frame}): frozen "
                              "reading")
        for u, th in zip(self.unit_names, angles, strict=True):
            if not (math.isfinite(th) and abs(th) <= self.settings.angle_limit_deg):
                raise DeviceError(f"unit {u} at {th:.2f} deg is beyond the angle limit "
                                  f"+/-{self.settings.angle_limit_deg:g} deg: sensor loose or "
                                  "joint broken?")

    def _measure(self, n: int) -> dict[str, float]:
        frames = [self._frame_angles() for _ in range(n)]
        return {u: float(np.mean([f[u] for f in frames])) for u in self.unit_names}

    def _guarded(self, action: Callable[[], Any]) -> Any:
        """Run ``action``; on any exception halt, release T_s and raise AcquisitionFault."""
        try:
            return action()
        except BaseException as exc:
            with signals_deferred():
                self._fault(cause_of(exc), exc)
            raise  # pragma: no cover - _fault always raises

    def _fault(self, cause: str, exc: BaseException) -> None:
        actions, safe = [], True
        try:
            self.bench.actuator.halt()
            actions.append("guide halted (feed hold)")
        except Exception as err:
            actions.append(f"halt failed ({err or type(err).__name__})")
        try:
            self.bench.actuator.move_to(self.bench.safe_position_mm)
            actions.append(f"guide moved to its safe position {self.bench.safe_position_mm:g} "
                           "mm (T_s released)")
        except Exception as err:
            safe = False
            actions.append(f"release failed ({err or type(err).__name__})")
        self._ts = math.nan
        report = FaultReport(cause=cause, n_units=self.n_units,
                             tl_g=None if math.isnan(self._tl) else self._tl,
                             last_ts_g=None, actions=tuple(actions), safe=safe)
        raise AcquisitionFault(report) from exc
