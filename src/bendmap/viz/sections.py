"""Figures of multi-section robots: the shape with each section coloured, the section-bend
error of the validation methods (``docs/multisection.md``), and a multi-section plan's insertion
steps along its path and tensions per section (``docs/planning.md``).

Planar kinematics of :mod:`bendmap.geometry` (``docs/conventions.md``): the base at the origin
heading +x, a unit pivots about its base, joint angles add up from the base outward. Every
function takes ``ax=None`` and returns the axes; the data travel as plain arrays and mappings.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from bendmap.errors import DataError
from bendmap.geometry import (
    POSITION_TOL_MM,
    heading_deg_from_theta,
    insertion_sample_xy_from_theta,
    joint_xy_from_theta,
    sample_s_mm_from_depth,
)
from bendmap.robot import RobotDescription
from bendmap.viz.common import letter_panels, new_axes_row
from bendmap.viz.palette import SECTION_COLOURS
from bendmap.viz.sweeps import new_axes

if TYPE_CHECKING:
    from bendmap.planning.sections_result import SectionsPlan

__all__ = ["SECTION_COLOURS", "INSIDE_COLOUR", "CHANNEL_STUB_MM", "section_xy_from_theta",
           "plot_section_shape", "plot_section_errors", "steps_every", "section_insertion_xy",
           "plot_section_insertion", "plot_section_tensions", "plot_section_plan"]

#: Colour of the part of the robot still inside the channel (x <= 0) in the insertion figure.
INSIDE_COLOUR = "0.6"
#: How much of the channel the insertion figure draws [mm]: the part of the robot inside it is
#: straight on the x axis, so only its last ``CHANNEL_STUB_MM`` are drawn (the legend says so).
CHANNEL_STUB_MM = 20.0


def section_xy_from_theta(description: RobotDescription, theta_deg: object
                          ) -> tuple[np.ndarray, ...]:
    """Backbone points of every section [mm], distal first: section ``j`` as a
    ``(k_j + 1, 2)`` array from its proximal joint to its distal tip (units of each section's
    own height). ``theta_deg``: every unit's angle [deg], distal first (``J`` values)."""
    theta = np.asarray(theta_deg, dtype=float)
    k = description.units_per_section
    if theta.shape != (sum(k),) or not np.isfinite(theta).all():
        raise DataError(f"section shape: expected {sum(k)} finite unit angles, got shape "
                        f"{theta.shape}")
    height = np.concatenate([[s.unit.height_mm] * s.n_units for s in description.sections])
    heading = np.deg2rad(heading_deg_from_theta(theta))
    step = height[:, None] * np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    chain = np.vstack([[0.0, 0.0], np.cumsum(step[::-1], axis=0)])[::-1]  # tip .. base
    starts = np.cumsum((0,) + k)
    return tuple(chain[starts[j]:starts[j + 1] + 1][::-1] for j in range(len(k)))


def plot_section_shape(description: RobotDescription, theta_deg: object, *,
                       ax: Axes | None = None, title: str | None = None) -> Axes:
    """The robot's backbone, each section in its colour (label ``s1`` .. distal first)."""
    ax = new_axes(ax)
    for j, pts in enumerate(section_xy_from_theta(description, theta_deg)):
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=4, lw=2.5,
                color=SECTION_COLOURS[j % len(SECTION_COLOURS)], label=f"s{j + 1}")
    ax.plot([-10.0, 0.0], [0.0, 0.0], "-", color="0.3", lw=6, alpha=0.5, label="_base")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(title or f"{description.n_sections}-section robot "
                 f"({sum(description.units_per_section)} units)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_section_errors(errors: Mapping[str, Mapping[int, float]], *, ax: Axes | None = None,
                        ylabel: str = "mean abs. section-bend error [deg]") -> Axes:
    """Grouped bars: ``errors[method][n_sections]`` per number of sections, one bar series
    (labelled with the method) per method."""
    if not errors:
        raise DataError("plot_section_errors: no methods given")
    sizes = sorted({s for per in errors.values() for s in per})
    ax = new_axes(ax)
    width = 0.8 / len(errors)
    for i, (method, per) in enumerate(errors.items()):
        x = np.arange(len(sizes)) + (i - (len(errors) - 1) / 2) * width
        ax.bar(x, [per.get(s, np.nan) for s in sizes], width, label=method)
    ax.set_xticks(np.arange(len(sizes)), [f"S = {s}" for s in sizes])
    ax.set_ylabel(ylabel)
    ax.set_title("section-bend error on the twin")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize="small")
    return ax


def _check_plan(description: RobotDescription, plan: SectionsPlan) -> None:
    """The plan must be one of ``description`` (same unit names) and have steps."""
    names = tuple(description.unit_names)
    if tuple(plan.unit_names) != names or plan.n_sections != description.n_sections:
        raise DataError(f"plan {plan.planner!r} is of {len(plan.unit_names)} units in "
                        f"{plan.n_sections} sections, not of this robot ({len(names)} units in "
                        f"{description.n_sections} sections of "
                        f"{','.join(map(str, description.units_per_section))})")
    if not plan.steps:
        raise DataError(f"plan {plan.planner!r}: no steps to draw")


def steps_every(plan: SectionsPlan, every: int) -> tuple[int, ...]:
    """The step numbers drawn: every ``every``-th (``every``, ``2 every``, ...) and the last."""
    if isinstance(every, bool) or not isinstance(every, int) or every < 1:
        raise DataError(f"every must be a whole number of steps >= 1, got {every!r}")
    numbers = [s.step for s in plan.steps]
    chosen = [k for k in numbers if k % every == 0]
    return tuple(chosen if chosen and chosen[-1] == numbers[-1] else chosen + [numbers[-1]])


def section_insertion_xy(description: RobotDescription, theta_deg: object, depth_mm: float
                         ) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
    """Per section (distal first) its ``(outside, inside)`` points [mm], the robot inserted to
    ``depth_mm`` (``docs/conventions.md``; joints inside the channel must be 0).

    ``outside``: from the section's base joint, or the origin when that joint is inside, through
    every sample point beyond the origin to the section's tip. ``inside``: the part in the
    channel (x < 0), from the base joint to the origin. Each is ``(P, 2)``, ``(0, 2)`` when
    empty (a section whose base joint is at the origin has no inside part).
    """
    units = {s.unit for s in description.sections}
    if len(units) != 1:
        raise DataError("section insertion figure: every section must have the same unit")
    u = units.pop()
    n = sum(description.units_per_section)
    pts = insertion_sample_xy_from_theta(theta_deg, depth_mm, unit=u)  # (n, 4, 2) distal first
    joints = joint_xy_from_theta(theta_deg, unit=u, base_xy_mm=(depth_mm - n * u.height_mm, 0.0))
    s = sample_s_mm_from_depth(depth_mm, n, unit=u)
    starts = np.cumsum((0,) + description.units_per_section)
    out = []
    for j in range(description.n_sections):
        ks = list(range(starts[j + 1] - 1, starts[j] - 1, -1))  # proximal .. distal unit
        xy = np.vstack([joints[ks[0] + 1]] + [pts[k] for k in ks])
        sj = np.concatenate([[s[ks[0], 0] - u.height_mm / 4]] + [s[k] for k in ks])
        beyond, inner = sj > POSITION_TOL_MM, sj < -POSITION_TOL_MM
        origin = np.zeros((1, 2))  # where a part that straddles the origin starts or ends
        outside = np.vstack([origin, xy[beyond]]) if 0 < beyond.sum() < len(sj) else xy[beyond]
        inside = np.vstack([xy[inner], origin]) if 0 < inner.sum() < len(sj) else xy[inner]
        out.append((outside, inside))
    return tuple(out)


def _path_points(path_xy: object) -> np.ndarray:
    a = np.asarray(path_xy, dtype=float)
    if a.ndim != 2 or a.shape[1] != 2 or len(a) < 2 or not np.isfinite(a).all():
        raise DataError(f"reference path: expected an (n >= 2, 2) array of finite x_mm, y_mm "
                        f"points, got shape {a.shape}")
    return a


def _score_text(plan: SectionsPlan) -> str:
    sm = plan.summary()
    text = f"mean rss {sm['mean_rss_mm']:.2f} mm planned"
    if math.isfinite(sm["reached_mean_rss_mm"]):
        text += f", {sm['reached_mean_rss_mm']:.2f} mm reached"
    if math.isfinite(sm["bound_mean_rss_mm"]):
        text += f" (bound {sm['bound_mean_rss_mm']:.2f})"
    return text


def _plot_reached(ax: Axes, description: RobotDescription, plan: SectionsPlan,
                  chosen: Sequence[int]) -> None:
    """The shapes reached on the twin at the ``chosen`` steps: thin dashed lines in the section
    colours beyond the origin (labels ``_reached s<j> step <k>``, one legend entry)."""
    label = "reached on the twin (dashed)"
    for st in plan.steps:
        if st.step not in chosen or st.reached is None:
            continue
        parts = section_insertion_xy(description, st.reached.theta_deg, st.depth_mm)
        for j, (outside, _) in enumerate(parts):
            if len(outside):
                ax.plot(outside[:, 0], outside[:, 1], "--", lw=0.9, alpha=0.8,
                        color=SECTION_COLOURS[j % len(SECTION_COLOURS)],
                        label=f"_reached s{j + 1} step {st.step}")
        ax.plot([], [], "--", lw=0.9, color="0.3", label=label)
        label = "_reached"


def plot_section_insertion(description: RobotDescription, path_xy: object, plan: SectionsPlan,
                           *, every: int = 4, reached: bool = True,
                           ax: Axes | None = None) -> Axes:
    """The insertion steps of a multi-section plan over its reference path (Figure 11 analogue).

    Draws the reference path (label ``reference path``) and, at every ``every``-th step (and
    the last, :func:`steps_every`), the robot's planned shape: each section's part beyond the
    origin in its colour (:data:`SECTION_COLOURS`, labels ``s1`` .. distal first), the part
    still in the channel grey (:data:`INSIDE_COLOUR`, label ``inside the channel (..)``),
    the step number at the tip; earlier steps fainter. The part inside is straight on the x axis
    and drawn only to x = -:data:`CHANNEL_STUB_MM`. The channel (x <= 0) is shaded; the
    title names the planner and the plan's mean ``rss_mm`` (planned, reached, bound).

    With ``reached`` (default) and a plan verified on the twin, the shapes reached at the same
    steps are drawn thin and dashed in the section colours (legend ``reached on the twin``).

    ``path_xy``: (K, 2) reference points [mm]; ``plan``: a
    :class:`~bendmap.planning.sections_result.SectionsPlan` of ``description``.
    """
    _check_plan(description, plan)
    chosen = steps_every(plan, every)
    path = _path_points(path_xy)
    ax = new_axes(ax, size=(7.0, 6.0))
    ax.plot(path[:, 0], path[:, 1], "-", color="0.75", lw=6, alpha=0.7, label="reference path")
    by_step = {s.step: s for s in plan.steps}
    inside_label = f"inside the channel (drawn to x = {-CHANNEL_STUB_MM:g} mm)"
    for i, k in enumerate(chosen):
        st, last = by_step[k], i == len(chosen) - 1
        alpha = 0.35 + 0.65 * (i + 1) / len(chosen)
        parts = section_insertion_xy(description, st.theta_deg, st.depth_mm)
        for j, (outside, inside) in enumerate(parts):
            x_in = np.maximum(inside[[0, -1], 0] if len(inside) else np.zeros(2),
                              -CHANNEL_STUB_MM)
            if x_in[1] > x_in[0]:  # straight on the axis, clipped to the stub
                ax.plot(x_in, [0.0, 0.0], "-", color=INSIDE_COLOUR, lw=2.5, label=inside_label)
                inside_label = "_inside"
            if len(outside):
                ax.plot(outside[:, 0], outside[:, 1], "-o", ms=1.6, lw=1.6, alpha=alpha,
                        color=SECTION_COLOURS[j % len(SECTION_COLOURS)],
                        label=f"s{j + 1}" if last else f"_s{j + 1} step {k}")
        tip = parts[0][0][-1] if len(parts[0][0]) else parts[0][1][-1]
        ax.annotate(str(k), tip, xytext=(3, 3), textcoords="offset points", fontsize=7,
                    color="0.25")
    if reached:
        _plot_reached(ax, description, plan, chosen)
    ax.axvspan(min(-CHANNEL_STUB_MM, float(path[:, 0].min())) - 3.0, 0.0, color="0.93", zorder=0,
               label="channel (x ≤ 0)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("y [mm]")
    ax.set_title(f"{plan.planner}: steps {', '.join(map(str, chosen[:3]))}"
                 f"{', ..' if len(chosen) > 3 else ''} (every {every}) of {len(plan.steps)}\n"
                 f"{_score_text(plan)}", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", loc="best")
    return ax


def plot_section_tensions(plan: SectionsPlan, *, ax: Axes | None = None) -> Axes:
    """T_l (dashed) and T_s (solid) of every section [gf] over the insertion steps, sections
    coloured as in :func:`plot_section_insertion` (labels ``s1 T_l``, ``s1 T_s``, ..); a dotted
    line in the section's colour at the step its first unit leaves the channel."""
    if not plan.steps:
        raise DataError(f"plan {plan.planner!r}: no steps to draw")
    ax = new_axes(ax)
    k = np.array([s.step for s in plan.steps])
    tl = np.array([s.tl_g for s in plan.steps])
    ts = np.array([s.ts_g for s in plan.steps])
    active = np.array([s.n_active for s in plan.steps])
    for j in range(plan.n_sections):
        colour = SECTION_COLOURS[j % len(SECTION_COLOURS)]
        ax.plot(k, tl[:, j], "--", color=colour, lw=1.4, label=f"s{j + 1} $T_l$")
        ax.plot(k, ts[:, j], "-", color=colour, lw=1.8, label=f"s{j + 1} $T_s$")
        out = np.flatnonzero(active > j)
        if len(out):
            ax.axvline(k[out[0]], color=colour, ls=":", lw=1.0, alpha=0.7,
                       label=f"_s{j + 1} leaves the channel")
    ax.set_xlabel("insertion step")
    ax.set_ylabel("tension [gf]")
    ax.set_title(f"{plan.planner}: tensions per section\n($T_l$ dashed, $T_s$ solid; dotted: "
                 "section leaves the channel)", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize="x-small", ncol=2 if plan.n_sections > 2 else 1, loc="best")
    return ax


def plot_section_plan(description: RobotDescription, path_xy: object, plan: SectionsPlan, *,
                      every: int = 4, axes: Sequence[Axes] | np.ndarray | None = None
                      ) -> np.ndarray:
    """:func:`plot_section_insertion` and :func:`plot_section_tensions` side by side, panels
    lettered (a), (b); returns the two axes."""
    _check_plan(description, plan)
    steps_every(plan, every)
    out = new_axes_row(2, axes, panel_size=(6.6, 5.6))
    plot_section_insertion(description, path_xy, plan, every=every, ax=out[0])
    plot_section_tensions(plan, ax=out[1])
    return letter_panels(out)
