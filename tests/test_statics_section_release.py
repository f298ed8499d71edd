
import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.statics.section_release import (
    ReleaseBranch,
    excess_from_tensions,
    ramp_from_schedule,
    release_branch_from_sweeps,
    theta_band_from_tensions,
    theta_from_history,
)
from bendmap.sweeps.table import Sweeps


def _sweeps(rows):
    """A plain release table from ``(tl, ts, theta)`` rows of one unit, one sweep per T_l."""
    tl, ts, th = (np.array(c, float) for c in zip(*rows, strict=True))
    sid = np.unique(tl, return_inverse=True)[1]
    n = len(tl)
    return Sweeps(n_units=np.full(n, 1), unit=np.full(n, "unit"), direction=np.full(n, "release"),
                  tl_g=tl, ts_g=ts, theta_deg=th, sweep_id=sid, sample=np.arange(n))


def test_branch_fit_recovers_a_linear_release_and_a_unit_that_never_releases():
    ts = np.linspace(900.0, 300.0, 25)  # falling T_s at T_l = 300 g
    th = 2.0 + 0.02 * (ts - 300.0)
    rows = [(300.0, a, b) for a, b in zip(ts, th, strict=True)]
    rows += [(2000.0, a, 19.2) for a in np.linspace(3000.0, 2000.0, 10)]  # held at the stop
    b = release_branch_from_sweeps(_sweeps(rows), 1, "unit")
    assert b.levels_g.tolist() == [300.0, 2000.0]
    assert b.rest_deg[0] == pytest.approx(2.0) and b.slope_deg_per_g[0] == pytest.approx(0.02, rel=1e-6)
    assert b.rest_deg[1] == pytest.approx(19.2) and b.slope_deg_per_g[1] == 0.0
    # clipped into [0, max], interpolated between the levels
    r = b.theta_from_excess(np.array([300.0, 300.0, 300.0, 1150.0]),
                            np.array([100.0, 5000.0, -500.0, 0.0]))
    assert r == pytest.approx([4.0, 14.0, 0.0, (2.0 + 19.2) / 2])  # 14: the top of 300 g
    with pytest.raises(DataError, match="no release sweeps of n_units=1, unit=distal"):
        release_branch_from_sweeps(_sweeps(rows), 1, "distal")
    assert not b.levels_g.flags.writeable


def test_branch_checks_its_arrays():
    with pytest.raises(DataError, match="levels_g must be finite and increasing"):
        ReleaseBranch(np.array([500.0, 300.0]), np.zeros(2), np.zeros(2), np.ones(2))
    with pytest.raises(DataError, match="slope_deg_per_g must be >= 0"):
        ReleaseBranch(np.array([300.0]), np.zeros(1), np.array([-1.0]), np.ones(1))
    with pytest.raises(DataError, match="1-D arrays of one length"):
        ReleaseBranch(np.array([300.0, 500.0]), np.zeros(1), np.zeros(2), np.ones(2))


def test_release_from_section_sweeps_holds_bends_between_the_branches(sections2_release):
    desc, rel = sections2_release
    assert len(rel.branches) == 6
    x = np.array([[300.0, 200.0, 900.0, 200.0]])
    th_b, lower, upper = theta_band_from_tensions(rel, x[:, :2], x[:, 2:])
    assert th_b == pytest.approx(rel.smap.forward(x[:, :2], x[:, 2:]).theta_deg)
    assert (lower <= th_b + 1e-12).all() and (th_b <= upper + 1e-12).all()
    assert (upper[0, :3] > th_b[0, :3]).all()  # friction holds more than the bending branch
    # up to 900 g and back to 300 g: the distal section stays bent (hysteresis), the
    # history-free map would put it back on the bending branch
    up = ramp_from_schedule(np.array([300.0, 200.0, 300.0, 200.0]), x[0], 20)
    down = ramp_from_schedule(x[0], np.array([300.0, 200.0, 500.0, 200.0]), 20)
    path = np.concatenate([up, down])[:, None]
    th = theta_from_history(rel, path[..., :2], path[..., 2:], np.zeros((1, 6)))
    end_map = rel.smap.forward([300.0, 200.0], [500.0, 200.0]).theta_deg
    assert th[19, 0, 0] == pytest.approx(th_b[0, 0])  # on the bending branch at the top
    assert (th[-1, 0, :3] > end_map[:3] + 0.5).all()
    # monotone loading from rest follows the bending branch exactly
    assert th[:20, 0, :3] == pytest.approx(rel.smap.forward(up[:, :2], up[:, 2:]).theta_deg[:, :3])


def test_forward_free_holds_the_proximal_joints_straight(sections2_release):
    _, rel = sections2_release
    tl, ts = np.array([[300.0, 200.0]]), np.array([[900.0, 200.0]])
    free3 = rel.forward_free(tl, ts, 3)
    full = rel.forward_free(tl, ts)
    assert free3[0, 3:].tolist() == [0.0, 0.0, 0.0]
    assert full == pytest.approx(rel.smap.forward(tl, ts).theta_deg)
    assert (free3[0, :3] >= full[0, :3] - 1e-9).all()  # no wrap in the channel: no capstan loss
    assert rel.forward_free(tl, ts, 0).tolist() == [[0.0] * 6]
    with pytest.raises(DataError, match="n_free=7 is outside 0..6"):
        rel.forward_free(tl, ts, 7)
    _, lo_, hi_ = theta_band_from_tensions(rel, tl, ts, 2)
    assert lo_[0, 2:].tolist() == hi_[0, 2:].tolist() == [0.0] * 4


def test_excess_is_the_own_pair_without_propagation(sections2_release):
    _, rel = sections2_release
    tl, ts = np.array([[300.0, 200.0]]), np.array([[900.0, 200.0]])
    lo, d = excess_from_tensions(rel.smap, tl, ts, np.zeros((1, 6)))
    assert lo[0, :3] == pytest.approx([300.0] * 3) and d[0, :3] == pytest.approx([600.0] * 3)
    # the distal pair crosses the proximal section: same moment at the proximal arm
    arm = rel.smap.arm_mm
    assert d[0, 3] == pytest.approx(600.0 * arm[0] / arm[1])


def test_onset_shift_makes_the_joints_slip_earlier_or_later(sections2_release):
    from bendmap.statics.section_release import SectionsRelease

    _, rel = sections2_release
    ts = np.linspace(300.0, 1200.0, 91)
    tl = np.full((len(ts), 2), 300.0)
    x = np.column_stack([ts, np.full(len(ts), 300.0)])
    nominal = rel.forward_free(tl, x)
    early = SectionsRelease(rel.smap, rel.branches, 0.05).forward_free(tl, x)
    late = SectionsRelease(rel.smap, rel.branches, -0.05).forward_free(tl, x)
    assert (early[:, :3] >= nominal[:, :3] - 1e-9).all() and (early > nominal + 1.0).any()
    assert (late[:, :3] <= nominal[:, :3] + 1e-9).all() and (late < nominal - 1.0).any()
    assert SectionsRelease(rel.smap, rel.branches, 0.0).forward_free(tl, x) == pytest.approx(
        nominal, abs=0.0)
    with pytest.raises(DataError, match="onset_shift=0.6 is outside -0.5..0.5"):
        SectionsRelease(rel.smap, rel.branches, 0.6)
