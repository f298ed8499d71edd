"""The twin next to the paper: Tables 1-3 analogues and the Ansys check of Section 3.2."""

from __future__ import annotations

import numpy as np

from bendmap import published
from bendmap.fileio import text_table
from bendmap.twin.branch import bend_events
from bendmap.twin.chain import step_load_theta_deg, theta_from_history
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import TwinParams, shipped_twin_params

__all__ = ["ANSYS_CASES", "ansys_check", "onset_comparison", "onset_comparison_text"]

#: Section 3.2: (T_l [gf], T_s [gf], experiment theta [deg], Ansys Motion theta [deg]).
ANSYS_CASES: tuple[tuple[float, float, float, float], ...] = (
    (200.0, 273.0, 2.5, 3.49),
    (300.0, 405.0, 2.5, 3.93),
)


def ansys_check(params: TwinParams | None = None, *, above_onset: float = 0.02) -> list[dict]:
    """The twin's angle of one unit in the two Ansys cases, slow ramp vs step load.

    Besides the published (T_l, T_s), each case is also run at the twin's own onset T_s
    times ``1 + above_onset``: the published T_s is the measured onset, i.e. the load at
    which the real unit just broke away, which the calibrated twin may place a little
    higher.
    """
    p = shipped_twin_params() if params is None else params
    js = joint_set_from_params(p, [1])
    rows = []
    for tl, ts, exp_deg, fem_deg in ANSYS_CASES:
        # the straight joint's first slip (break-loose and seating included): the onset
        onset_g = float(bend_events(js, np.array([tl]), theta_max_deg=0.0).onset_ts_g[0])
        ts_twin = onset_g * (1 + above_onset)
        row = {"tl_g": tl, "ts_g": ts, "experiment_deg": exp_deg, "ansys_deg": fem_deg,
               "twin_onset_ts_g": round(onset_g, 1)}
        for label, t in (("", ts), ("_above_onset", ts_twin)):
            slow = theta_from_history(js, np.array([[tl, tl], [tl, t]])).theta_deg[0]
            step = step_load_theta_deg(js, tl, t).theta_deg[0]
            row[f"slow{label}_deg"] = round(float(slow), 3)
            row[f"step{label}_deg"] = round(float(step), 3)
        rows.append(row)
    return rows


def onset_comparison(sweeps, n_units: int) -> list[dict]:
    """Onsets detected in ``sweeps`` (:func:`bendmap.sweeps.onset.onset_table`) beside Tables 1-3.

    One row per published row: ``tl_g, unit, ts_paper_g, ts_data_g, theta_paper_deg,
    theta_data_deg`` (NaN where either side has no value).
    """
    from bendmap.sweeps.onset import onset_table as detect

    pub = published.onset_table(n_units)
    got = detect(sweeps, n_units)
    index = {(float(t), str(u)): i for i, (t, u) in enumerate(zip(got["tl_g"], got["unit"],
                                                                   strict=True))}
    rows = []
    for i in range(len(pub["tl_g"])):
        key = (float(pub["tl_g"][i]), str(pub["unit"][i]))
        j = index.get(key)
        rows.append({
            "tl_g": key[0], "unit": key[1],
            "ts_paper_g": float(pub["ts_onset_g"][i]),
            "ts_data_g": float(got["ts_onset_g"][j]) if j is not None else float("nan"),
            "theta_paper_deg": float(pub["theta_after_deg"][i]),
            "theta_data_deg": float(got["theta_after_deg"][j]) if j is not None else float("nan"),
        })
    return rows


def onset_comparison_text(sweeps, n_units: int) -> str:
    """:func:`onset_comparison` as a text table (Table 1, 2 or 3 analogue)."""
    def f(v: float, fmt: str) -> str:
        return format(v, fmt) if np.isfinite(v) else "-"

    rows = [[f"{r['tl_g']:g}", r["unit"], f(r["ts_paper_g"], ".0f"), f(r["ts_data_g"], ".0f"),
             f(100 * (r["ts_data_g"] / r["ts_paper_g"] - 1), "+.1f"),
             f(r["theta_paper_deg"], ".1f"), f(r["theta_data_deg"], ".2f")]
            for r in onset_comparison(sweeps, n_units)]
    return "\n".join([f"Table {n_units} analogue ({n_units} unit{'s' if n_units > 1 else ''}): "
                      "onset T_s and theta after bending, paper vs data",
                      *text_table(("T_l [gf]", "unit", "T_s paper", "T_s data", "err %",
                                   "th paper", "th data"), rows)])
