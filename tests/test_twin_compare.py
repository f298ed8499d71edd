"""Tables 1-3 analogues from the reference data, and the Ansys check."""

import numpy as np

from bendmap.reference import reference_sweeps
from bendmap.twin.chain import theta_from_history
from bendmap.twin.compare import ansys_check, onset_comparison, onset_comparison_text
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import shipped_twin_params


def test_onsets_detected_in_the_reference_data_are_near_the_published_ones():
    for n, rows in ((1, 7), (2, 14), (3, 18)):
        cmp = onset_comparison(reference_sweeps(), n)
        assert len(cmp) == rows
        err = np.array([r["ts_data_g"] / r["ts_paper_g"] - 1 for r in cmp
                        if np.isfinite(r["ts_paper_g"])])
        assert np.all(np.isfinite(err))
        assert np.sqrt(np.mean(err**2)) < 0.12  # calibration ~7 % plus trial scatter
    text = onset_comparison_text(reference_sweeps(), 2)
    assert text.splitlines()[0].startswith("Table 2 analogue")
    assert len(text.splitlines()) == 2 + 14


def test_ansys_cases_step_load_beyond_slow_ramp():
    rows = ansys_check()
    assert [(r["tl_g"], r["ts_g"]) for r in rows] == [(200.0, 273.0), (300.0, 405.0)]
    for r in rows:
        assert r["step_above_onset_deg"] > r["slow_above_onset_deg"] + 0.5
        assert r["step_deg"] >= r["slow_deg"]
        # just past its own onset the twin lands near the paper's 2.5 deg after bending
        assert abs(r["slow_above_onset_deg"] - r["experiment_deg"]) < 1.0


def test_ansys_onset_is_the_first_slip_of_the_shipped_break_loose_twin():
    """The onset row is where the straight joint first slips, ``b M_f,max`` included: the
    shipped twin breaks loose (``breakaway_ratio`` 1.3), so the plain-friction onset formula
    used before would sit below it, where the joint does not move at all."""
    p = shipped_twin_params()
    assert p.breakaway_ratio > 1
    js = joint_set_from_params(p, [1])
    for r in ansys_check(p):
        tl, onset = r["tl_g"], r["twin_onset_ts_g"]
        below = theta_from_history(js, np.array([[tl, tl], [tl, onset - 0.2]])).theta_deg[0]
        above = theta_from_history(js, np.array([[tl, tl], [tl, onset + 0.2]])).theta_deg[0]
        assert below == 0.0 and above > p.clearance_deg
