"""Re-centring on the offset measured in the present trial."""

import pytest

from bendmap.errors import DataError
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.commander import Commander
from bendmap.hysteresis.recentre import RecentreGains, recentre_gains_from_sweeps
from robot_doubles import FrictionRobot, double_sweeps


def _gains(**kw):
    sweeps = double_sweeps(1, step_g=20.0, seed=11, noise_deg=0.02, **kw)
    return recentre_gains_from_sweeps(hysteresis_map_from_sweeps(sweeps), sweeps)


def test_gains_follow_where_the_scatter_comes_from():
    # a clearance change shifts both branches rigidly in angle: most of it carries over
    shift = _gains(clearance_scatter_deg=0.4)
    assert shift.bend_to_release > 0.7 and shift.release_to_bend > 0.7
    assert shift.corr > 0.8 and shift.n_trials == 7
    # in this double, friction scatter moves only the bending branch: nothing carries over
    friction = _gains(scatter=0.15)
    assert friction.bend_to_release < 0.3


def test_recentred_release_lands_on_target_after_a_clearance_shift():
    hmap = hysteresis_map_from_sweeps(double_sweeps(1))
    one = RecentreGains(1.0, 1.0, 1.0)
    errors = {}
    for gains in (None, one):
        robot = FrictionRobot(1, clearance_scatter_deg=0.5, seed=4)
        robot.relax()
        assert abs(robot.c - 2.5) > 0.2  # this trial's loop is shifted
        cmd = Commander(hmap, 1, recentre=gains)
        cmd.reset(400.0)
        robot.apply(400.0, 400.0)
        up = cmd.command("unit", 15.0, 400.0)
        robot.apply(400.0, up.ts_g)
        state = cmd.commit(up, robot.measure_theta_deg())
        assert state.offset_branch == "bend"
        assert state.offset_deg["unit"] == pytest.approx(robot.c - 2.5, abs=1e-6)
        down = cmd.command("unit", 10.0, 400.0)
        assert down.branch == "release"
        robot.apply(400.0, down.ts_g)
        errors[gains is None] = abs(robot.measure_theta_deg()["unit"] - 10.0)
        if gains is not None:
            assert down.offset_deg["unit"] == pytest.approx(robot.c - 2.5, abs=1e-6)
            assert "re-centred" in down.note
            assert down.predicted_theta_deg["unit"] == pytest.approx(10.0, abs=1e-6)
    assert errors[True] > 0.2 and errors[False] < 1e-6
    # a new trial (reset) forgets the offset
    cmd.reset(400.0)
    assert cmd.state.offset_branch is None and cmd.command("unit", 12.0, 400.0).offset_deg == {}


def test_gain_options_are_checked():
    with pytest.raises(DataError, match=r"RecentreGains.same_branch must be in -1.5..1.5"):
        RecentreGains(0.5, 0.5, 3.0)
    assert RecentreGains(0.1, 0.2, 0.3).gain("bend", "release") == 0.1
    assert RecentreGains(0.1, 0.2, 0.3).gain("release", "bend") == 0.2
    assert RecentreGains(0.1, 0.2, 0.3).gain("release", "release") == 0.3
    sweeps = double_sweeps(1, step_g=40.0)
    with pytest.raises(DataError, match=r"step_deg must be in \(0, 10\] deg"):
        recentre_gains_from_sweeps(hysteresis_map_from_sweeps(sweeps), sweeps, step_deg=0)
    with pytest.raises(DataError, match=r"halvings must be an integer in 1..48, got 60"):
        recentre_gains_from_sweeps(hysteresis_map_from_sweeps(sweeps), sweeps, halvings=60)


def test_fewer_halvings_move_the_gains_by_next_to_nothing():
    """The studies' fast fit stops the residuals' bisections at 36 halvings (about 3e-10 deg
    on a 20 deg range): the gains move in their last digits at most."""
    sweeps = double_sweeps(1, step_g=20.0, seed=11, noise_deg=0.02, clearance_scatter_deg=0.4)
    hmap = hysteresis_map_from_sweeps(sweeps)
    full = recentre_gains_from_sweeps(hmap, sweeps)
    fast = recentre_gains_from_sweeps(hmap, sweeps, halvings=36)
    assert fast.n_trials == full.n_trials
    for name in ("bend_to_release", "release_to_bend", "same_branch", "corr"):
        assert getattr(fast, name) == pytest.approx(getattr(full, name), rel=1e-6, abs=1e-9)


def _pairs_one_by_one(trials, first, second, shift_deg, grid, half_window_deg):
    """The pairing written point by point (as before it was vectorised)."""
    import numpy as np

    out = []
    for res in trials:
        (t1, r1), (t2, r2) = res[first], res[second]
        if t1.size == 0 or t2.size == 0:
            continue
        for t in grid:
            i = int(np.argmin(np.abs(t1 - (t + shift_deg))))
            near = np.abs(t2 - t) < half_window_deg
            if abs(t1[i] - (t + shift_deg)) < half_window_deg and near.sum() >= 2:
                out.append((float(r1[i]), float(r2[near].mean())))
    return out


def test_vectorised_pairs_are_the_point_by_point_pairs_bit_for_bit():
    import numpy as np

    from bendmap.hysteresis.recentre import _pairs, _residuals

    sweeps = double_sweeps(1, step_g=20.0, seed=11, noise_deg=0.02, clearance_scatter_deg=0.4)
    hmap = hysteresis_map_from_sweeps(sweeps)
    trials = _residuals(hmap, sweeps, hmap.settings, 48)
    trials.append({"bend": (np.zeros(0), np.zeros(0)), "release": trials[0]["release"]})
    grid = np.arange(4.0, 17.5, 1.0)
    for first, second, shift in (("bend", "release", 3.0), ("release", "bend", -3.0),
                                 ("bend", "bend", -3.0), ("release", "release", 3.0)):
        want = _pairs_one_by_one(trials, first, second, shift, grid, 0.5)
        got = _pairs(trials, first, second, shift, grid, 0.5)
        assert len(want) > 10 and got == want
