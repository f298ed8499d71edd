import re

import pytest

from bendmap.cli import main


@pytest.mark.parametrize("argv, match", [
    (["study", "montecarlo", "--units", "3", "--robots", "0"], r"--robots must be at least 1"),
    (["study", "design", "--param", "mu_static=0.1:2:3"],
     r"--param mu_static=0.1:2 is outside the physical limits 0..1.5"),
    (["study", "montecarlo", "--units", "1", "--robots", "1", "--scheduler", "nowhere"],
     r"--scheduler must be an address like tcp://HOST:8786"),
])
def test_bad_study_input_is_one_line(argv, match, capsys, tmp_path):
    code = main([*argv, "-o", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code != 0
    assert len(err.strip().splitlines()) == 1

    assert re.search(match, err)


@pytest.mark.parametrize("argv, fit", [([], "fast"), (["--fit", "exact"], "exact"),
                                       (["--fit", "fast"], "fast")])
def test_montecarlo_fit_option_reaches_the_config(argv, fit, monkeypatch, tmp_path):
    import bendmap.studies.study as study

    seen = {}
    pct = {"p5": 1.0, "p50": 2.0, "p95": 3.0}

    def fake(config, folder, **kw):
        seen["config"] = config
        return {"summary": {"robots": 1, "ok": 1, "validation_mean_pct_error": pct,
                            "plan_reached_mean_rss_mm": pct}, "resumed": 0}

    monkeypatch.setattr(study, "montecarlo_study", fake)
    code = main(["study", "montecarlo", "--units", "1", "--robots", "1", *argv,
                 "-o", str(tmp_path / "out"), "--no-progress"])
    assert code == 0 and seen["config"].fit == fit
    assert seen["config"].to_dict()["fit"] == fit  # a resumed study checks it


def test_montecarlo_refuses_an_unknown_fit(capsys, tmp_path):
    with pytest.raises(SystemExit):
        main(["study", "montecarlo", "--units", "1", "--robots", "1", "--fit", "quick",
              "-o", str(tmp_path / "out")])
    assert "invalid choice: 'quick'" in capsys.readouterr().err
