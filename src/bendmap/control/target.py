"""One target of one unit in closed loop: command, settle, measure, correct.

:class:`ClosedLoopController` drives any :class:`bendmap.robot.Robot` (the twin or a bench):

1. **Feed-forward.** The direction-aware commander (:class:`bendmap.hysteresis.commander.Commander`
   over the hysteresis map, with its detours and re-centring) gives the first command.
2. **Feedback.** After every command the angles are measured (settle, then the mean of a
   window). An error inside the dead band (``ControlSettings.dead_band_deg``: the tolerance, or
   the noise of the averaged reading if larger) is left alone: the loop never chases noise.
3. **Correction on the right branch.** Too low: bend further, on the bending branch shifted by
   this trial's measured T_s offset. Bending moves in stick-slip steps, so when the error is
   smaller than a step the aim goes ``overshoot_deg`` past the target on purpose. Too high:
   release on the releasing branch (shifted likewise), across the dead band first. A command
   that moved nothing doubles the next correction. An error below a quarter of the smallest
   step seen in that direction is kept (``step_floor``): a correction lands a whole step away.
4. **Limits.** T_s stays in ``[T_l, min(ts_max_g, T_s of the map at the stop)]``; a
   correction that needs more ends the target with ``tension_limit`` (``release_limit``
   below). Every reading is checked (finite, inside ``+/- plausible_deg``); a bad one relaxes
   the robot and raises :class:`~bendmap.errors.DeviceError`. The loop ends after
   ``max_commands`` at the latest.

The driving unit's angle is controlled; the other units of a chain follow and are reported.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace

import numpy as np

from bendmap.control.faults import PLAUSIBLE_DEG, guarded_reading
from bendmap.control.particles import ParticleChain, Path
from bendmap.control.result import REASONS, TargetResult
from bendmap.control.settings import ControlSettings
from bendmap.control.vernier import (
    best_path,
    candidate_paths,
    feed_forward_candidates,
    scored_feed_forward,
)
from bendmap.errors import InfeasibleError
from bendmap.hysteresis.branchmap import HysteresisMap, UnitBranches
from bendmap.hysteresis.commander import Command, Commander
from bendmap.hysteresis.recentre import RecentreGains
from bendmap.robot import Robot

__all__ = ["ClosedLoopController", "PLAUSIBLE_DEG"]

@dataclass
class _Trial:
    """The running state of one target (the driving unit, limits, last reading, counters)."""

    unit: str
    theta: float
    tl: float
    br: UnitBranches
    cap: float
    meas: dict[str, float]
    ts_now: float
    branch: str
    n: int
    seen: list[tuple[float, ...]]
    hist: list[tuple[float, float]] = field(default_factory=list)
    step_deg: dict[str, float] = field(default_factory=lambda: {"bend": 1.0, "release": 1.0})
    step_g: float = 0.0
    worse: bool = False


@dataclass
class ClosedLoopController:
    """Closed-loop angle control of an ``n_units`` chain over a hysteresis map (module docstring).

    Parameters
    ----------
    hmap : HysteresisMap
        Both branches of every unit (the feed-forward).
    n_units : int
    settings : ControlSettings
    recentre : RecentreGains or None
        Re-centring gains of the feed-forward commander.
    """

    hmap: HysteresisMap
    n_units: int
    settings: ControlSettings = field(default_factory=ControlSettings)
    recentre: RecentreGains | None = None
    particles: ParticleChain | None = None

    def __post_init__(self) -> None:
        self.commander = Commander(self.hmap, self.n_units, tolerance_deg=self.settings.tolerance_deg,
                                   recentre=self.recentre)
        self.units = tuple(self.commander.state.theta_deg)
        self._offset_g: dict[str, float] = {}
        if self.particles is None and self.settings.lattice_particles:
            self.particles = ParticleChain(
                self.n_units, n_particles=self.settings.lattice_particles * self.n_units,
                ess_floor=self.settings.ess_floor_for(self.n_units),
                prior=self.settings.particle_prior, carry_assembly=self.settings.carry_assembly)

    def reset(self, tl_g: float) -> None:
        """Declare the relaxed start state at ``tl_g`` [gf]; forget this trial's offsets."""
        self.commander.reset(tl_g)
        self._offset_g = {}
        if self.particles is not None:
            self.particles.reset(tl_g)

    def _apply(self, robot: Robot, tl_g: float, ts_g: float) -> None:
        robot.apply(tl_g, ts_g)
        if self.particles is not None:
            self.particles.advance(tl_g, ts_g)

    def measure(self, robot: Robot) -> dict[str, float]:
        """Settle (discard readings), then the mean of the window [deg]."""
        s = self.settings
        if s.settle_samples:
            robot.measure_theta_deg(s.settle_samples)
        return dict(robot.measure_theta_deg(s.window_samples))

    def ts_cap_g(self, br: UnitBranches, tl_g: float) -> float:
        """The largest T_s ever commanded at ``tl_g`` [gf]: the limit, and short of the stop."""
        _, hi = (float(v) for v in br.theta_range_deg(tl_g, "bend"))
        stop = br.ts_from_theta(hi - self.settings.stop_margin_deg, tl_g, "bend", extrapolate=True)
        return float(min(self.settings.ts_max_g, stop))

    def _apply_feed_forward(self, robot: Robot, c: Command, cap: float) -> int:
        if c.relax_first:
            robot.relax()
            robot.apply(c.tl_g, c.tl_g)
            if self.particles is not None:
                self.particles.reset(c.tl_g)
        for tl, ts in c.steps:
            self._apply(robot, tl, min(max(ts, tl), cap))
        return len(c.steps)

    def _commit(self, unit: str, theta: float, tl: float, ts: float, branch: str,
                measured: dict[str, float]) -> None:
        st = self.commander.state
        pred = {u: float(self.hmap.branches(self.n_units, u).theta_after(st.theta_deg[u], tl, ts))
                for u in self.units}
        c = Command(unit=unit, theta_target_deg=theta, tl_g=tl, ts_g=ts, branch=branch,
                    steps=((tl, ts),), relax_first=False, via_overshoot=False,
                    predicted_theta_deg=pred, dead_band_g=(math.nan, math.nan),
                    note="closed-loop correction")
        self.commander.commit(c, measured)

    def _learn(self, br: UnitBranches, tl: float, ts: float, branch: str, theta: float) -> None:
        """This trial's T_s offset from the map on ``branch``, from a command that moved."""
        lo, hi = (float(v) for v in br.theta_range_deg(tl, branch))
        if lo <= theta <= hi:
            self._offset_g[branch] = ts - br.ts_from_theta(theta, tl, branch)

    def _correction(self, br: UnitBranches, theta: float, tl: float, err: float, ts_now: float,
                    step_g: float, step_deg: float) -> tuple[float, str]:
        """The next T_s [gf] and its branch for an error ``err = target - measured`` [deg]."""
        if err > 0:
            aim = theta + (self.settings.overshoot_deg if err < step_deg else 0.0)
            lo, hi = (float(v) for v in br.theta_range_deg(tl, "bend"))
            ts = br.ts_from_theta(min(max(aim, lo), hi), tl, "bend", extrapolate=True)
            return max(ts + self._offset_g.get("bend", 0.0), ts_now + step_g), "bend"
        lo, hi = (float(v) for v in br.theta_range_deg(tl, "release"))
        ts = br.ts_from_theta(min(max(theta, lo), hi), tl, "release", extrapolate=True)
        return min(ts + self._offset_g.get("release", 0.0), ts_now - step_g), "release"

    def _slope_g_per_deg(self, br: UnitBranches, theta: float, tl: float, branch: str) -> float:
        lo, hi = (float(v) for v in br.theta_range_deg(tl, branch))
        a, b = min(max(theta - 0.5, lo), hi - 1.0), min(max(theta + 0.5, lo + 1.0), hi)
        d = (br.ts_from_theta(b, tl, branch, extrapolate=True)
             - br.ts_from_theta(a, tl, branch, extrapolate=True)) / max(b - a, 1e-6)
        return float(max(d, 1.0))

    def _read(self, robot: Robot, read: Callable[[], Mapping[str, float]],
              seen: list[tuple[float, ...]]) -> dict[str, float]:
        """One guarded reading (:func:`bendmap.control.faults.guarded_reading`), weighed."""
        s = self.settings
        meas = guarded_reading(robot, read, self.units, seen,
                               s.frozen_repeats if s.sensor_sd_deg > 0 else 0)
        if self.particles is not None:
            self.particles.weigh(np.array([meas[u] for u in self.units]),
                                 s.sensor_sd_deg / math.sqrt(s.window_samples))
        return meas

    def _stop(self, t: _Trial) -> tuple[str, str] | None:
        """Why the loop ends before the next correction, or None to correct."""
        s, err = self.settings, t.theta - t.meas[t.unit]
        if abs(err) <= s.dead_band_deg:
            if abs(err) <= s.tolerance_deg:
                return "reached", f"within {s.tolerance_deg:g} deg"
            return "noise_floor", (f"error {err:+.3f} deg is inside the sensor noise "
                                   f"({s.dead_band_deg:.3f} deg), not corrected")
        if t.n >= s.max_commands:
            return "budget", f"{s.max_commands} commands spent; error {err:+.3f} deg"
        way = "bend" if err > 0 else "release"
        if self.particles is None and abs(err) < 0.25 * t.step_deg[way]:
            return "step_floor", (f"error {err:+.3f} deg is below a quarter of the {way} step "
                                  f"({t.step_deg[way]:.2f} deg): a correction would land "
                                  "farther away")
        return None

    def _next_ts(self, t: _Trial) -> tuple[float, str] | tuple[str, str]:
        """The next ``(T_s, branch)``, or ``(reason, message)`` when a limit ends the target."""
        s, err = self.settings, t.theta - t.meas[t.unit]
        way = "bend" if err > 0 else "release"
        slope = self._slope_g_per_deg(t.br, t.theta, t.tl, way)
        t.step_g = max(t.step_g, s.min_step_g, 0.25 * abs(err) * slope)
        ts_next, branch = self._correction(t.br, t.theta, t.tl, err, t.ts_now, t.step_g,
                                           t.step_deg[way])
        if ts_next > t.cap:
            if t.ts_now >= t.cap - 1e-9:
                return "tension_limit", (f"needs T_s above {t.cap:.0f} gf (ts_max_g "
                                         f"{s.ts_max_g:g} gf or the stop)")
            ts_next = t.cap
        if ts_next < t.tl:
            if t.ts_now <= t.tl + 1e-9:
                return "release_limit", f"needs T_s below T_l = {t.tl:g} gf"
            ts_next = t.tl
        return ts_next, branch

    def _lattice_path(self, t: _Trial) -> Path | None:
        """The particles' choice of the next tension path (None: nothing lands closer)."""
        assert self.particles is not None
        s = self.settings
        detours = t.n + 2 <= s.max_commands
        sure = s.sure_rule(t.n, self.n_units, worse=t.worse)
        args = (self.particles, self.units.index(t.unit), t.theta, s.tolerance_deg,
                t.theta - t.meas[t.unit])
        cross = s.release_cross_cost
        path = best_path(args[0], candidate_paths(t.tl, t.ts_now, t.cap, detours=detours),
                         *args[1:], ts_cap_g=t.cap, sure=sure, cross_cost=cross)
        if path is None and detours and self.n_units <= s.dip_units:
            # the last resort before giving up: a T_l dip (vernier.candidate_paths)
            dips = [p for p in candidate_paths(t.tl, t.ts_now, t.cap, dips=True) if len(p) > 1]
            path = best_path(args[0], dips, *args[1:], ts_cap_g=t.cap, sure=sure,
                             cross_cost=cross)
        return path

    def _scored_feed_forward(self, ff: Command, cap: float) -> Path | None:
        """The particles' path in place of the feed-forward ``ff`` (``score_feed_forward``:
        :func:`~bendmap.control.vernier.scored_feed_forward`), or None to send ``ff``."""
        s, st = self.settings, self.commander.state
        if (self.particles is None or s.score_feed_forward == "off" or ff.relax_first
                or ff.branch == "hold" or (s.score_feed_forward == "moved" and st.relaxed)):
            return None
        tl, ts_now = ff.tl_g, self.particles.tensions_g[1]
        ff_path = tuple((p_tl, min(max(p_ts, p_tl), cap)) for p_tl, p_ts in ff.steps)
        err = ff.theta_target_deg - st.theta_deg[ff.unit]
        paths = feed_forward_candidates(ff_path, tl, ts_now, cap,
                                        detours=2 <= s.max_commands)
        path = scored_feed_forward(self.particles, ff_path, paths, self.units.index(ff.unit),
                                   ff.theta_target_deg, s.tolerance_deg, err, ts_cap_g=cap,
                                   sure=s.sure_rule(0, self.n_units),
                                   cross_cost=s.release_cross_cost)
        return None if tuple(path) == ff_path else path

    def _short_at_cap(self, t: _Trial) -> bool:
        """True when the particles predict that even T_s at the cap lands below the target."""
        assert self.particles is not None
        pc = self.particles
        at_cap = pc.predict([((t.tl, t.cap),)])[0, :, self.units.index(t.unit)] @ pc.weights
        return bool(at_cap < t.theta - self.settings.tolerance_deg)

    def _no_path(self, t: _Trial) -> tuple[str, str]:
        """Why no tension path helps: a tension limit in the way, or the lattice."""
        err = t.theta - t.meas[t.unit]
        if err > 0 and (t.ts_now >= t.cap - 0.05 * (t.cap + t.tl) or self._short_at_cap(t)):
            return "tension_limit", (f"needs T_s above {t.cap:.0f} gf (ts_max_g "
                                     f"{self.settings.ts_max_g:g} gf or the stop)")
        if err < 0 and t.ts_now <= t.tl + 1e-9:
            return "release_limit", f"needs T_s below T_l = {t.tl:g} gf"
        return "step_floor", ("no tension path is predicted to land closer than the present "
                              f"error {err:+.3f} deg")

    def _correct(self, robot: Robot, t: _Trial, path: Path, branch: str,
                 read: Callable[[], Mapping[str, float]]) -> None:
        """Apply one correction (one or more set-points), measure, learn from it."""
        for tl, ts in path[:-1]:
            self._apply(robot, tl, ts)
            t.n += 1
            t.hist.append((ts, math.nan))
        ts_next = path[-1][1]
        self._apply(robot, t.tl, ts_next)
        t.n += 1
        before = t.meas[t.unit]
        t.meas = self._read(robot, read, t.seen)
        if abs(t.theta - t.meas[t.unit]) > abs(t.theta - before) + self.settings.dead_band_deg:
            t.worse = True  # landed farther than it was: the cloud was wrong
        self._commit(t.unit, t.theta, t.tl, ts_next, branch, t.meas)
        if abs(t.meas[t.unit] - before) > self.settings.dead_band_deg:
            self._learn(t.br, t.tl, ts_next, branch, t.meas[t.unit])
            t.step_deg[branch] = min(t.step_deg[branch], abs(t.meas[t.unit] - before))
            t.step_g = 0.0
        else:
            t.step_g *= 2.0  # a command that moved nothing doubles the next correction
        t.ts_now, t.branch = ts_next, branch
        t.hist.append((ts_next, t.meas[t.unit]))

    def reach(self, robot: Robot, unit: str, theta_deg: float, tl_g: float, *,
              measure: Callable[[], Mapping[str, float]] | None = None) -> TargetResult:
        """Bring ``unit`` of ``robot`` to ``theta_deg`` [deg] at ``tl_g`` [gf] (module docstring).

        ``measure`` (default :meth:`measure`) returns every unit's settled, averaged angle.
        Targets the map cannot command come back with ``commands == 0`` and the map's reason.
        A lost frame, an implausible or a frozen reading relaxes the robot and raises
        :class:`~bendmap.errors.DeviceError`. At most ``max_commands`` commands are sent.
        """
        theta, tl = float(theta_deg), float(tl_g)
        read = (lambda: self.measure(robot)) if measure is None else measure
        try:
            ff = self.commander.command(unit, theta, tl)
            br = self.hmap.branches(self.n_units, ff.unit)
            cap = self.ts_cap_g(br, tl)
        except InfeasibleError as exc:
            reason = exc.reason if exc.reason in REASONS else "infeasible"
            return TargetResult(unit=unit, theta_target_deg=theta, tl_g=tl, ts_g=math.nan,
                                theta_deg={}, commands=0, reason=reason, message=str(exc))
        seen: list[tuple[float, ...]] = []
        path = self._scored_feed_forward(ff, cap)
        if path is None:
            n = self._apply_feed_forward(robot, ff, cap)
            meas = self._read(robot, read, seen)
            self.commander.commit(ff, meas)
        else:  # the particles' choice in place of the map's
            ts0 = self.particles.tensions_g[1] if self.particles is not None else math.nan
            for point in path:
                self._apply(robot, *point)
            n = len(path)
            meas = self._read(robot, read, seen)
            way = "bend" if path[-1][1] > ts0 else "release"
            self._commit(ff.unit, theta, tl, path[-1][1], way, meas)
            ff = replace(ff, ts_g=path[-1][1], branch=way, steps=tuple(path))
        t = _Trial(ff.unit, theta, tl, br, cap, meas, min(max(ff.ts_g, tl), cap), ff.branch, n,
                   seen)
        if t.branch != "hold":
            self._learn(br, tl, t.ts_now, t.branch, meas[t.unit])
        t.hist.extend((ts, math.nan) for _, ts in ff.steps[:-1] if path is not None)
        t.hist.append((t.ts_now, meas[t.unit]))
        while (stop := self._stop(t)) is None:
            if self.particles is not None:
                path = self._lattice_path(t)
                if path is None:
                    stop = self._no_path(t)
                    break
                way = "bend" if path[-1][1] > t.ts_now else "release"
                self._correct(robot, t, path, way, read)
                continue
            nxt = self._next_ts(t)
            if isinstance(nxt[0], str):
                stop = (nxt[0], str(nxt[1]))
                break
            self._correct(robot, t, ((tl, float(nxt[0])),), str(nxt[1]), read)
        return TargetResult(unit=t.unit, theta_target_deg=theta, tl_g=tl, ts_g=t.ts_now,
                            theta_deg=t.meas, commands=t.n, reason=stop[0], message=stop[1],
                            history=tuple(t.hist), branch=t.branch)
