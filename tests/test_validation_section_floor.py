"""The open-loop floor of the section validation: batched trials and the pattern search."""

import numpy as np
import pytest

from bendmap.errors import DataError
from bendmap.validation.section_floor import (
    errors_from_commands,
    floor_from_target,
    section_bends_from_commands,
)
from bendmap.validation.section_targets import SectionTarget
from bendmap.validation.sections import run_section_validation, trial_seed_from_seed

TARGETS = (SectionTarget((20.0, 20.0), (200.0, 200.0)),
           SectionTarget((30.0, 25.0), (200.0, 200.0)))
SEEDS = (0, 1, 2)


@pytest.fixture(scope="module")
def runs(sections2):
    robot, smap = sections2
    return [run_section_validation(smap, "composed", description=robot, targets=TARGETS,
                                   seed=s) for s in SEEDS]


def _commands(runs, i):
    return np.array([r.ts_g for r in runs[0].rows if r.target == i])


def test_batched_trials_are_the_validations_trials(sections2, runs):
    robot, _ = sections2
    for i, tgt in enumerate(TARGETS):
        ts = _commands(runs, i)
        # other commands in the same batch (other increment counts among them) change nothing
        cands = np.vstack([ts, ts + [40.0, 0.0], ts + [0.0, 30.0]])
        got = section_bends_from_commands(robot, tgt.tl_g, cands,
                                          [trial_seed_from_seed(s, i) for s in SEEDS])
        want = np.array([[r.bend_measured_deg for r in res.rows if r.target == i]
                         for res in runs])
        assert got.shape == (3, len(SEEDS), 2)
        np.testing.assert_array_equal(got[0], want)
        assert not np.allclose(got[1], want)


def test_floor_is_never_above_the_start_and_is_scored_as_the_validation(sections2, runs):
    robot, _ = sections2
    tgt, i = TARGETS[1], 1
    start = _commands(runs, i) + [60.0, 40.0]  # a poor start, so the search has work
    fl = floor_from_target(robot, tgt, start, SEEDS, i, scales_g=(50.0, 10.0), n_random=1,
                           max_rounds=2)
    assert fl.error_deg <= fl.start_error_deg
    assert fl.error_deg < fl.start_error_deg  # the poor start is improved on
    assert fl.n_candidates > 1 and fl.start_ts_g == tuple(start)
    seeds = [trial_seed_from_seed(s, i) for s in SEEDS]
    e = errors_from_commands(robot, tgt, np.array([start, fl.ts_g]), seeds).mean(axis=(1, 2))
    assert e == pytest.approx([fl.start_error_deg, fl.error_deg])
    # from the composed command: its error is the validation's mean over the same trials
    comp = floor_from_target(robot, tgt, _commands(runs, i), SEEDS, i, scales_g=(25.0,),
                             n_random=1, max_rounds=1)
    want = np.mean([r.abs_error_deg for res in runs for r in res.rows if r.target == i])
    assert comp.start_error_deg == pytest.approx(want, abs=1e-12)
    assert comp.error_deg <= comp.start_error_deg


def test_the_start_is_kept_when_nothing_improves(sections2, runs):
    robot, _ = sections2
    start = _commands(runs, 0)
    fl = floor_from_target(robot, TARGETS[0], start, SEEDS, 0, scales_g=(1e-9,), n_random=0,
                           max_rounds=1)
    assert fl.ts_g == tuple(start) and fl.error_deg == fl.start_error_deg


def test_bad_input_is_refused(sections2):
    robot, _ = sections2
    with pytest.raises(DataError, match="ts_g"):
        section_bends_from_commands(robot, (200.0, 200.0), np.array([[300.0, 1e6]]), [1])
    with pytest.raises(DataError, match="2 sections"):
        section_bends_from_commands(robot, (200.0,), np.array([[300.0]]), [1])
    with pytest.raises(DataError, match="trial seed"):
        section_bends_from_commands(robot, (200.0, 200.0), np.array([[300.0, 300.0]]), [])
    with pytest.raises(DataError, match="scales_g"):
        floor_from_target(robot, TARGETS[0], (300.0, 300.0), SEEDS, 0, scales_g=(0.0,))
    with pytest.raises(DataError, match="start_ts_g"):
        floor_from_target(robot, TARGETS[0], (300.0,), SEEDS, 0)
