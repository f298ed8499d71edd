"""Multi-section sweep tables: simulated per-section and coupling sweeps, strictly validated."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.robot import RobotDescription, Section
from bendmap.sweeps.columns import sweeps_from_columns
from bendmap.sweeps.io import read_sweeps, write_sweeps
from bendmap.sweeps.sections import coupling_samples, section_sweeps, units_per_section_of
from bendmap.twin.section_sweeps import section_sweeps_from_twin

LEVELS = (100.0, 300.0, 600.0)
ROBOT = RobotDescription((Section(2, tl_levels_g=LEVELS), Section(2, tl_levels_g=LEVELS + (1200.0,))))


@pytest.fixture(scope="module")
def sweeps():
    return section_sweeps_from_twin(ROBOT, coupling_tl_g=(300.0,), seed=3, step_g=3.0,
                                    record_every_g=9.0)


def test_file_round_trip_and_columns(sweeps, tmp_path):
    f = tmp_path / "ms.csv"
    write_sweeps(f, sweeps)
    back = read_sweeps(f)
    for name, col in sweeps.columns().items():
        if col.dtype.kind in "US":
            assert (getattr(back, name) == col).all(), name
        else:
            np.testing.assert_allclose(getattr(back, name), col, atol=1e-4, err_msg=name)
    assert set(np.unique(back.experiment)) == {"section", "coupling"}
    assert units_per_section_of(back) == (2, 2)


def test_section_rows_are_a_plain_table_of_that_section(sweeps):
    s2 = section_sweeps(sweeps, 1)
    assert s2.section is None and s2.sizes() == (2,)
    assert tuple(s2.levels(2)) == LEVELS + (1200.0,)
    # the section's sweeps reach the stop, as the paper's do
    assert s2.theta_deg.max() > 18.5


def test_coupling_samples_gather_every_section(sweeps):
    c = coupling_samples(sweeps)
    assert c.theta_deg.shape[1] == 4 and c.tl_g.shape[1] == 2
    drive_s1 = (c.ts_g[:, 0] > c.tl_g[:, 0] + 500) & (c.direction == "bend")
    assert drive_s1.any()
    # pulling the distal section bends the proximal one through its pass-through load
    assert c.theta_deg[drive_s1, 2:].sum(1).max() > 5
    held = c.ts_g[drive_s1, 1] == c.tl_g[drive_s1, 1]
    assert held.all()


def test_missing_section_is_named(sweeps):
    part = sweeps.take(~((sweeps.section == 2) & (sweeps.experiment == "section")))
    with pytest.raises(DataError, match=r"twin: no section sweeps of s2 \(experiment=section\); "
                                        r"the file has: s1"):
        section_sweeps(part, 1)


def _cols(**extra):
    n = 10
    base = {"n_units": [1] * n, "unit": ["unit"] * n, "direction": ["bend"] * n,
            "tl_g": [100] * n, "ts_g": list(range(100, 100 + n)), "theta_deg": [0.0] * n,
            "sweep_id": [0] * n, "sample": list(range(n))}
    return base | {k: [v] * n for k, v in extra.items()}


def test_old_tables_stay_valid_and_section_columns_are_checked():
    assert sweeps_from_columns(_cols()).section is None
    ok = sweeps_from_columns(_cols(n_sections=2, section=1, experiment="section"))
    assert ok.section is not None
    with pytest.raises(DataError, match="multi-section columns come together: missing "
                                        "experiment beside n_sections, section"):
        sweeps_from_columns(_cols(n_sections=2, section=1))
    with pytest.raises(DataError, match=r"row 0, column 'section'\: value 3 is out of range "
                                        r"1\.\.n_sections"):
        sweeps_from_columns(_cols(n_sections=2, section=3, experiment="section"))
    with pytest.raises(DataError, match="value 'free' is not an experiment; valid: section, "
                                        "coupling"):
        sweeps_from_columns(_cols(n_sections=2, section=1, experiment="free"))


def test_multi_section_tables_bend_both_ways_within_25_deg():
    # a driven proximal section bends the distal ones the other way, beyond -5 deg
    neg = _cols(n_sections=2, section=1, experiment="coupling") | {"theta_deg": [-12.0] * 10}
    assert sweeps_from_columns(neg).theta_deg.min() == -12.0
    with pytest.raises(DataError, match=r"value -12\.0 is outside -5\.\.25 deg"):
        sweeps_from_columns(_cols() | {"theta_deg": [-12.0] * 10})
    with pytest.raises(DataError, match=r"value -26\.0 is outside -25\.\.25 deg"):
        sweeps_from_columns(neg | {"theta_deg": [-26.0] * 10})


#: two sections of two units, one coupling level: six sims, capped at 700 g so that every
#: stepping turns at the same T_s and the tables' rows pair up one to one
SMALL = RobotDescription((Section(2, tl_levels_g=(100.0, 300.0)),
                          Section(2, tl_levels_g=(100.0, 300.0))))


def _small(**kw):
    from bendmap.twin.noise import NOISE_FREE
    from bendmap.twin.propagation import PropagationParams

    return section_sweeps_from_twin(SMALL, coupling_tl_g=(300.0,), noise=NOISE_FREE,
                                    propagation=PropagationParams(mu_sd=0.0), seed=0,
                                    record_every_g=12.0, max_ts_g=700.0, **kw)


@pytest.fixture(scope="module")
def small_steps():
    return {"coarse": _small(step_g=4.0), "refined": _small(step_g=4.0, refine_g=1.0),
            "fine": _small(step_g=1.0)}


def test_refined_sweeps_record_the_fine_stepping_at_the_coarse_spacing(small_steps):
    """``refine_g``: the slipping increments redone finely give the curves of a uniformly fine
    stepping, sampled at the same ``record_every_g``; the plain coarse stepping is off by a
    fraction of a stair."""
    coarse, refined, fine = small_steps["coarse"], small_steps["refined"], small_steps["fine"]
    assert len(refined) == len(fine) == len(coarse)
    for sw in (coarse, refined):
        assert np.array_equal(sw.ts_g, fine.ts_g) and np.array_equal(sw.unit, fine.unit)
        assert np.array_equal(sw.direction, fine.direction)
    assert refined.theta_deg.max() > 10  # the sections bend through their stairs
    assert np.max(np.abs(coarse.theta_deg - fine.theta_deg)) > 0.3
    np.testing.assert_allclose(refined.theta_deg, fine.theta_deg, atol=0.01)
    # the samples stay every record_every_g of travel
    bend = (refined.direction == "bend") & (refined.sweep_id == 0)
    assert set(np.round(np.diff(np.unique(refined.host_time_s[bend])) * 10.0, 6)) == {12.0}


def test_refine_is_off_by_default_and_checked(small_steps):
    off = _small(step_g=4.0, refine_g=None)
    assert np.array_equal(off.theta_deg, small_steps["coarse"].theta_deg)
    assert not np.array_equal(off.theta_deg, small_steps["refined"].theta_deg)
    for bad in (0.0, -1.0, 5.0):
        with pytest.raises(DataError, match=r"refine_g must be in \(0, step_g = 4\] g \(or "
                                            rf"None\), got {bad!r}"):
            _small(step_g=4.0, refine_g=bad)
