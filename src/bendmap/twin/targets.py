"""Calibration targets from the paper and the twin's prediction of them.

Targets (``bendmap.published``):

- Tables 1-3: per (n_units, unit, T_l), the onset T_s and the angle after bending;
- Tables 4-6: per (n_units, unit, theta, T_l), the T_s the paper's map gives; for the twin,
  the bending-branch T_s at which the unit reaches theta under a slow ramp from T_l
  (:func:`bendmap.twin.branch.ts_at_theta_from_events`);
- Table 7 (table number 7 here): the paper's map evaluated by its planner at large angles
  (10-18.8 deg), per distinct step: the units outside the channel are the robot the map of
  that size describes (1, 2 or 3 non-zero angles). They keep the twin's upper range (near the
  stop) where the paper's robot is; they are reported but not part of the targets.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bendmap import published
from bendmap.naming import unit_names
from bendmap.twin.branch import bend_events, ts_at_theta_from_events
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import TwinParams

__all__ = ["Targets", "Prediction", "paper_targets", "prediction_from_params", "TABLES"]

#: Table number -> (kind, n_units); Table 7 mixes sizes (n_units 0).
TABLES: dict[int, tuple[str, int]] = {1: ("onset", 1), 2: ("onset", 2), 3: ("onset", 3),
                                      4: ("inverse", 1), 5: ("inverse", 2), 6: ("inverse", 3),
                                      7: ("plan", 0)}


@dataclass(frozen=True)
class Targets:
    """Flat target rows: ``table`` (1..6), ``n_units``, ``unit``, ``tl_g``, ``ts_g`` (the
    published T_s), ``theta_deg`` (theta after bending for Tables 1-3, the target theta for
    Tables 4-6)."""

    table: np.ndarray
    n_units: np.ndarray
    unit: np.ndarray
    tl_g: np.ndarray
    ts_g: np.ndarray
    theta_deg: np.ndarray

    def __len__(self) -> int:
        return len(self.table)

    @property
    def is_onset(self) -> np.ndarray:
        return self.table <= 3


@dataclass(frozen=True)
class Prediction:
    """The twin's values at the target rows: ``ts_g`` (onset T_s for Tables 1-3, branch T_s
    at theta for Tables 4-6; NaN where the twin cannot reach theta) and ``theta_after_deg``
    (Tables 1-3; NaN elsewhere)."""

    ts_g: np.ndarray
    theta_after_deg: np.ndarray


def paper_targets() -> Targets:
    """Every published row with a T_s value (Table rows with blanks are left out)."""
    cols: dict[str, list] = {k: [] for k in ("table", "n_units", "unit", "tl_g", "ts_g",
                                             "theta_deg")}
    for table, (kind, n) in TABLES.items():
        if kind == "plan":
            continue
        t = published.onset_table(n) if kind == "onset" else published.inverse_statics_table(n)
        ts = t["ts_onset_g"] if kind == "onset" else t["ts_g"]
        th = t["theta_after_deg"] if kind == "onset" else t["theta_target_deg"]
        for i in range(len(ts)):
            if not np.isfinite(ts[i]):
                continue
            cols["table"].append(table)
            cols["n_units"].append(n)
            cols["unit"].append(str(t["unit"][i]))
            cols["tl_g"].append(float(t["tl_g"][i]))
            cols["ts_g"].append(float(ts[i]))
            cols["theta_deg"].append(float(th[i]))
    plan = published.path_plan_table()
    seen = set()
    for i in range(len(plan["step"])):
        angles = [float(plan[f"theta_{u}_deg"][i]) for u in ("distal", "middle", "proximal")]
        key = (float(plan["tl_g"][i]), float(plan["ts_g"][i]))
        bent = [a for a in angles if a != 0.0]
        if key in seen or not bent:
            continue
        seen.add(key)
        for unit, theta in zip(unit_names(len(bent)), bent, strict=True):
            cols["table"].append(7)
            cols["n_units"].append(len(bent))
            cols["unit"].append(unit)
            cols["tl_g"].append(key[0])
            cols["ts_g"].append(key[1])
            cols["theta_deg"].append(theta)
    return Targets(*(np.asarray(cols[k]) for k in cols))


def prediction_from_params(p: TwinParams, targets: Targets, *,
                           min_step_g: float = 4.0) -> Prediction:
    """Noise-free twin values at every target row (one event run per chain size and T_l;
    ``min_step_g`` is the T_s resolution of the evaluated ramp [gf])."""
    ts_pred = np.full(len(targets), np.nan)
    th_pred = np.full(len(targets), np.nan)
    for n in np.unique(targets.n_units):
        n = int(n)
        rows = np.flatnonzero(targets.n_units == n)
        levels = np.unique(targets.tl_g[rows])
        js = joint_set_from_params(p, [n] * len(levels))
        tl = np.repeat(levels, n)
        top = float(np.max(targets.theta_deg[rows])) + 0.5
        ev = bend_events(js, tl, theta_max_deg=top, min_step_g=min_step_g)
        names = unit_names(n)
        for i in rows:
            j = int(np.searchsorted(levels, targets.tl_g[i])) * n + names.index(targets.unit[i])
            if targets.table[i] <= 3:
                ts_pred[i] = ev.onset_ts_g[j]
                th_pred[i] = ev.theta_after_deg[j]
            else:
                sub = _row(ev, j)
                ts_pred[i] = ts_at_theta_from_events(sub, np.array([targets.theta_deg[i]]),
                                                     extrapolate=True)[0]
    return Prediction(ts_pred, th_pred)


def _row(ev, j):
    from bendmap.twin.branch import BendEvents

    return BendEvents(ev.ts_g[j:j + 1], ev.theta_deg[j:j + 1], ev.tl_g[j:j + 1])
