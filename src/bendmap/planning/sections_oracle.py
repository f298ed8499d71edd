"""A twin-in-the-loop floor for multi-section plans: a diagnostic, not a planner.

It answers "how close can ANY open-loop tension schedule come on this twin?", which the map-only
and history-aware planners cannot: it scores its candidates on copies of the verification twin
itself (:func:`bendmap.planning.sections_verify.twin_joints`, the same joints and tendon
friction draw, with its state). No lab robot can be searched like this. The search is local, so
its figure is an upper estimate of the true floor: a better map or planner could gain at least
what it shows over a plan's reached figure (more if a better search finds a lower floor).

Per step, from the state the chosen schedule left (``variant="history"``; executed
``relax-insert``: every section relaxed at the previous depth, the robot advanced, a straight ramp
to the command), or from the relaxed straight robot at the step's depth (``variant="rest"``, no
history: each step's own best shape), a pattern search over the active sections' tensions: the
start plan's command, the previous chosen command and points between them, then rounds of axis
and random moves (``SCALES_G``) around the best, every round one batched twin ramp over all its
candidates. A batched ramp takes the largest candidate's increments for all (and is never refined:
``refine_g`` would redo an increment for every candidate whenever any one of them slips), so the
best few are re-run alone with the verifier's increments (and its ``refine_g``) before one is
chosen; the chosen state is carried on,
so ``history``'s figures are exactly :func:`verify_sections_plan` of its schedule with
``relax-insert`` (tested). The start plan's command is always among the re-run ones, so every
``rest`` or ``static`` step is at most the start plan's from rest; a ``history`` schedule whose mean is above
the start plan's reached is replaced by the start plan (``fell_back``).

``variant="global"`` (opt-in, issue 13's "is 1.5x reachable?"): ``history`` with a global
search added at every step, from the same carried state: ``n_global`` scrambled Sobol commands
over the step's whole tension box (and, when given, ``extra_g``: e.g. the map's global floor,
:mod:`bendmap.planning.sections_map_floor`) scored in one batched twin ramp, a second pattern
search started from the best of them, and the best few of each re-run alone with the verifier's
increments beside the local search's; the best re-run is kept. Per step its candidates are a
superset of the local search's, but a better step leaves another state, so the ``history``
floor is computed too and kept when it is lower (``fell_back``; ``local_mean_rss_mm``): the
``global`` floor is never above the ``history`` floor, and is exactly what
:func:`verify_sections_plan` reaches with its schedule.

``beam`` (opt-in, ``history`` and ``global``): instead of the greedy choice, the ``beam``
schedules of lowest summed score so far are carried from step to step, each extended by its
re-run commands (the chosen one and the others), so greediness is not what holds a floor up.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError
from bendmap.planning.paths import ReferencePath
from bendmap.planning.sections_ftl import bounds_of_steps
from bendmap.planning.sections_insertion import (
    REST_TL_G,
    TENSION_LIMIT_G,
    SectionsStep,
    unit_of,
)
from bendmap.planning.sections_oracle_step import OracleTwin, scores, step_runs
from bendmap.planning.sections_result import SectionsPlan
from bendmap.planning.sections_verify import (
    VERIFY_REFINE_G,
    VERIFY_STEP_G,
    steps_of_plan,
    verify_sections_plan,
)
from bendmap.robot import RobotDescription
from bendmap.twin.multisection import SectionState, move_sections, relaxed_state

__all__ = ["OracleFloor", "floor_from_plan", "ORACLE_VARIANTS", "SCALES_G",
           "N_GLOBAL"]

#: ``history``: each step from the state the chosen schedule left; ``rest``: from rest;
#: ``static``: from rest, the search also started from ``N_SOBOL`` points spread over the box.
#: ``global``: ``history`` plus a Sobol search over the whole box at every step (docstring).
ORACLE_VARIANTS = ("history", "rest", "static", "global")
#: Scrambled Sobol starts of the ``static`` variant, per step.
N_SOBOL = 64
#: Scrambled Sobol commands of the ``global`` variant, per step.
N_GLOBAL = 512
#: Move sizes of the pattern search's rounds [gf].
SCALES_G = (400.0, 200.0, 100.0, 50.0, 25.0)
_MAX_BEAM = 8


@dataclass(frozen=True)
class OracleFloor:
    """The floor of one plan on one path.

    ``tensions_g`` (K, 2 S) the chosen schedule (``T_l`` then ``T_s``, distal first), ``rss_mm``
    (K,) the twin's score per step, ``mean_rss_mm`` over the steps with a unit outside, and the
    start plan's ``start_rss_mm`` (K,) and ``start_mean_rss_mm`` (reached with
    ``relax-insert`` for ``history``, each step from rest for ``rest``); NaN with no unit out.
    ``global`` also gives the ``history`` floor's mean (``local_mean_rss_mm``; NaN otherwise)
    and its Sobol count per step (``n_global``); ``beam`` the schedules carried per step.
    """

    variant: str
    tensions_g: np.ndarray
    rss_mm: np.ndarray
    mean_rss_mm: float
    start_rss_mm: np.ndarray
    start_mean_rss_mm: float
    fell_back: bool
    n_ramps: int
    local_mean_rss_mm: float = float("nan")
    n_global: int = 0
    beam: int = 1


@dataclass
class _Member:
    """One schedule of the beam: its commands and scores so far, state and summed score."""

    xs: np.ndarray
    rss: np.ndarray
    state: SectionState
    total: float


def _floor_steps(twin: OracleTwin, steps: tuple[SectionsStep, ...], x0: np.ndarray,
                 variant: str, seed: int, scales_g: tuple[float, ...], n_spread: int,
                 n_global: int = 0, extra_g: np.ndarray | None = None, beam: int = 1
                 ) -> tuple[np.ndarray, np.ndarray]:
    """The chosen schedule (K, 2 S) and its twin scores (K,) (NaN with no unit outside); with
    ``beam`` > 1 the ``beam`` schedules of lowest summed score are carried from step to step
    (each member's re-run commands are its candidates) and the lowest at the end is chosen."""
    s = twin.desc.n_sections
    lo, hi = bounds_of_steps(twin.desc, steps, TENSION_LIMIT_G)
    rng = np.random.default_rng(seed)
    rest = np.full((1, s, 2), REST_TL_G)
    members = [_Member(x0.copy(), np.full(len(steps), np.nan),
                       relaxed_state(twin.one, rest, ~steps[0].outside[None]), 0.0)]
    before = ~steps[0].outside
    for k, st in enumerate(steps):
        grown: list[_Member] = []
        seen: set[bytes] = set()
        for m in members:
            x_prev = m.xs[k - 1] if k else np.full(2 * s, REST_TL_G)
            if variant in ("rest", "static"):
                start = relaxed_state(twin.one, rest, ~st.outside[None])
            else:
                start = move_sections(twin.one, m.state, rest, step_g=twin.step_g,
                                      clamp=before[None], refine_g=twin.refine_g)
            if not st.n_outside:
                m.state = twin.ramp(start, x0[k][None], ~st.outside)
                grown.append(m)
                continue
            runs = step_runs(twin, st, start, x0[k], x_prev, lo[k], hi[k], rng, scales_g,
                         n_spread if variant == "static" else 0,
                         n_global if variant == "global" else -1,
                         None if extra_g is None else extra_g[:, k])
            for x, state, c in runs[:beam]:
                xs = m.xs.copy()
                xs[k] = x
                key = np.round(xs[:k + 1], 6).tobytes()
                if key in seen:
                    continue
                seen.add(key)
                rss = m.rss.copy()
                rss[k] = c
                grown.append(_Member(xs, rss, state, m.total + c))
        members = sorted(grown, key=lambda m: m.total)[:beam] if beam > 1 else grown[:1]
        before = ~st.outside
    return members[0].xs, members[0].rss


def _from_rest(twin: OracleTwin, steps: tuple[SectionsStep, ...], x: np.ndarray) -> np.ndarray:
    """Each step's command ramped from the relaxed robot at its depth, alone (K,)."""
    rest = np.full((1, twin.desc.n_sections, 2), REST_TL_G)
    unit = unit_of(twin.desc)
    out = np.full(len(steps), np.nan)
    for k, st in enumerate(steps):
        if st.n_outside:
            start = relaxed_state(twin.one, rest, ~st.outside[None])
            out[k] = scores(st, twin.ramp(start, x[k][None], ~st.outside), unit)[0]
    return out


def floor_from_plan(plan: SectionsPlan, path: ReferencePath, desc: RobotDescription, *,
                    variant: str = "history", step_mm: float | None = None, seed: int = 0,
                    step_g: float = VERIFY_STEP_G, scales_g: tuple[float, ...] = SCALES_G,
                    n_spread: int = N_SOBOL, refine_g: float | None = VERIFY_REFINE_G,
                    n_global: int = N_GLOBAL, extra_g: np.ndarray | None = None,
                    beam: int = 1) -> tuple[OracleFloor, SectionsPlan]:
    """The twin-in-the-loop floor started from ``plan`` (module docstring) and its schedule as
    a plan (for ``history`` and ``global`` verified ``relax-insert``: ``reached`` filled in);
    ``scales_g`` the search's move sizes, one batched round each [gf]; ``n_spread`` the
    ``static`` variant's spread starts per step; ``n_global`` the ``global`` variant's Sobol
    commands per step and ``extra_g`` (C, K, 2 S) or (K, 2 S) more commands it scores per step
    (e.g. the map floor's tensions); ``beam`` (``history``, ``global``) the schedules carried
    from step to step (1: greedy); ``step_g``, ``refine_g`` the verifier's increments
    (:func:`verify_sections_plan`)."""
    if variant not in ORACLE_VARIANTS:
        raise DataError(f"unknown oracle variant {variant!r}; valid: {', '.join(ORACLE_VARIANTS)}")
    if int(n_global) < 0:
        raise DataError(f"n_global={n_global!r} must be >= 0")
    if not 1 <= int(beam) <= _MAX_BEAM or (int(beam) > 1 and variant in ("rest", "static")):
        raise DataError(f"beam={beam!r} must be in 1..{_MAX_BEAM}, and 1 for the variants "
                        "without history (rest, static)")
    steps = steps_of_plan(plan, path, desc, step_mm)
    extra = None if extra_g is None else np.array(extra_g, float, ndmin=3)
    if extra is not None and extra.shape[1:] != (len(steps), 2 * desc.n_sections):
        raise DataError(f"extra_g has shape {np.asarray(extra_g).shape}; expected (C, "
                        f"{len(steps)}, {2 * desc.n_sections}) or ({len(steps)}, "
                        f"{2 * desc.n_sections}) (steps, T_l then T_s of every section)")
    twin = OracleTwin(desc, seed, step_g, refine_g)
    x0 = np.array([p.tl_g + p.ts_g for p in plan.steps], float)
    xs, rss = _floor_steps(twin, steps, x0, variant, seed, tuple(scales_g),
                           int(n_spread), int(n_global), extra, int(beam))
    out = np.array([st.n_outside > 0 for st in steps])
    local_mean = float("nan")
    if variant == "global":
        local, local_plan = floor_from_plan(plan, path, desc, variant="history",
                                            step_mm=step_mm, seed=seed, step_g=step_g,
                                            scales_g=scales_g, refine_g=refine_g)
        local_mean = local.mean_rss_mm
        if float(np.mean(rss[out])) > local_mean:
            floor = dataclasses.replace(local, variant=variant, fell_back=True,
                                        n_ramps=local.n_ramps + twin.n_ramps,
                                        local_mean_rss_mm=local_mean, n_global=int(n_global),
                                        beam=int(beam))
            # the history floor's plan is already verified relax-insert: relabelled only
            return floor, dataclasses.replace(local_plan, planner=f"oracle-{variant}",
                                              info={**local_plan.info, "oracle": variant})
        twin.n_ramps += local.n_ramps
        start_rss = local.start_rss_mm  # the start plan verified relax-insert, as below
    elif variant == "history":
        ref = verify_sections_plan(plan, path, desc, step_mm=step_mm, seed=seed, step_g=step_g,
                                   approach="relax-insert", refine_g=refine_g)
        start_rss = np.array([p.reached.rss_mm if p.reached and o else np.nan
                              for p, o in zip(ref.steps, out, strict=True)])
    else:
        start_rss = _from_rest(twin, steps, x0)
    start_mean = float(np.mean(start_rss[out]))
    fell_back = variant in ("history", "global") and float(np.mean(rss[out])) > start_mean
    if fell_back:
        xs, rss = x0, start_rss
    floor = OracleFloor(variant, xs, rss, float(np.mean(rss[out])), start_rss, start_mean,
                        fell_back, twin.n_ramps, local_mean,
                        int(n_global) if variant == "global" else 0, int(beam))
    return floor, _as_plan(plan, steps, xs, rss, variant, path, desc, step_mm, seed, step_g,
                           refine_g)


def _as_plan(plan: SectionsPlan, steps: tuple[SectionsStep, ...], xs: np.ndarray,
             rss: np.ndarray, variant: str, path: ReferencePath, desc: RobotDescription,
             step_mm: float | None, seed: int, step_g: float, refine_g: float | None
             ) -> SectionsPlan:
    """The schedule as a plan; its planned angles are the start plan's (the oracle has no map)."""
    s = desc.n_sections
    rows = tuple(dataclasses.replace(p, tl_g=tuple(x[:s].tolist()), ts_g=tuple(x[s:].tolist()),
                                     reached=None) for p, x in zip(plan.steps, xs, strict=True))
    info: dict[str, float | str] = {"oracle": variant, "start": plan.planner,
                                    "approach": "relax-insert"}
    out = dataclasses.replace(plan, planner=f"oracle-{variant}", steps=rows, info=info)
    if variant in ("history", "global"):
        return verify_sections_plan(out, path, desc, step_mm=step_mm, seed=seed, step_g=step_g,
                                    approach="relax-insert", refine_g=refine_g)
    return out

