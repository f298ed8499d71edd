"""Re-centring the map on the present trial: how much of a measured offset carries over.

A real robot (and the twin) does not repeat itself: each time it is relaxed and loaded the
contact and the rods settle differently, so the whole hysteresis loop of *this trial* sits a
little off the calibrated map. Once the commander has applied one command and measured the
result, it knows this trial's offset in angle on that branch, ``measured - predicted``. The
next command can be re-centred on it: aim the map at ``target - gain * offset``.

How much of the offset carries over depends on where the scatter comes from (a change of rod
clearance or stiffness shifts both branches the same way; a change of friction moves them
apart) and on how noisy one measured point is (sensor noise, the stick-slip steps).
:func:`recentre_gains_from_sweeps` estimates it from the calibration sweeps, each sweep being
one trial with a bending and a releasing half, by replaying the use case inside each sweep:
the offset of *one* sample from the pooled surface (:mod:`bendmap.hysteresis.surface`) at angle
``theta + step`` on the bending branch (the overshoot a release approach starts from) against
the mean offset near ``theta`` on the releasing branch (where the command lands), over a grid
of ``theta`` and every sweep. The least-squares slope of the second on the first is the gain
(it already carries the shrinkage that a noisy single point calls for). Likewise release ->
bend (one release sample at ``theta - step``, bending near ``theta``) and same branch (bend
-> bend and release -> release, averaged).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap.errors import DataError
from bendmap.hysteresis._halving import HALVINGS
from bendmap.hysteresis.branchmap import HysteresisMap
from bendmap.naming import check_direction
from bendmap.sweeps.branches import BranchSettings, branch_samples
from bendmap.sweeps.table import Sweeps

__all__ = ["RecentreGains", "recentre_gains_from_sweeps"]


@dataclass(frozen=True)
class RecentreGains:
    """Share of a measured angle offset expected on the next command [-] (0: none)."""

    bend_to_release: float
    release_to_bend: float
    same_branch: float
    n_trials: int = 0
    corr: float = float("nan")

    def __post_init__(self) -> None:
        for name in ("bend_to_release", "release_to_bend", "same_branch"):
            v = getattr(self, name)
            if not (np.isfinite(v) and -1.5 <= v <= 1.5):
                raise DataError(f"RecentreGains.{name} must be in -1.5..1.5, got {v!r}")

    def gain(self, measured_on: str, next_branch: str) -> float:
        """Gain from an offset measured on one branch to a command on another."""
        a, b = check_direction(measured_on), check_direction(next_branch)
        if a == b:
            return self.same_branch
        return self.bend_to_release if a == "bend" else self.release_to_bend


def _residuals(hmap: HysteresisMap, sweeps: Sweeps, settings: BranchSettings, halvings: int
               ) -> list[dict[str, tuple[np.ndarray, np.ndarray]]]:
    """Per sweep: ``{direction: (theta_deg, theta - map)}`` on the moving branch."""
    out = []
    for (n, unit), br in hmap.units.items():
        # the unit's rows of each direction found once, then each sweep's among them: the
        # same indices in the same order as masking the whole table per sweep
        rows = {d: np.flatnonzero(sweeps.mask(n_units=n, unit=unit, direction=d))
                for d in ("bend", "release")}
        for sid in np.unique(sweeps.sweep_id[sweeps.mask(n_units=n, unit=unit)]):
            res = {}
            for d in ("bend", "release"):
                idx = rows[d][sweeps.sweep_id[rows[d]] == sid]
                idx = idx[np.argsort(sweeps.sample[idx], kind="stable")]
                if idx.size < 3:
                    break
                ts, th = sweeps.ts_g[idx], sweeps.theta_deg[idx]
                keep = branch_samples(ts, th, d, settings)
                tl = float(sweeps.tl_g[idx[0]])
                res[d] = (th[keep], th[keep] - br.theta_on_branch(tl, ts[keep], d,
                                                                  halvings=halvings))
            if len(res) == 2:
                out.append(res)
    return out


def _slope(pairs: list[tuple[float, float]]) -> float:
    if len(pairs) < 3:
        return float("nan")
    x, y = (np.asarray(v) for v in zip(*pairs, strict=True))
    x0 = x - x.mean()
    return float(x0 @ (y - y.mean()) / (x0 @ x0)) if x0 @ x0 > 0 else float("nan")


def _pairs(trials: list[dict[str, tuple[np.ndarray, np.ndarray]]], first: str, second: str,
           shift_deg: float, grid: np.ndarray, half_window_deg: float
           ) -> list[tuple[float, float]]:
    out = []
    shifted = grid + shift_deg
    for res in trials:
        (t1, r1), (t2, r2) = res[first], res[second]
        if t1.size == 0 or t2.size == 0:
            continue
        # every grid point at once: the same differences, argmin and counts as one by one
        dist = np.abs(t1[None, :] - shifted[:, None])
        nearest = np.argmin(dist, axis=1)
        near = np.abs(t2[None, :] - grid[:, None]) < half_window_deg
        ok = (dist[np.arange(grid.size), nearest] < half_window_deg) & (near.sum(axis=1) >= 2)
        for g in np.flatnonzero(ok):
            out.append((float(r1[nearest[g]]), float(r2[near[g]].mean())))
    return out


def recentre_gains_from_sweeps(hmap: HysteresisMap, sweeps: Sweeps,
                               settings: BranchSettings | None = None, *,
                               step_deg: float = 3.0, halvings: int = HALVINGS
                               ) -> RecentreGains:
    """Estimate :class:`RecentreGains` from bend-release sweeps (module docstring).

    Parameters
    ----------
    hmap : HysteresisMap
        The pooled surfaces (:func:`bendmap.hysteresis.branchmap.hysteresis_map_from_sweeps`), not
        per-level curves: those absorb each calibration trial's offset.
    sweeps : Sweeps
        The sweeps ``hmap`` was fitted to (each sweep_id one trial, both directions).
    step_deg : float
        Angle between the measured point and the next target [deg] (the release approach's
        overshoot).
    halvings : int
        Of the surface bisections that put each sample on the map (default
        :data:`~bendmap.hysteresis._halving.HALVINGS`; the studies' fast fit takes fewer,
        ``bendmap.studies.fit``).

    Returns
    -------
    RecentreGains
        Gains clipped to [0, 1] (0 where fewer than 3 pairs exist).
    """
    if not 0.0 < step_deg <= 10.0:
        raise DataError(f"step_deg must be in (0, 10] deg, got {step_deg!r}")
    if isinstance(halvings, bool) or not isinstance(halvings, int) or not 1 <= halvings <= HALVINGS:
        raise DataError(f"halvings must be an integer in 1..{HALVINGS}, got {halvings!r}")
    trials = _residuals(hmap, sweeps, settings or hmap.settings, halvings)
    grid = np.arange(4.0, 17.5, 1.0)
    b2r = _pairs(trials, "bend", "release", step_deg, grid, 0.5)
    r2b = _pairs(trials, "release", "bend", -step_deg, grid, 0.5)
    same = [_slope(_pairs(trials, "bend", "bend", -step_deg, grid, 0.5)),
            _slope(_pairs(trials, "release", "release", step_deg, grid, 0.5))]

    def clip(x: float) -> float:
        return float(min(max(x, 0.0), 1.0)) if np.isfinite(x) else 0.0

    x, y = (np.asarray(v) for v in zip(*b2r, strict=True)) if b2r else (np.zeros(1),) * 2
    corr = float(np.corrcoef(x, y)[0, 1]) if len(b2r) >= 3 else float("nan")
    finite = [v for v in same if np.isfinite(v)]
    return RecentreGains(bend_to_release=clip(_slope(b2r)), release_to_bend=clip(_slope(r2b)),
                         same_branch=clip(float(np.mean(finite)) if finite else 0.0),
                         n_trials=len(trials), corr=corr)
