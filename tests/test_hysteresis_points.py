import numpy as np
import pytest

import bendmap.hysteresis.points as points_mod
from bendmap.hysteresis.branchmap import hysteresis_map_from_sweeps
from bendmap.hysteresis.points import BranchPoints, points_for
from bendmap.hysteresis.selection import select_branch_models
from bendmap.reference import reference_map, reference_sweeps
from bendmap.sweeps.branches import BranchSettings, branch_points


@pytest.fixture(scope="module")
def sweeps():
    return reference_sweeps()


def test_points_are_branch_points_cut_once_and_read_only(sweeps, monkeypatch):
    calls = []

    def counted(*args):
        calls.append(args[1:4])
        return branch_points(*args)

    monkeypatch.setattr(points_mod, "branch_points", counted)
    pts = BranchPoints(sweeps)
    first = pts(2, "distal", "release")
    assert pts(2, "distal", "release") is first and len(calls) == 1
    for got, want in zip(first, branch_points(sweeps, 2, "distal", "release"), strict=True):
        assert np.array_equal(got, want) and not got.flags.writeable


def test_points_of_other_sweeps_or_settings_are_not_reused(sweeps):
    pts = BranchPoints(sweeps)
    assert points_for(pts, sweeps, BranchSettings()) is pts
    assert points_for(pts, sweeps, BranchSettings(jump_deg=2.0)) is not pts
    assert points_for(None, sweeps, BranchSettings()).sweeps is sweeps


def test_shared_points_give_the_same_surfaces_and_choice(sweeps):
    statics = reference_map()
    alone = hysteresis_map_from_sweeps(sweeps)
    pts = BranchPoints(sweeps)
    shared = hysteresis_map_from_sweeps(sweeps, points=pts)
    for key, br in alone.units.items():
        assert np.array_equal(br.bend.coef, shared.units[key].bend.coef)
        assert np.array_equal(br.release.coef, shared.units[key].release.coef)
    assert select_branch_models(alone, statics, sweeps)[1] == \
        select_branch_models(shared, statics, sweeps, points=pts)[1]
