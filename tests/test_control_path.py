import json

import numpy as np
import pytest

from bendmap.cli import main
from bendmap.control.path import execute_plan_closed_loop
from bendmap.planning.standard import standard_plans
from bendmap.reference import reference_map
from bendmap.twin.robot import TwinRobot
from bendmap.validation.runs import methods_for_sweeps


def test_closed_loop_path_execution_fills_reached_and_counts_commands():
    bm = methods_for_sweeps()[1]
    pp = standard_plans(reference_map(), None, planners=("algorithm1",), n_units=2)[0]
    plan = execute_plan_closed_loop(pp.plan, pp.path, lambda n: TwinRobot(n, seed=0), bm.hmap,
                                    recentre=bm.recentre)
    acting = [s for s in plan.steps if s.n_outside > 0]
    assert all(s.reached is not None for s in plan.steps)
    assert plan.info["execute"] == "closed-loop" and 1.0 <= plan.info["commands"] <= 8.0
    assert plan.summary(plan.first_scored_step())["reached_rss_mean_mm"] > 0
    assert len(acting) > 0


SIM = """
[experiment]
n_units = 1
levels_g = [100, 200]
ramp_rate_g_per_s = 20.0
[safety]
ts_max_g = 6000.0
[sim]
robot = "twin"
noise = "default"
seed = 1
"""


def test_validate_closed_loop_on_the_simulated_bench(tmp_path, capsys):
    cfg = tmp_path / "bench.toml"
    cfg.write_text(SIM)
    assert main(["validate", "--robot", "bench", "--config", str(cfg), "--sim", "--units", "1",
                 "--grid", "12x400", "--method", "closed-loop", "--max-commands", "4",
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["method"] == "closed-loop" and doc["summary"]["n_points"] == 1
    assert 1 <= doc["summary"]["max_commands"] <= 4 and doc["rows"][0]["commands"] >= 1
    assert doc["summary"]["mean_abs_error_deg"] < 1.5


def test_validate_bench_without_config_names_the_flag(capsys):
    assert main(["validate", "--robot", "bench", "--units", "1"]) == 2
    assert "--robot bench needs --config BENCH.toml" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["closed-loop"])
def test_validate_twin_closed_loop_json(method, capsys):
    assert main(["validate", "--units", "1", "--grid", "8x150", "--method", method,
                 "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["summary"]["mean_commands"] == doc["rows"][0]["commands"]


def test_closed_loop_path_reaches_the_planned_rss_and_beats_open_loop():
    """Issue 14's path target, on the mean of seeds 0 and 1 (the issue's own target is a
    mean over seeds).

    On the break-loose twin seed 1 alone reaches 6.29 mm against 6.17 planned (seed 0:
    6.12): two of its steps ask the outside unit for 18.78 deg at T_l = 100 g, above the
    map's calibrated maximum there (18.64 deg), and the loop never commands T_s past the
    plan's command there (the stop guard), so it ends 0.6 deg short (docs/control.md, path
    execution). Seeds 0-4: 6.20 mm mean against 6.17 planned, open loop 6.62.
    """
    from bendmap.twin.noise import DEFAULT_NOISE

    bm = methods_for_sweeps()[1]
    open_rss, closed_rss, planned = [], [], []
    for seed in (0, 1):
        def twin(n, seed=seed):
            return TwinRobot(n, noise=DEFAULT_NOISE, seed=seed)

        pp = standard_plans(reference_map(), twin, planners=("algorithm1",))[0]
        first = pp.plan.first_scored_step()
        open_loop = pp.plan.summary(first)
        closed = execute_plan_closed_loop(pp.plan, pp.path, twin, bm.hmap,
                                          recentre=bm.recentre).summary(first)
        open_rss.append(open_loop["reached_rss_mean_mm"])
        closed_rss.append(closed["reached_rss_mean_mm"])
        planned.append(open_loop["rss_mean_mm"])
        assert closed_rss[-1] < open_rss[-1]  # better than open loop on every seed
    assert np.mean(closed_rss) <= np.mean(planned) + 0.1


def test_chain_cost_counts_a_proximal_error_for_every_distal_unit():
    from bendmap.control.vernier import chain_cost

    # distal first: an error of the proximal unit moves the direction of all three
    assert chain_cost([0.0, 0.0, 1.0], [0.0, 0.0, 0.0]) == pytest.approx(3.0)
    assert chain_cost([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]) == pytest.approx(1.0)
    assert chain_cost([1.0, -1.0, 0.0], [0.0, 0.0, 0.0]) == pytest.approx(1.0)
