"""The branch samples of one sweep table, each (n_units, unit, direction) cut once.

The surfaces (:func:`bendmap.hysteresis.branchmap.hysteresis_map_from_sweeps`) and the model
selection (:func:`bendmap.hysteresis.selection.select_branch_models`) fit and score the same
samples (:func:`bendmap.sweeps.branches.branch_points`); handing both one
:class:`BranchPoints` cuts every branch once instead of twice (the same arrays, so the same
bits).
"""

from __future__ import annotations

import numpy as np

from bendmap.sweeps.branches import BranchSettings, branch_points
from bendmap.sweeps.table import Sweeps

__all__ = ["BranchPoints", "points_for"]

Points = tuple[np.ndarray, np.ndarray, np.ndarray]


class BranchPoints:
    """``branch_points(sweeps, n, unit, direction, settings)`` of one table and settings,
    each computed on first use and kept (read-only arrays)."""

    def __init__(self, sweeps: Sweeps, settings: BranchSettings | None = None) -> None:
        self.sweeps = sweeps
        self.settings = settings or BranchSettings()
        self._memo: dict[tuple[int, str, str], Points] = {}

    def __call__(self, n_units: int, unit: str, direction: str) -> Points:
        """``(theta_deg, tl_g, ts_g)`` of the moving branch (``branch_points``)."""
        key = (n_units, unit, direction)
        if key not in self._memo:
            got = branch_points(self.sweeps, n_units, unit, direction, self.settings)
            for a in got:
                a.flags.writeable = False
            self._memo[key] = got
        return self._memo[key]


def points_for(points: BranchPoints | None, sweeps: Sweeps,
               settings: BranchSettings) -> BranchPoints:
    """``points`` if it was cut from ``sweeps`` with ``settings``, else a new one."""
    if points is not None and points.sweeps is sweeps and points.settings == settings:
        return points
    return BranchPoints(sweeps, settings)
