import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

from _planning_fakes import FakeStatics  # noqa: E402
from bendmap.planning import arc_path  # noqa: E402
from bendmap.planning.algorithm1 import algorithm1  # noqa: E402
from bendmap.planning.figure import plot_insertion  # noqa: E402


def test_plot_insertion_draws_path_and_steps():
    import matplotlib.pyplot as plt

    arc = arc_path(40, 82.3)
    plan = algorithm1(arc, FakeStatics())
    ax = plot_insertion(plan, arc, steps=[4, 8, 12])
    lines = ax.get_lines()
    # reference, vertical origin line, and two lines (chain, joints) per step
    assert len(lines) == 1 + 2 * 3 + 1
    chain = lines[1].get_xydata()
    # step 4: base at -35 mm, 12 sample points; the distal tip is the last point
    assert chain.shape == (13, 2)
    np.testing.assert_allclose(chain[0], [-35.0, 0.0])
    th = np.radians(plan.steps[3].theta_deg[2])
    np.testing.assert_allclose(chain[-1], [17.5 * np.cos(th), 17.5 * np.sin(th)], atol=1e-9)
    plt.close(ax.figure)


def test_plot_insertion_dashed_reached():
    import matplotlib.pyplot as plt

    from _planning_fakes import FakeRobot
    from bendmap.planning.verify import verify_plan

    arc = arc_path(40, 82.3)
    plan = verify_plan(algorithm1(arc, FakeStatics()), arc, lambda n: FakeRobot(n, bias_deg=3.0))
    ax = plot_insertion(plan, arc, steps=[4], show_reached=True)
    dashed = [ln for ln in ax.get_lines() if ln.get_linestyle() == "--"]
    assert len(dashed) == 1
    tip = dashed[0].get_xydata()[-1]
    th = np.radians(plan.steps[3].theta_deg[2] - 3.0)
    np.testing.assert_allclose(tip, [17.5 * np.cos(th), 17.5 * np.sin(th)], atol=1e-9)
    plt.close(ax.figure)
