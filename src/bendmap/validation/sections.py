"""Validation of multi-section statics on the multi-section twin (``docs/multisection.md``).

For every target of a grid (a bend of every section and a T_l per section) and each method:

1. compute T_s of every section: ``composed`` solves all sections together with the composed
   map (:meth:`bendmap.statics.sections.SectionsMap.ts_from_section_bend`, the coupling through
   the pass-through loads and the tension propagation included; given the map's releasing
   branches, ``release=``, it commands from rest with the ramp-aware prediction of
   :func:`bendmap.statics.section_commander.command_from_state` instead); ``isolated`` uses each
   section's own map alone (a one-section map without propagation), which is what one would do
   with the paper's maps as they are;
2. a fresh :class:`~bendmap.twin.section_robot.MultiSectionTwin` (seeded per target, the same
   seed for both methods; trial scatter, tendon-friction scatter and sensor noise on): every
   section at ``T_s = T_l``, relaxed, then T_s of every section moved slowly to the computed
   values, together;
3. measure every unit (averaged over ``window_samples`` readings) and record every section's
   bend (the sum of its units' angles), its absolute and percentage error.

Targets a method cannot command are recorded with the reason and left out of the averages;
with ``closest=True`` they are commanded at the best T_s the method found (the inverse's
``closest``, or the commander's best route), recorded with status ``closest`` and counted in
the averages: every target then weighs in, reached or not.
The target grid is in :mod:`bendmap.validation.section_targets`; the maps are calibrated once
per robot from simulated sweeps (:mod:`bendmap.validation.section_calibration`, cached within a
run). Files and tables: :mod:`bendmap.validation.section_io`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bendmap.errors import DataError, InfeasibleError
from bendmap.robot import RobotDescription, default_robot
from bendmap.statics.section_commander import SectionsState, command_from_state
from bendmap.statics.section_release import SectionsRelease
from bendmap.statics.sections import SectionsMap
from bendmap.validation.section_targets import SectionTarget, targets_for_robot

__all__ = ["SECTION_METHODS", "SectionValidationRow", "SectionValidationResult", "ts_for_target",
           "run_section_validation", "check_section_method", "SOLVE_TOL_DEG", "RAMP_SUB_STEPS",
           "COMMANDED", "TRIAL_REFINE_G", "trial_seed_from_seed"]

#: Methods accepted by ``bendmap validate --sections S --method``.
SECTION_METHODS: tuple[str, ...] = ("composed", "isolated")
#: Residual of the composed inverse accepted as reached [deg]: the maps jump where a unit
#: passes its onset, so an exact 1e-5 deg is not always on the branch; 0.05 deg is far below
#: the twin's sensor noise.
SOLVE_TOL_DEG = 0.05
#: Sub-steps of the ramp from rest the ramp-aware commander predicts along (``release=``).
RAMP_SUB_STEPS = 8
#: Row statuses the averages count: commanded as solved, or at the best T_s found.
COMMANDED: tuple[str, ...] = ("ok", "closest")
#: Sub-increment [gf] of the trial twin's increments in which a joint slips
#: (``MultiSectionTwin(refine_g=)``; None: its plain 2 g increments).
TRIAL_REFINE_G: float | None = None


def check_section_method(method: str) -> str:
    """Validate a section-validation method name and return it."""
    if method not in SECTION_METHODS:
        raise DataError(f"unknown method {method!r} for a multi-section robot; valid: "
                        f"{', '.join(SECTION_METHODS)}")
    return method


@dataclass(frozen=True)
class SectionValidationRow:
    """One section of one target: commanded tensions, target and measured bend [deg]."""

    target: int
    section: int
    tl_g: float
    ts_g: float
    bend_target_deg: float
    bend_measured_deg: float
    abs_error_deg: float
    pct_error: float
    status: str = "ok"


@dataclass(frozen=True)
class SectionValidationResult:
    """Every row of one method on one robot, with the run's settings in ``meta``."""

    n_sections: int
    method: str
    robot: str
    rows: tuple[SectionValidationRow, ...]
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        check_section_method(self.method)
        object.__setattr__(self, "rows", tuple(self.rows))
        object.__setattr__(self, "meta", dict(self.meta))

    def summary(self, section: int | None = None) -> dict[str, Any]:
        """Mean and std (ddof = 1) of the absolute and % errors of the commanded rows
        (:data:`COMMANDED`; of one ``section``, 1 = distal, or of all), and the counts:
        ``n_points`` commanded, of which ``n_closest`` refused targets commanded at their
        closest T_s (``closest=True``), and ``n_not_commanded``."""
        rows = [r for r in self.rows if section is None or r.section == section]
        ok = [r for r in rows if r.status in COMMANDED]
        a = np.array([r.abs_error_deg for r in ok])
        p = np.array([r.pct_error for r in ok])

        def stat(x: np.ndarray, f: Any) -> float:
            return float(f(x)) if len(x) > (1 if f is _std else 0) else float("nan")

        return {"mean_abs_error_deg": stat(a, np.mean), "std_abs_error_deg": stat(a, _std),
                "max_abs_error_deg": stat(a, np.max), "mean_pct_error": stat(p, np.mean),
                "std_pct_error": stat(p, _std), "n_points": len(ok),
                "n_closest": sum(r.status == "closest" for r in ok),
                "n_not_commanded": len(rows) - len(ok)}

    def section_summaries(self) -> dict[str, dict[str, Any]]:
        """``{"s1": summary, ...}`` distal first."""
        return {f"s{j}": self.summary(j) for j in range(1, self.n_sections + 1)}


def _std(x: np.ndarray) -> float:
    return float(np.std(x, ddof=1))


def ts_for_target(smap: SectionsMap, method: str, target: SectionTarget,
                  release: SectionsRelease | None = None, stuck_tendons: bool = False
                  ) -> np.ndarray:
    """T_s of every section [gf] for ``target`` by ``method`` (InfeasibleError if none);
    ``composed`` with ``release`` (``smap`` with its releasing branches): the ramp-aware
    command from rest (every section at ``T_s = T_l``, straight), ``stuck_tendons``: its
    prediction with the tendons' stuck tensions along the ramp."""
    check_section_method(method)
    bend, tl = np.array(target.section_bend_deg), np.array(target.tl_g)
    if len(bend) != smap.n_sections:
        raise DataError(f"target of {len(bend)} sections for a map of {smap.n_sections}")
    if method == "composed" and release is not None:
        if release.smap is not smap:
            raise DataError("release: the releasing branches belong to another map")
        rest = SectionsState(tuple(tl), tuple(tl), (0.0,) * release.n_joints)
        cmd = command_from_state(release, rest, bend, tl, n_sub=RAMP_SUB_STEPS,
                                 stuck_tendons=stuck_tendons)
        return np.array(cmd.ts_g)
    if method == "composed":
        return smap.ts_from_section_bend(bend, tl, tol_deg=SOLVE_TOL_DEG)
    return np.array([SectionsMap((m,), (a,), 0.0).ts_from_section_bend(
        bend[j:j + 1], tl[j:j + 1], tol_deg=SOLVE_TOL_DEG)[0]
        for j, (m, a) in enumerate(zip(smap.section_maps, smap.arm_mm, strict=True))])


def _refused(exc: InfeasibleError, n: int, closest: bool) -> tuple[np.ndarray, str]:
    """T_s and status of a refused target: NaN and the reason, or with ``closest`` the best
    T_s the method found when it holds one finite value per section (``isolated`` refuses
    section by section, its ``closest`` holds one section's: it stays refused)."""
    ts = np.asarray((exc.closest or {}).get("ts_g", []), float).ravel()
    if closest and ts.shape == (n,) and np.isfinite(ts).all():
        return ts, "closest"
    return np.full(n, np.nan), exc.reason


def trial_seed_from_seed(seed: int, index: int) -> int:
    """The seed of the trial twin of the ``index``-th target of a run of ``seed``."""
    return int(np.random.SeedSequence([int(seed), int(index)]).generate_state(1)[0])


def run_section_validation(smap: SectionsMap, method: str, *,
                           description: RobotDescription | None = None,
                           targets: Sequence[SectionTarget] | None = None, seed: int = 0,
                           noise_free: bool = False, window_samples: int = 20,
                           robot_name: str = "twin", release: SectionsRelease | None = None,
                           stuck_tendons: bool = False, closest: bool = False,
                           refine_g: float | None = TRIAL_REFINE_G) -> SectionValidationResult:
    """Run ``method`` on a fresh seeded twin per target (module docstring); ``release``:
    ``composed`` commands by the ramp-aware commander (:func:`ts_for_target`, with
    ``stuck_tendons``); ``targets``: default the documented grid scaled to the robot's
    sections (:func:`~bendmap.validation.section_targets.targets_for_robot`; the default
    robot's grid exactly); ``closest``: a refused target at the best T_s found; ``refine_g``:
    the twin's increments in which a joint slips redone in sub-increments of at most that
    [gf] (:class:`~bendmap.twin.section_robot.MultiSectionTwin`; None: not refined)."""
    from bendmap.twin.noise import DEFAULT_NOISE, NOISE_FREE
    from bendmap.twin.propagation import PropagationParams
    from bendmap.twin.section_robot import MultiSectionTwin

    check_section_method(method)
    desc = default_robot(smap.n_sections, smap.units_per_section[0]) if description is None \
        else description
    if desc.units_per_section != smap.units_per_section:
        raise DataError(f"map of sections {smap.units_per_section} for a robot of "
                        f"{desc.units_per_section} units per section")
    grid = targets_for_robot(desc) if targets is None else tuple(targets)
    noise = NOISE_FREE if noise_free else DEFAULT_NOISE
    prop = PropagationParams(mu_sd=0.0) if noise_free else None
    starts = np.cumsum((0,) + desc.units_per_section)[:-1]
    rows: list[SectionValidationRow] = []
    for i, tgt in enumerate(grid):
        tl = np.array(tgt.tl_g)
        try:
            ts, status = ts_for_target(smap, method, tgt, release, stuck_tendons), "ok"
        except InfeasibleError as exc:
            ts, status = _refused(exc, len(tl), closest)
        measured = np.full(len(tl), np.nan)
        if status in COMMANDED:
            twin = MultiSectionTwin(desc, propagation=prop, noise=noise,
                                    seed=trial_seed_from_seed(seed, i), refine_g=refine_g)
            twin.apply(tgt.tl_g, tgt.tl_g)
            twin.relax()
            twin.apply(tgt.tl_g, ts.tolist())
            th = np.array(list(twin.measure_theta_deg(window_samples).values()))
            measured = np.add.reduceat(th, starts)
        for j, b in enumerate(tgt.section_bend_deg):
            err = abs(measured[j] - b)
            rows.append(SectionValidationRow(i, j + 1, float(tl[j]), float(ts[j]), b,
                                             float(measured[j]), float(err),
                                             float(100 * err / abs(b)), status))
    meta: dict[str, Any] = {"seed": seed, "noise_free": bool(noise_free),
                            "window_samples": window_samples, "mu": smap.mu,
                            "refine_g": refine_g}
    if release is not None and method == "composed":
        meta["composed_command"] = "ramp, stuck tendons" if stuck_tendons else "ramp"
    if closest:
        meta["refused"] = "closest"
    return SectionValidationResult(desc.n_sections, method, robot_name, tuple(rows), meta)
