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

from bendmap.geometry import PAPER_UNIT, UnitGeometry
from bendmap.planning.insertion import InsertionStep, counted_sample_xy

__all__ = ["Scores", "distances_mm", "scores_from_distances", "scores_from_theta", "rss_from_theta"]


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
    return Scores(*arrays, n_points=n_points)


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
