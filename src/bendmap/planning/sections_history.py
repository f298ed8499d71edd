"""``sections-history``: a multi-section plan that predicts every step from the robot's history.

The map-only planners (:mod:`bendmap.planning.sections_ftl`) score each step's tensions by the
composed bending forward, as if the robot came to them from rest. A robot with joint friction
does not: a joint bent at an earlier step (or earlier inside the same ramp, at a lower normal
force) stays bent until its releasing branch is reached. This planner predicts each step with the
history-aware forward of :mod:`bendmap.statics.section_release` (the play operator between the
bending and releasing branches, followed along the straight ramp from the previous command, as the
robot is driven), from the angles it predicted at the step before: it uses the map and its own
commanded history, never the robot.

Per step (``approach="relax-insert"``, the default: every section is first brought to rest at
the previous step's depth, before the robot advances, and that ramp is predicted too;
``"relax"``: the same at the new depth, the newly outside joint free while the previous
tensions come down; ``"direct"``: straight from the previous command): candidates are the
``sections-ftl`` solution of the step (the seed, its whole schedule planned first), the
previous command, points between the two, and axis and random moves around the best so far
(four rounds: 400, 200, 100, 40 g); each is scored by its predicted angles' ``rss_mm`` (one
batched forward call per round). The plan's angles are the predicted ones;
``plan.info["approach"]`` says how it is to be executed.
"""

from __future__ import annotations

import time

import numpy as np

from bendmap.errors import DataError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.scoring import rss_from_outside_theta
from bendmap.planning.sections_ftl import bounds_of_steps, sections_ftl_planner
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    TENSION_LIMIT_G,
    SectionsStep,
    sections_insertion_steps,
    sections_plan_step,
    unit_of,
)
from bendmap.planning.sections_result import SectionsPlan
from bendmap.robot import RobotDescription
from bendmap.statics.section_release import SectionsRelease, theta_after_ramp

__all__ = ["sections_history_planner", "predicted_theta_from_plan",
           "predicted_theta_from_schedule", "HISTORY_APPROACHES"]

#: The approaches the planner can predict (``verify_sections_plan``'s, less ``auto``).
HISTORY_APPROACHES = ("direct", "relax", "relax-insert")
_BLEND = (0.25, 0.5, 0.75)
_SCALES_G = (400.0, 200.0, 100.0, 40.0)
_N_RANDOM = 24


def _check_release(smap: object) -> SectionsRelease:
    if not isinstance(smap, SectionsRelease):
        raise DataError("the history-aware planner needs releasing branches (a SectionsRelease: "
                        "load_sections_release of a schema-2 map file, or bendmap plan "
                        "--sections without MAP.json)")
    return smap


def _predict(rel: SectionsRelease, n_free: int, prev_x: np.ndarray, theta: np.ndarray,
             cands: np.ndarray, n_sub: int) -> np.ndarray:
    """Predicted angles (Q, J) [deg] after ramping from ``prev_x`` (2 S,) with angles ``theta``
    (J,) to each candidate (Q, 2 S) [gf], the distal ``n_free`` joints free; NaN rows where
    the map has no answer at the end."""
    s = len(prev_x) // 2
    return theta_after_ramp(rel, prev_x[:s], prev_x[s:], theta, cands[:, :s], cands[:, s:],
                            n_sub, n_free)


def _approach(rel: SectionsRelease, approach: str, n_before: int, n_free: int,
              prev_x: np.ndarray, theta: np.ndarray, n_sub: int
              ) -> tuple[np.ndarray, np.ndarray]:
    """The tensions (2 S,) and predicted angles (J,) from which a step's command is ramped:
    unchanged for ``direct``; after relaxing every section (``T_s = T_l = REST_TL_G``) at
    this step's depth for ``relax``, at the previous step's (``n_before`` joints free, before
    the robot advances) for ``relax-insert``."""
    if approach == "direct":
        return prev_x, theta
    rest = np.full(len(prev_x), REST_TL_G)
    n = n_before if approach == "relax-insert" else n_free
    return rest, np.nan_to_num(_predict(rel, n, prev_x, theta, rest[None], n_sub)[0])


def _cost(st: SectionsStep, theta: np.ndarray, desc: RobotDescription) -> np.ndarray:
    """``rss_mm`` (Q,) of angles (Q, J); inf where an outside joint is NaN."""
    out = theta[:, :st.n_outside]
    bad = ~np.isfinite(out).all(axis=1)
    rss = rss_from_outside_theta(np.nan_to_num(out), st.insertion, unit=unit_of(desc))
    return np.where(bad, np.inf, rss)


def pattern_moves(x: np.ndarray, free: np.ndarray, scale: float, n_random: int,
                  rng: np.random.Generator) -> np.ndarray:
    """Moves around ``x`` (2 S,): +-``scale`` along each ``free`` coordinate, then
    ``n_random`` normal moves of standard deviation ``scale`` in the free coordinates
    (2 len(free) + n_random, 2 S) [gf], unclipped."""
    axis = np.zeros((2 * len(free), len(x)))
    axis[np.arange(len(free)), free] = scale
    axis[len(free) + np.arange(len(free)), free] = -scale
    noise = np.zeros((n_random, len(x)))
    noise[:, free] = rng.normal(0.0, scale, (n_random, len(free)))
    return x + np.vstack([axis, noise])


def _step(rel: SectionsRelease, st: SectionsStep, desc: RobotDescription, prev_x: np.ndarray,
          theta: np.ndarray, seed_x: np.ndarray, lo: np.ndarray, hi: np.ndarray,
          rng: np.random.Generator, n_sub: int,
          shifted: tuple[SectionsRelease, ...] = ()) -> tuple[np.ndarray, np.ndarray]:
    """The best command (2 S,) of one step and its predicted angles (J,); with ``shifted``
    maps, each candidate's cost is the mean over ``rel`` and them."""
    base = [seed_x, prev_x] + [prev_x + a * (seed_x - prev_x) for a in _BLEND]
    cands = np.clip(np.vstack(base), lo, hi)
    free = np.flatnonzero(hi - lo > 1e-9)
    best_x, best_th, best_c = prev_x, theta, np.inf
    for scale in (None,) + _SCALES_G:
        if scale is not None:
            cands = np.clip(pattern_moves(best_x, free, scale, _N_RANDOM, rng), lo, hi)
        th = _predict(rel, st.n_outside, prev_x, theta, cands, n_sub)
        c = _cost(st, th, desc)
        for other in shifted:
            c = c + _cost(st, _predict(other, st.n_outside, prev_x, theta, cands, n_sub), desc)
        c = c / (1 + len(shifted))
        i = int(np.argmin(c))
        if c[i] < best_c:
            best_x, best_th, best_c = cands[i], th[i], float(c[i])
    return best_x, best_th


def predicted_theta_from_plan(rel: SectionsRelease, steps: tuple[SectionsStep, ...],
                              tensions_g: np.ndarray, approach: str = "direct",
                              n_sub: int = 8) -> np.ndarray:
    """The history-aware prediction (K, J) [deg] of a whole schedule ``tensions_g`` (K, 2 S)
    [gf] driven step after step from the relaxed robot with ``approach`` (``direct``,
    ``relax`` or ``relax-insert``, as :func:`~bendmap.planning.sections_verify.
    verify_sections_plan` executes it); the steps with no unit outside are not predicted
    (their angles are 0)."""
    _check_approach(approach, "predicted_theta_from_plan")
    n_j = len(steps[0].outside)
    prev = np.full(tensions_g.shape[1], REST_TL_G)
    theta = np.zeros(n_j)
    out = np.zeros((len(steps), n_j))
    n_before = 0
    for k, st in enumerate(steps):
        if st.n_outside:
            prev, theta = _approach(rel, approach, n_before, st.n_outside, prev, theta, n_sub)
            out[k] = theta = np.nan_to_num(_predict(rel, st.n_outside, prev, theta,
                                                    tensions_g[k][None], n_sub)[0])
        prev, n_before = tensions_g[k], st.n_outside
    return out


def predicted_theta_from_schedule(rel: SectionsRelease, steps: tuple[SectionsStep, ...],
                                  tensions_g: np.ndarray, n_sub: int = 8) -> np.ndarray:
    """:func:`predicted_theta_from_plan` with ``approach="direct"``."""
    return predicted_theta_from_plan(rel, steps, tensions_g, "direct", n_sub)


def _check_approach(approach: str, name: str) -> None:
    if approach not in HISTORY_APPROACHES:
        raise DataError(f"unknown approach {approach!r} for {name}; valid: "
                        f"{', '.join(HISTORY_APPROACHES)}")


def sections_history_planner(path: ReferencePath, smap: object, desc: RobotDescription, *,
                             step_mm: float | None = None,
                             tension_limit_g: float = TENSION_LIMIT_G, n_sub: int = 8,
                             approach: str = "relax-insert", seed: int = 0,
                             onset_shift: float = 0.0, shift_from_sections: int = 3,
                             shift_sides: str = "both",
                             name: str = "sections-history") -> SectionsPlan:
    """Plan step after step on the history-aware forward (module docstring); ``smap`` is a
    :class:`~bendmap.statics.section_release.SectionsRelease` of ``desc``.

    ``onset_shift`` > 0 (opt-in, default 0): at the steps with at least
    ``shift_from_sections`` sections out, every candidate is also predicted with every joint
    slipping earlier and later (``SectionsRelease(onset_shift=+-s)``) and scored by the mean
    of the three (a command whose joints sit at the map's onset edges scores worse);
    ``shift_sides="earlier"``: only the map whose joints slip earlier, the mean of the two."""
    start = time.perf_counter()
    rel = _check_release(smap)
    _check_approach(approach, name)
    if not 0.0 <= onset_shift < 0.5:
        raise DataError(f"onset_shift={onset_shift!r} is outside 0..0.5")
    sides = {"both": (onset_shift, -onset_shift), "earlier": (onset_shift,)}
    if shift_sides not in sides:
        raise DataError(f"unknown shift_sides {shift_sides!r}; valid: {', '.join(sides)}")
    shifted = () if not onset_shift else tuple(
        SectionsRelease(rel.smap, rel.branches, s) for s in sides[shift_sides])
    seed_plan = sections_ftl_planner(path, rel.smap, desc, step_mm=step_mm,
                                     tension_limit_g=tension_limit_g, seed=seed)
    steps = sections_insertion_steps(path, desc, step_mm=step_mm)
    s = desc.n_sections
    lo, hi = bounds_of_steps(desc, steps, min(tension_limit_g, TENSION_LIMIT_G))
    rng = np.random.default_rng(seed)
    unit = unit_of(desc)
    prev = np.full(2 * s, REST_TL_G)
    theta = np.zeros(len(steps[0].outside))
    rows = []
    n_before = 0
    for k, (st, ps) in enumerate(zip(steps, seed_plan.steps, strict=True)):
        seed_x = np.array(ps.tl_g + ps.ts_g)
        if st.n_outside:
            prev, theta = _approach(rel, approach, n_before, st.n_outside, prev, theta, n_sub)
            deep = shifted if st.n_active >= shift_from_sections else ()
            prev, theta = _step(rel, st, desc, prev, theta, seed_x, lo[k], hi[k], rng, n_sub,
                                deep)
        else:
            prev = seed_x
        n_before = st.n_outside
        rows.append(sections_plan_step(rel.smap, st, prev[:s], prev[s:], unit, theta))
    info: dict[str, float | str] = {"tension_limit_g": tension_limit_g, "prediction": "history",
                                    "n_sub": float(n_sub), "approach": approach}
    if onset_shift:
        info["onset_shift"] = float(onset_shift)
        info["shift_sides"] = shift_sides
    return SectionsPlan(name, desc.unit_names, tuple(rows), time.perf_counter() - start, info)
