"""Scores of a configuration against the reference path (``docs/conventions.md``).

Over the sample points beyond the origin, each paired with the path point at the same arc length:

- ``rss_mm``: the root-sum-square ``sqrt(sum_i |p_i - q_i|^2)``, the figure the paper reports
  (it calls it an "average position difference", but it is a norm, not an average);
- ``mean_mm`` and ``max_mm``: the mean and the maximum point distance;
- ``mean_pct`` and ``max_pct``: the same as % of the robot length (``n * height``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError
from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.planning.insertion import InsertionStep, counted_sample_xy

__all__ = ["Scores", "distances_mm", "scores_from_distances", "scores_from_theta", "rss_from_theta",
           "rss_from_outside_theta"]


@dataclass(frozen=True)
class Scores:
    """Scores of one or many configurations; every field has the configurations' shape.

    Attributes
    ----------
    rss_mm, mean_mm, max_mm : ndarray
        Root-sum-square, mean and maximum point distance [mm] (0 when no point counts).
    mean_pct, max_pct : ndarray
        ``mean_mm`` and ``max_mm`` as % of the robot length.
    n_points : int
        Number of sample points that count.
    """

    rss_mm: np.ndarray
    mean_mm: np.ndarray
    max_mm: np.ndarray
    mean_pct: np.ndarray
    max_pct: np.ndarray
    n_points: int

    def as_dict(self) -> dict[str, float]:
        """Scalar scores keyed by name (units in the names), for one configuration."""
        return {"rss_mm": float(self.rss_mm), "mean_mm": float(self.mean_mm),
                "max_mm": float(self.max_mm), "mean_pct": float(self.mean_pct),
                "max_pct": float(self.max_pct)}


def distances_mm(points_xy_mm: np.ndarray, reference_xy_mm: np.ndarray) -> np.ndarray:
    """Point distances ``|p_i - q_i|`` [mm]: ``(..., P, 2)`` against ``(P, 2)`` -> ``(..., P)``."""
    diff = np.asarray(points_xy_mm, dtype=float) - np.asarray(reference_xy_mm, dtype=float)
    return np.sqrt(np.sum(diff * diff, axis=-1))


def scores_from_distances(dist_mm: np.ndarray, robot_length_mm: float) -> Scores:
    """Scores from point distances ``(..., P)`` [mm] over the last axis."""
    dist = np.asarray(dist_mm, dtype=float)
    n_points = dist.shape[-1]
    rss = np.sqrt(np.sum(dist * dist, axis=-1))
    if n_points:
        mean, mx = dist.mean(axis=-1), dist.max(axis=-1)
    else:
        mean = mx = np.zeros(dist.shape[:-1])
    arrays = [np.asarray(a, dtype=float) for a in
              (rss, mean, mx, 100 * mean / robot_length_mm, 100 * mx / robot_length_mm)]
    for a in arrays:
        a.setflags(write=False)
    rss_a, mean_a, max_a, mean_p, max_p = arrays
    return Scores(rss_a, mean_a, max_a, mean_p, max_p, n_points=n_points)


def scores_from_theta(theta_deg: object, step: InsertionStep, *,
                      unit: UnitGeometry = PAPER_UNIT) -> Scores:
    """Scores of physical configurations ``(..., n)`` [deg] (distal first) at one step."""
    theta = np.asarray(theta_deg, dtype=float)
    pts = counted_sample_xy(theta, step, unit=unit)
    return scores_from_distances(distances_mm(pts, step.reference_xy_mm),
                                 theta.shape[-1] * unit.height_mm)


def rss_from_theta(theta_deg: object, step: InsertionStep, *,
                   unit: UnitGeometry = PAPER_UNIT) -> np.ndarray:
    """Only the paper's figure ``rss_mm`` of configurations ``(..., n)``: the fast path."""
    pts = counted_sample_xy(theta_deg, step, unit=unit)
    diff = pts - step.reference_xy_mm
    return np.sqrt(np.sum(diff * diff, axis=(-1, -2)))


def rss_from_outside_theta(theta_out_deg: object, step: InsertionStep, *,
                           unit: UnitGeometry = PAPER_UNIT) -> np.ndarray:
    """``rss_mm`` from the angles of the outside units only, ``(..., n_out)`` -> ``(...)``.

    The fast kernel of the planners, equal to :func:`rss_from_theta` of the full configuration.
    The counted points of units still in the channel lie on the x axis whatever the angles, so
    their part of the sum is a constant. Every point of an outside unit counts; with complex
    positions, base ``b_r``, unit direction ``z_r`` (``|z_r| = 1``) and sample offsets ``f_q``,
    ``sum_q |b_r + f_q z_r - q_rq|^2`` expands into per-unit sums of the reference points,
    so the work per configuration is per unit, not per point.
    """
    theta = np.asarray(theta_out_deg, dtype=float)
    n_out = step.n_outside
    if theta.shape[-1] != n_out:
        raise DataError(f"step {step.step} has {n_out} unit(s) outside; got {theta.shape[-1]} angles")
    ref = step.reference_xy_mm[:, 0] + 1j * step.reference_xy_mm[:, 1]
    n_in = len(ref) - 4 * n_out  # counted points of units in the channel (listed last)
    const = float(np.sum((step.sample_s_mm[n_out:][step.counts[n_out:]] - ref[4 * n_out:].real) ** 2
                         + ref[4 * n_out:].imag ** 2)) if n_in else 0.0
    if n_out == 0:
        return np.full(theta.shape[:-1], np.sqrt(const))
    q = ref[:4 * n_out].reshape(n_out, 4)
    f = (np.arange(1, 5) / 4) * unit.height_mm
    sum_q, sum_q2, sum_fq = q.sum(axis=1), np.sum(np.abs(q) ** 2, axis=1), q @ f
    heading = np.deg2rad(np.flip(np.cumsum(np.flip(theta, -1), axis=-1), -1))
    z = np.exp(1j * heading)  # (..., n_out)
    ends = np.flip(np.cumsum(np.flip(z, -1), axis=-1), -1) * unit.height_mm
    base0 = step.sample_s_mm[n_out - 1, 0] - f[0]  # arc coordinate of the origin-most joint
    b = base0 + np.concatenate([ends[..., 1:], np.zeros(theta.shape[:-1] + (1,))], axis=-1)
    per_unit = (4 * (b.real ** 2 + b.imag ** 2) - 2 * (b * sum_q.conj()).real + sum_q2
                + 2 * (z.conj() * (f.sum() * b - sum_fq)).real + np.sum(f * f))
    return np.sqrt(np.maximum(const + per_unit.sum(axis=-1), 0.0))
