import numpy as np
import pytest

from bendmap.planning.paths import arc_path
from bendmap.planning.sections_ftl import bounds_of_steps
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps, unit_of
from bendmap.planning.sections_oracle_step import OracleTwin, scores, step_runs, tile
from bendmap.twin.multisection import relaxed_state

STEP_MM = 17.5


def _setup(desc):
    steps = sections_insertion_steps(arc_path(70, 90), desc, step_mm=STEP_MM)
    k = next(i for i, st in enumerate(steps) if st.n_active == 2)
    lo, hi = bounds_of_steps(desc, steps, 6000.0)
    twin = OracleTwin(desc, 0, 25.0, None)
    rest = np.full((1, 2, 2), REST_TL_G)
    start = relaxed_state(twin.one, rest, ~steps[k].outside[None])
    return steps[k], lo[k], hi[k], twin, start


@pytest.mark.parametrize("n_global", [-1, 8])
def test_step_runs_are_re_run_alone_the_chosen_first_then_by_score(sections2, n_global):
    """Every returned command's score is its own one-robot ramp's; the chosen one is the lowest
    and the others follow by score; the global candidates add re-runs."""
    desc, _ = sections2
    st, lo, hi, twin, start = _setup(desc)
    x_start = np.array([300.0, 300.0, 900.0, 600.0])
    runs = step_runs(twin, st, start, x_start, np.full(4, REST_TL_G), lo, hi,
                     np.random.default_rng(0), (200.0,), n_global=n_global)
    got = [c for _, _, c in runs]
    assert got[0] == min(got) and got[1:] == sorted(got[1:])
    assert len(runs) == (4 if n_global < 0 else 10)  # start, 3 local (+ 3 searched, 3 Sobol)
    for x, state, c in runs:
        assert np.all(x >= lo) and np.all(x <= hi)
        again = twin.ramp(start, x[None], ~st.outside)
        assert scores(st, again, unit_of(desc))[0] == pytest.approx(c, abs=1e-12)
        assert scores(st, state, unit_of(desc))[0] == pytest.approx(c, abs=1e-12)


def test_tile_repeats_the_first_robot(sections2):
    desc, _ = sections2
    _, _, _, twin, start = _setup(desc)
    many = tile(start, 3)
    assert many.theta_deg.shape[0] == 3
    assert np.array_equal(many.theta_deg[2], start.theta_deg[0])
