"""The open-loop floor of the multi-section validation: a diagnostic, not a method.

It answers "how close can ANY open-loop command come, in expectation, on this twin?", which the
composed map cannot: per target, a pattern search over the S tensions ``T_s`` (``T_l`` the
grid's) scores every candidate on the validation's own trial twins
(:func:`bendmap.validation.sections.run_section_validation`: the same seeded scatter, the same
protocol, every section's ``T_s`` ramped together from ``T_s = T_l`` relaxed to the command, then
``window_samples`` readings). A candidate's score is the mean abs. section-bend error over
the given trials, the same trials for every candidate (common random numbers). No lab could
search like this. The search is local, so the floor found bounds the best command's error from
above: a better map could gain at least what it shows (``docs/multisection.md``, issue 12's
fifteenth pass).

The trials are batched (:func:`section_bends_from_commands`): one batch of the twin
(:func:`~bendmap.twin.multisection.move_sections`) per number of increments, so every row takes
the increments it takes alone in the validation (a batch takes its increment count from its
largest change). With ``refine_g`` a batch redoes an increment for all its rows when any one
slips, so refined rows are sub-stepped a little more often than alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.robot import RobotDescription
from bendmap.sweeps.table import TENSION_RANGE_G
from bendmap.twin.multisection import (
    SectionJoints,
    joints_from_description,
    move_sections,
    relaxed_state,
)
from bendmap.twin.noise import DEFAULT_NOISE, theta_readings_deg
from bendmap.twin.propagation import PropagationParams
from bendmap.twin.section_robot import TWIN_STEP_G
from bendmap.validation.section_targets import SectionTarget
from bendmap.validation.sections import trial_seed_from_seed

__all__ = ["SectionFloor", "SCALES_G", "N_RANDOM", "MAX_ROUNDS", "MIN_GAIN_DEG",
           "section_bends_from_commands", "errors_from_commands", "floor_from_target"]

#: Move sizes of the pattern search's rounds [gf], largest first.
SCALES_G: tuple[float, ...] = (200.0, 100.0, 50.0, 25.0, 10.0)
#: Random moves per round (normal, standard deviation the round's scale, every section).
N_RANDOM = 4
#: Rounds at one scale at most (a round that improves stays at its scale).
MAX_ROUNDS = 4
#: Gain [deg] a candidate must make on the best to be moved to (not float noise).
MIN_GAIN_DEG = 1e-9


@dataclass(frozen=True)
class SectionFloor:
    """The floor of one target: the start command ``start_ts_g`` (S,) and its mean abs.
    section-bend error over the search's trials ``start_error_deg``, the best command found
    ``ts_g`` (S,) and its ``error_deg`` (never above the start's), and the candidates scored."""

    start_ts_g: tuple[float, ...]
    start_error_deg: float
    ts_g: tuple[float, ...]
    error_deg: float
    n_candidates: int


def _concat_joints(parts: Sequence[SectionJoints]) -> SectionJoints:
    """The robots of ``parts`` in one batch, in order."""
    jsets = []
    for j, js in enumerate(parts[0].jsets):
        arrays = [fl.name for fl in fields(js) if isinstance(getattr(js, fl.name), np.ndarray)]
        per_joint: dict[str, Any] = {
            name: np.concatenate([np.asarray(getattr(p.jsets[j], name)) for p in parts])
            for name in arrays}
        jsets.append(replace(js, **per_joint))
    return SectionJoints(parts[0].layout, tuple(jsets),
                         np.concatenate([p.mu for p in parts]), sum(p.batch for p in parts))


def _trials(desc: RobotDescription, trial_seeds: Sequence[int], n_readings: int
            ) -> tuple[list[SectionJoints], np.ndarray]:
    """Each trial's joints and its readings' noise (N, J) [deg] (the readings of zero angles),
    drawn as :class:`~bendmap.twin.section_robot.MultiSectionTwin` draws them in the validation
    (one draw at construction, the trial's at its ``relax``, then the readings)."""
    prop = PropagationParams()
    zero = np.zeros(sum(desc.units_per_section))
    joints, noise = [], []
    for s in trial_seeds:
        rng = np.random.default_rng(int(s))
        joints_from_description(desc, propagation=prop, noise=DEFAULT_NOISE, rng=rng)
        joints.append(joints_from_description(desc, propagation=prop, noise=DEFAULT_NOISE,
                                              rng=rng))
        noise.append(theta_readings_deg(DEFAULT_NOISE, rng, zero, n_readings))
    return joints, np.array(noise)


def section_bends_from_commands(desc: RobotDescription, tl_g: Sequence[float],
                                ts_g: np.ndarray, trial_seeds: Sequence[int], *,
                                window_samples: int = 20, refine_g: float | None = None
                                ) -> np.ndarray:
    """Measured section bends (Q, N, S) [deg] of every command ``ts_g`` (Q, S) [gf] on every
    trial twin ``trial_seeds`` (N,) (the validation's :class:`MultiSectionTwin` seeds), ``tl_g``
    (S,) [gf]: relaxed at ``T_s = T_l``, ramped in the twin's 2 g increments (``refine_g``:
    refined where a joint slips) to the command, read ``window_samples`` times."""
    s = desc.n_sections
    tl = np.asarray(tl_g, float)
    ts = np.atleast_2d(np.asarray(ts_g, float))
    lo, hi = TENSION_RANGE_G
    if tl.shape != (s,) or ts.ndim != 2 or ts.shape[1] != s:
        raise DataError(f"tl_g {tl.shape} and ts_g {ts.shape}: give one T_l per section and "
                        f"(Q, {s}) commands for a robot of {s} sections")
    for name, v in (("tl_g", tl), ("ts_g", ts)):
        bad = ~np.isfinite(v) | (v < lo) | (v > hi)
        if bad.any():
            raise DataError(f"{name}={float(v[bad][0])!r} is outside {lo:g}..{hi:g} g")
    if not trial_seeds:
        raise DataError("trial_seeds: give at least one trial seed")
    if int(window_samples) < 1:
        raise DataError(f"window_samples must be >= 1, got {window_samples!r}")
    joints, noise = _trials(desc, trial_seeds, int(window_samples))
    n = len(joints)
    starts = np.cumsum((0,) + desc.units_per_section)[:-1]
    out = np.empty((len(ts), n, s))
    k = np.maximum(1, np.ceil(np.max(np.abs(ts - tl), axis=1) / TWIN_STEP_G)).astype(int)
    for kk in np.unique(k):
        q = np.flatnonzero(k == kk)
        batch = _concat_joints([joints[i] for _ in q for i in range(n)])
        rest = np.broadcast_to(np.stack([tl, tl], axis=1), (batch.batch, s, 2))
        state = relaxed_state(batch, rest)
        act = np.stack([np.broadcast_to(tl, (len(q), s)), ts[q]], axis=2)
        state = move_sections(batch, state, np.repeat(act, n, axis=0), step_g=TWIN_STEP_G,
                              refine_g=refine_g)
        theta = state.theta_deg + np.tile(noise, (len(q), 1))
        out[q] = np.add.reduceat(theta, starts, axis=1).reshape(len(q), n, s)
    return out


def errors_from_commands(desc: RobotDescription, target: SectionTarget, ts_g: np.ndarray,
                         trial_seeds: Sequence[int], *, refine_g: float | None = None
                         ) -> np.ndarray:
    """Abs. section-bend errors (Q, N, S) [deg] of the commands ``ts_g`` (Q, S) for
    ``target`` on the trials ``trial_seeds`` (:func:`section_bends_from_commands`)."""
    bend = np.asarray(target.section_bend_deg, float)
    return np.abs(section_bends_from_commands(desc, target.tl_g, ts_g, trial_seeds,
                                              refine_g=refine_g) - bend)


def floor_from_target(desc: RobotDescription, target: SectionTarget, start_ts_g: Sequence[float],
                      search_seeds: Sequence[int], target_index: int, *,
                      scales_g: Sequence[float] = SCALES_G, n_random: int = N_RANDOM,
                      max_rounds: int = MAX_ROUNDS, rng_seed: int = 0) -> SectionFloor:
    """The best open-loop command of ``target`` (the ``target_index``-th of its grid, which
    seeds the trials as the validation does: :func:`trial_seed_from_seed` of every
    ``search_seeds``) by a pattern search from ``start_ts_g`` (S,): at each scale of
    ``scales_g`` [gf], rounds of the moves +-scale along every section's ``T_s`` and
    ``n_random`` normal moves (clipped to the tensions' range), every candidate scored by its
    mean abs. section-bend error over the trials; a round that improves on the best (by more
    than :data:`MIN_GAIN_DEG`) moves to it and is repeated (at most ``max_rounds`` at a
    scale), else the search goes on at the next scale."""
    s = desc.n_sections
    x = np.asarray(start_ts_g, float)
    if x.shape != (s,) or len(target.tl_g) != s:
        raise DataError(f"start_ts_g {x.shape} and a target of {len(target.tl_g)} sections for a "
                        f"robot of {s}")
    if any(v <= 0 for v in scales_g) or int(n_random) < 0 or int(max_rounds) < 1:
        raise DataError(f"scales_g {list(scales_g)} must be > 0, n_random >= 0 and "
                        "max_rounds >= 1")
    seeds = [trial_seed_from_seed(v, target_index) for v in search_seeds]
    lo, hi = TENSION_RANGE_G
    rng = np.random.default_rng(rng_seed)

    def score(c: np.ndarray) -> np.ndarray:
        return errors_from_commands(desc, target, c, seeds).mean(axis=(1, 2))

    start_err = float(score(x[None])[0])
    best, n_cand = start_err, 1
    for scale in scales_g:
        for _ in range(int(max_rounds)):
            moves = np.vstack([scale * np.eye(s), -scale * np.eye(s),
                               rng.normal(0.0, scale, (int(n_random), s))])
            cands = np.clip(x + moves, lo, hi)
            c = score(cands)
            n_cand += len(cands)
            i = int(np.argmin(c))
            if not c[i] < best - MIN_GAIN_DEG:
                break
            x, best = cands[i], float(c[i])
    return SectionFloor(tuple(map(float, start_ts_g)), start_err, tuple(x.tolist()), best,
                        n_cand)
