import numpy as np
import pytest

from bendmap.planning.paths import arc_path, s_curve_path
from bendmap.planning.sections_bound import sections_free_joint_bound, sections_uniform_bound
from bendmap.planning.sections_insertion import sections_insertion_steps
from bendmap.robot import default_robot

STEP_MM = 8.75


@pytest.mark.parametrize("path", [arc_path(70, 90), s_curve_path(80, 45)])
def test_uniform_section_bound_is_above_the_free_joint_bound_and_equal_with_one_joint_out(
        path):
    """One angle per section can only follow the path worse than free joints; with one joint
    of each active section outside the two are the same problem."""
    desc = default_robot(2)
    free = np.array(sections_free_joint_bound(path, desc, step_mm=STEP_MM))
    uni = np.array(sections_uniform_bound(path, desc, step_mm=STEP_MM))
    steps = sections_insertion_steps(path, desc, step_mm=STEP_MM)
    assert np.all(uni >= free - 1e-6)
    one = np.array([st.n_outside == 1 for st in steps])
    assert one.any() and uni[one] == pytest.approx(free[one], abs=1e-6)
    assert uni[-1] > free[-1] + 0.05  # three joints of a section bending alike cost something
