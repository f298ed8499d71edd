"""Settings of closed-loop control (``docs/control.md``).

:class:`ControlSettings` says when a target counts as reached (``tolerance_deg``), how many
commands may be spent on it (``max_commands``), how the angle is measured (settle and averaging
window) and which tensions may never be commanded. What happened to one target
(:class:`~bendmap.control.result.TargetResult`, :data:`~bendmap.control.result.REASONS`) is in
:mod:`bendmap.control.result`; both names are re-exported here.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

from bendmap.control.result import REASONS, TargetResult
from bendmap.errors import DataError
from bendmap.twin.noise import DEFAULT_NOISE, REASSEMBLED_NOISE, NoiseModel

__all__ = ["ControlSettings", "SCORE_FEED_FORWARD",
           "TargetResult", "REASONS"]  # the last two re-exported from bendmap.control.result

#: When the feed-forward is weighed on the particles (``ControlSettings.score_feed_forward``).
SCORE_FEED_FORWARD: tuple[str, ...] = ("off", "moved", "always")


def _check(name: str, value: float, lo: float, hi: float) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not (
            math.isfinite(value) and lo <= value <= hi):
        raise DataError(f"ControlSettings.{name} must be in {lo:g}..{hi:g}, got {value!r}")


@dataclass(frozen=True)
class ControlSettings:
    """How the closed loop works (units in the names).

    Attributes
    ----------
    tolerance_deg : float
        A target is reached when |measured - target| <= this [deg] (0 < x <= 2).
    max_commands : int
        Commands (T_s set-points) a target may use, the feed-forward included (1..100).
    settle_samples, window_samples : int
        Readings discarded after a command, and averaged into the measured angle.
    sensor_sd_deg : float
        Standard deviation of one tracker reading [deg] (the Aurora's 0.1 deg).
    noise_k : float
        Dead band = max(tolerance, noise_k * sensor_sd / sqrt(window)): an error inside it is
        not corrected (it cannot be told from noise).
    ts_max_g : float
        T_s is never commanded above this [gf] (the bench's tension limit).
    stop_margin_deg : float
        T_s is never commanded beyond the map's T_s for (calibrated maximum - margin) [deg]:
        the unit is kept off its stop.
    overshoot_deg : float
        Where the target lies inside a stick-slip step, bend this far past it on purpose and
        come back on the releasing branch [deg].
    min_step_g : float
        Smallest T_s correction [gf]; doubled after a command that moved nothing.
    frozen_repeats : int
        A reading that repeats exactly (every unit, bit for bit) this many times in a row is a
        frozen tracker: the loop stops and relaxes (0 = never; not checked when
        ``sensor_sd_deg`` is 0, as a noise-free reading legitimately repeats).
    lattice_particles : int
        Candidate twins of this trial's scatter that choose the corrections
        (:mod:`bendmap.control.particles`, :mod:`bendmap.control.vernier`), per unit of the
        chain (three scatter values per joint to pin down); 0 corrects on the map's branches
        alone.
    dip_units : int
        Chains of at most this many units may, as the last resort before ``step_floor``,
        correct with a T_l dip (release toward a low T_l, re-bend at the target's T_l;
        :func:`bendmap.control.vernier.candidate_paths`); 0 never dips. Three units'
        particles predict so deep a detour less well; with commands left a bad one can be
        undone (``sure_loose_by_units``; docs/control.md measures 2 against 3).
    sure_strict, sure_loose : float
        The particles' weight a correction must be predicted to land closer for: ``sure_loose``
        while at least ``sure_reserve`` commands remain after it (a bad one can be undone),
        else ``sure_strict`` (:meth:`sure_rule`; ``sure_loose`` only for chains of at least
        ``tempered_units``). ``sure_loose = sure_strict`` is one fixed rule.
    sure_loose_by_units : tuple of (int, float)
        ``(n_units, sure_loose)`` pairs: the loose threshold of chains of that size, in place
        of ``sure_loose`` (:meth:`sure_loose_for`; default one unit 0.25, three units 0.6
        with ``dip_units = 3``, measured in docs/control.md; ``()``: ``sure_loose`` for every
        size).
    sure_reserve : int
        Commands that must remain after a correction for ``sure_loose`` to apply.
    ess_floor : float
        Chains of at least ``tempered_units`` units temper the particles' weights so that at
        least this fraction of them stays effective (0: off; 0..1;
        :func:`bendmap.control.particles.tempered`).
    tempered_units : int
        The smallest chain that tempers its weights (``ess_floor``) and takes the loose rule
        (``sure_loose``); smaller chains keep the untempered weights and ``sure_strict`` for
        every correction (1..3; 1: every chain).
    strict_after_worse : bool
        Once a correction of a target has landed farther from it than the error before it (by
        more than the dead band), every further correction of that target needs
        ``sure_strict`` (:meth:`sure_rule`, ``worse``): the cloud was wrong where it was only
        likely, and more likely-but-unsure corrections walk the joint off (on by default;
        docs/control.md measures it against off).
    assembly_sd_deg : float
        The particles' prior of the assembly: sd of the clearance shift of every stacked joint
        (all but the proximal one) [deg], drawn per particle by the twin's rule (default: the
        validation twins', :data:`~bendmap.twin.noise.REASSEMBLED_NOISE`; 0: the particles
        know no assembly scatter, the loop before; 0..3).
    carry_assembly : bool
        A new trial keeps the particles' assembly shifts as the last trial's readings weighted
        them (the chain is the same assembly in every trial), instead of drawing them from the
        prior again (:class:`~bendmap.control.particles.ParticleChain`).
    score_feed_forward : {"off", "moved", "always"}
        Weigh the feed-forward's own command on the particles before sending it, against the
        candidate paths from the present state (:func:`bendmap.control.vernier.scored_feed_forward`:
        replaced only where the particles find a path likelier to hit): ``"moved"`` once the
        trial has moved (a target reached from the state a previous one left: from above, or
        the next of a sequence; the default, measured in docs/control.md), ``"always"`` also
        from the relaxed start; ``"off"``: the map's feed-forward as it is (the loop before).
    release_cross_cost : float
        From above the target, a path's probability of landing below it (by more than the
        tolerance) is taken off its score times this, and such landings count ``1 + x`` times
        in its expected |error| (``cross_cost`` of :func:`bendmap.control.vernier.best_path`):
        a released joint that lands low may lock there (0: off, the loop before; 0..5).
    """

    tolerance_deg: float = 0.1
    max_commands: int = 8
    settle_samples: int = 5
    window_samples: int = 20
    sensor_sd_deg: float = 0.1
    noise_k: float = 2.0
    ts_max_g: float = 6000.0
    stop_margin_deg: float = 0.0
    overshoot_deg: float = 0.5
    min_step_g: float = 4.0
    frozen_repeats: int = 4
    lattice_particles: int = 48
    dip_units: int = 3
    sure_strict: float = 0.8
    sure_loose: float = 0.5
    sure_loose_by_units: tuple[tuple[int, float], ...] = ((1, 0.25), (3, 0.6))
    sure_reserve: int = 2
    ess_floor: float = 0.25
    tempered_units: int = 1
    strict_after_worse: bool = True
    assembly_sd_deg: float = REASSEMBLED_NOISE.assembly_clearance_sd_deg
    carry_assembly: bool = True
    score_feed_forward: str = "moved"
    release_cross_cost: float = 0.0

    def __post_init__(self) -> None:
        for name, lo, hi in (("max_commands", 1, 100), ("settle_samples", 0, 1000),
                             ("window_samples", 1, 10000), ("frozen_repeats", 0, 1000),
                             ("lattice_particles", 0, 4096), ("dip_units", 0, 3),
                             ("sure_reserve", 0, 100), ("tempered_units", 1, 3)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise DataError(f"ControlSettings.{name} must be an integer in {lo}..{hi}, "
                                f"got {v!r}")
        if self.frozen_repeats == 1:
            raise DataError("ControlSettings.frozen_repeats must be 0 (off) or 2..1000, got 1")
        _check("tolerance_deg", self.tolerance_deg, 1e-6, 2.0)
        _check("sensor_sd_deg", self.sensor_sd_deg, 0.0, 5.0)
        _check("noise_k", self.noise_k, 0.0, 10.0)
        _check("ts_max_g", self.ts_max_g, 1.0, 20000.0)
        _check("stop_margin_deg", self.stop_margin_deg, 0.0, 5.0)
        _check("overshoot_deg", self.overshoot_deg, 0.0, 5.0)
        _check("min_step_g", self.min_step_g, 0.1, 500.0)
        _check("sure_strict", self.sure_strict, 0.0, 1.0)
        _check("sure_loose", self.sure_loose, 0.0, 1.0)
        _check("ess_floor", self.ess_floor, 0.0, 1.0)
        _check("assembly_sd_deg", self.assembly_sd_deg, 0.0, 3.0)
        _check("release_cross_cost", self.release_cross_cost, 0.0, 5.0)
        for name in ("strict_after_worse", "carry_assembly"):
            if not isinstance(getattr(self, name), bool):
                raise DataError(f"ControlSettings.{name} must be true or false, got "
                                f"{getattr(self, name)!r}")
        if self.score_feed_forward not in SCORE_FEED_FORWARD:
            raise DataError(f"ControlSettings.score_feed_forward must be one of "
                            f"{', '.join(SCORE_FEED_FORWARD)}, got {self.score_feed_forward!r}")
        self._check_by_units()

    def _check_by_units(self) -> None:
        pairs = self.sure_loose_by_units
        if not isinstance(pairs, tuple) or not all(
                isinstance(p, tuple) and len(p) == 2 for p in pairs):
            raise DataError("ControlSettings.sure_loose_by_units must be a tuple of "
                            f"(n_units, sure_loose) pairs, got {pairs!r}")
        sizes = [p[0] for p in pairs]
        for n, value in pairs:
            if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 3:
                raise DataError("ControlSettings.sure_loose_by_units: n_units must be an "
                                f"integer in 1..3, got {n!r}")
            if sizes.count(n) > 1:
                raise DataError(f"ControlSettings.sure_loose_by_units: n_units {n} given twice")
            _check(f"sure_loose_by_units[{n}]", value, 0.0, 1.0)

    def sure_loose_for(self, n_units: int) -> float:
        """The loose threshold of an ``n_units`` chain: its ``sure_loose_by_units`` value, else
        ``sure_loose``."""
        return dict(self.sure_loose_by_units).get(n_units, self.sure_loose)

    def ess_floor_for(self, n_units: int) -> float:
        """``ess_floor`` of the particles of an ``n_units`` chain (0, off, below
        ``tempered_units``)."""
        return self.ess_floor if n_units >= self.tempered_units else 0.0

    def sure_from_left(self, left: int, n_units: int = 1) -> float:
        """The weight a correction must be predicted to land closer for, when ``left``
        commands remain after it: ``sure_loose`` (:meth:`sure_loose_for`) while
        ``sure_reserve`` remain to undo a bad one (chains of at least ``tempered_units``),
        ``sure_strict`` near the end of the budget and for smaller chains."""
        loose = left >= self.sure_reserve and n_units >= self.tempered_units
        return self.sure_loose_for(n_units) if loose else self.sure_strict

    def sure_rule(self, commands_sent: int, n_units: int = 1, *, worse: bool = False
                  ) -> Callable[[int], float]:
        """``sure`` of :func:`bendmap.control.vernier.best_path` after ``commands_sent``
        commands of an ``n_units`` chain: the threshold for a path of that many set-points
        (:meth:`sure_from_left`); ``sure_strict`` for every path once a correction of the
        target landed farther (``worse``) where ``strict_after_worse`` is on."""
        if worse and self.strict_after_worse:
            return lambda points: self.sure_strict
        left = self.max_commands - commands_sent
        return lambda points: self.sure_from_left(left - points, n_units)

    @property
    def particle_prior(self) -> NoiseModel:
        """The particles' prior: the twin's default trial scatter and sensor noise, and an
        assembly scatter of ``assembly_sd_deg``."""
        return replace(DEFAULT_NOISE, assembly_clearance_sd_deg=float(self.assembly_sd_deg))

    @property
    def dead_band_deg(self) -> float:
        """The error below which no correction is made [deg]."""
        noise = self.noise_k * self.sensor_sd_deg / math.sqrt(self.window_samples)
        return max(self.tolerance_deg, noise)
