"""The free-joint bound of a multi-section insertion: the floor under every plan.

At every step the outside joints take any angles in ``+/- 1.05 max_bend`` (the robot bends both
ways, and the fitted maps reach slightly past the stop; coupling, tendons and statics ignored),
chosen to minimise ``rss_mm``: bounded L-BFGS-B from two starts, the previous step's bound
(warm) and the path's chord headings, the better one kept. A local optimum, so a floor in
practice rather than in proof; the tests check it under every planner.
"""

from __future__ import annotations

import numpy as np

from bendmap.planning.paths import ReferencePath
from bendmap.planning.scoring import rss_from_outside_theta
from bendmap.planning.sections_insertion import SectionsStep, sections_insertion_steps, unit_of
from bendmap.robot import RobotDescription

__all__ = ["sections_free_joint_bound", "sections_uniform_bound", "chord_turns_deg"]

_FD_DEG = 1e-4
_STOP_SLACK = 1.05


def chord_turns_deg(path: ReferencePath, st: SectionsStep, height_mm: float) -> np.ndarray:
    """Relative joint angles ``(n_outside,)`` (distal first) [deg] that put every outside unit
    on its path chord (one unit height of arc); the proximal one is the origin unit's chord
    heading from +x."""
    n = st.n_outside
    base = st.insertion.depth_mm - n * height_mm + height_mm * np.arange(n + 1)  # proximal first
    xy = path.xy_from_s(np.minimum(base, path.length_mm))
    heading = np.degrees(np.unwrap(np.arctan2(*np.diff(xy, axis=0).T[::-1])))
    rel = np.diff(np.concatenate([[0.0], heading]))
    return rel[::-1]


def sections_free_joint_bound(path: ReferencePath, desc: RobotDescription, *,
                              step_mm: float | None = None) -> tuple[float, ...]:
    """The bound's ``rss_mm`` at every step [mm] (0 .. for steps with no unit outside)."""
    return _bound(path, desc, step_mm, uniform=False)


def sections_uniform_bound(path: ReferencePath, desc: RobotDescription, *,
                           step_mm: float | None = None) -> tuple[float, ...]:
    """The same bound with one angle per section: every outside joint of a section bends the
    same (constant curvature per section, what one tendon pair per section gives without
    friction); a reference for how much of the free-joint bound one pair per section can
    follow at all (a diagnostic; the twin's joints of a section do not bend alike)."""
    return _bound(path, desc, step_mm, uniform=True)


def _bound(path: ReferencePath, desc: RobotDescription, step_mm: float | None,
           uniform: bool) -> tuple[float, ...]:
    from scipy.optimize import minimize

    unit = unit_of(desc)
    lim = _STOP_SLACK * unit.max_bend_deg
    section_of = np.repeat(np.arange(desc.n_sections), desc.units_per_section)
    out, warm = [], np.zeros(0)
    for st in sections_insertion_steps(path, desc, step_mm=step_mm):
        n = st.n_outside
        if n == 0:
            out.append(float(rss_from_outside_theta(np.zeros(0), st.insertion, unit=unit)))
            continue
        # joint angles = x @ spread: the identity, or one column per active section
        spread = (np.eye(st.n_active)[section_of[:n]].T if uniform else np.eye(n))

        def fun(x: np.ndarray, _st: SectionsStep = st, _m: np.ndarray = spread
                ) -> tuple[float, np.ndarray]:
            pts = np.vstack([x, x + _FD_DEG * np.eye(len(x))]) @ _m
            r = rss_from_outside_theta(pts, _st.insertion, unit=unit)
            return float(r[0]), (r[1:] - r[0]) / _FD_DEG

        full = [np.concatenate([warm, np.zeros(n - len(warm))]),
                chord_turns_deg(path, st, unit.height_mm)]
        starts = [f @ spread.T / spread.sum(axis=1) for f in full]
        best = min((minimize(fun, np.clip(x0, -lim, lim), jac=True, method="L-BFGS-B",
                             bounds=[(-lim, lim)] * len(x0)) for x0 in starts),
                   key=lambda r: r.fun)
        warm = best.x @ spread
        out.append(float(best.fun))
    return tuple(out)
