"""Property/fuzz suite of the error contract (``docs/errors.md``), every command in-process.

Valid small inputs (a sweep CSV, a map JSON, a plan configuration CSV, a bench TOML) are
mutated byte-wise (bytes replaced, inserted, deleted, the file cut) and structure-wise (a JSON
value replaced by a hostile one, a CSV cell or a TOML value replaced, rows duplicated or
dropped). For every mutant the command either succeeds (exit 0, and what it answers is inside
the documented ranges) or fails cleanly: exit 2, exactly one line on stderr, no traceback, no
output file left behind. An uncaught exception fails the test. Deterministic (derandomized):
every example draws one seed, and the mutant is a pure function of it.
"""

import contextlib
import io
import json
import math
import random
from importlib import resources

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from bendmap.cli import main
from bendmap.reference import reference_sweeps
from bendmap.sweeps.io import write_sweeps

TABLE7 = resources.files("bendmap").joinpath("data", "paper", "table7_path_plan_arc.csv")
BENCH = b"""[experiment]
n_units = 1
levels_g = [100, 300]
ramp_rate_g_per_s = 40.0
sample_period_s = 1.0

[safety]
ts_max_g = 6000.0

[sim]
robot = "sim_robots:LinearRobot"
seed = 2
"""


def _fuzz(n):
    return settings(max_examples=n, deadline=None, derandomize=True, database=None, phases=[Phase.generate],
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz_inputs")
    sw = reference_sweeps()
    keep = (sw.n_units == 1) & (sw.direction == "bend") & np.isin(sw.tl_g, [100.0, 300.0])
    write_sweeps(folder / "sweeps.csv", sw.take(keep))
    assert _run(["fit", str(folder / "sweeps.csv"), "-o", str(folder / "map.json")])[0] == 0
    return {"sweeps": (folder / "sweeps.csv").read_bytes(),
            "map": (folder / "map.json").read_bytes(),
            "config": TABLE7.read_bytes()}


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse
            code = exc.code
    return code, out.getvalue(), err.getvalue()


def _check_contract(folder, argv, outputs=()):
    """Run ``argv``; assert the error contract; return (code, stdout)."""
    code, out, err = _run(argv)
    assert code in (0, 2), (code, err)
    assert "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1 and err.endswith("\n") and err.strip(), err
        for name in outputs:
            assert not (folder / name).exists(), f"{name} left behind after: {err}"
    leftovers = [p.name for p in folder.iterdir() if p.name.startswith(".")]
    assert not leftovers, leftovers  # no temporary files
    return code, out


# ----- mutations ----------------------------------------------------------------------------
HOSTILE_TOKENS = ["", "nan", "inf", "-inf", "-1", "-500", "0", "1e400", "-1e300", "abc", "1_0_0",
                  "\uff11\uff10\uff10", "9" * 5000, '"', "0x10", "-0", "1e-300", " ", "True"]
HOSTILE_JSON = ['"abc"', "null", "true", "-1", "0", "1e300", "-1e300", "1e400", "-Infinity",
                "NaN", "[]", "{}", '["a"]', "[[[[[[[[1]]]]]]]]", "1" * 5000, '""', "0.5", "-0.0"]
HOSTILE_TOML = ["-1", "0", "1e400", "nan", "inf", '"x"', "[]", "[1, 2, 3]", "true",
                "99999999999999999999", "{a = 1}", '"math:pi"', '"os:getcwd"',
                '"builtins:dict"', '"sim_robots:Nope"', "[100, 100]", "[7000]", '"none"']


def byte_mutant(rng, data):
    data = bytearray(data)
    for _ in range(rng.randint(1, 3)):
        op = rng.choice(["replace", "insert", "delete", "cut"])
        i = rng.randint(0, max(len(data) - 1, 0))
        if op == "replace" and data:
            data[i] = rng.randint(0, 255)
        elif op == "insert":
            data[i:i] = rng.randbytes(rng.randint(1, 8))
        elif op == "delete":
            del data[i:i + rng.randint(1, 16)]
        else:
            del data[i:]
    return bytes(data)


def csv_mutant(rng, data):
    lines = data.decode("utf-8").splitlines(keepends=True)
    body = [k for k, ln in enumerate(lines) if ln.strip() and not ln.startswith("#")]
    k = rng.choice(body)
    op = rng.choice(["cell", "cell", "duplicate", "drop", "drop_column"])
    if op == "cell":
        cells = lines[k].rstrip("\n").split(",")
        cells[rng.randint(0, len(cells) - 1)] = rng.choice(HOSTILE_TOKENS)
        lines[k] = ",".join(cells) + "\n"
    elif op == "duplicate":
        lines.insert(k, lines[k])
    elif op == "drop":
        del lines[k]
    else:
        col = rng.randint(0, lines[body[0]].count(","))
        lines = [",".join(c for j, c in enumerate(ln.rstrip("\n").split(",")) if j != col) + "\n"
                 if not ln.startswith("#") else ln for ln in lines]
    return "".join(lines).encode("utf-8")


def _json_paths(obj, path=()):
    yield path
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _json_paths(v, (*path, k))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _json_paths(v, (*path, i))


def json_mutant(rng, data):
    doc = json.loads(data)
    paths = [p for p in _json_paths(doc) if p]
    path = rng.choice(paths)
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    op = rng.choice(["replace", "replace", "scale", "delete"])
    token = "@@HOSTILE@@"
    if op == "scale" and isinstance(parent[path[-1]], (int, float)) \
            and not isinstance(parent[path[-1]], bool):
        parent[path[-1]] = parent[path[-1]] * rng.choice([-1.0, 0.0, 1e6, 1e300])
    elif op == "delete":
        del parent[path[-1]]
    else:
        parent[path[-1]] = token
    text = json.dumps(doc).replace(f'"{token}"', rng.choice(HOSTILE_JSON))
    return text.encode("utf-8")


def toml_mutant(rng, data):
    lines = data.decode("utf-8").splitlines(keepends=True)
    keyed = [k for k, ln in enumerate(lines) if " = " in ln]
    k = rng.choice(keyed)
    op = rng.choice(["value", "value", "value", "drop", "duplicate", "table"])
    if op == "value":
        lines[k] = lines[k].split(" = ")[0] + " = " + rng.choice(HOSTILE_TOML) + "\n"
    elif op == "drop":
        del lines[k]
    elif op == "duplicate":
        lines.insert(k, lines[k])
    else:
        lines.insert(k, rng.choice(["[nope]\n", "[sim]\n", "[experiment]\n"]))
    return "".join(lines).encode("utf-8")


def mutant(seed, structured, data):
    """A byte-wise or a structure-wise mutant of ``data``, a pure function of ``seed``."""
    rng = random.Random(seed)
    return byte_mutant(rng, data) if rng.random() < 0.5 else structured(rng, data)


# One integer per example: the mutant is a function of it, so Hypothesis's replay can never
# see the draws of one example change (strategies drawn inside the test did, once, in CI).
SEEDS = st.integers(0, 2**32 - 1)


def _workdir(tmp_path_factory):
    return tmp_path_factory.mktemp("fuzz")


# ----- the properties -------------------------------------------------------------------------
@_fuzz(30)
@given(seed=SEEDS)
def test_fit_on_mutated_sweeps(inputs, tmp_path_factory, seed):
    folder = _workdir(tmp_path_factory)
    (folder / "in.csv").write_bytes(mutant(seed, csv_mutant, inputs["sweeps"]))
    _check_contract(folder, ["fit", str(folder / "in.csv"), "-o", str(folder / "out.json")],
                    outputs=("out.json",))


def _map_queries(folder):
    m = str(folder / "m.json")
    return [
        ("inverse", ["inverse", m, "--units", "1", "--theta", "10", "--tl", "200", "--json"]),
        ("inverse", ["inverse", m, "--units", "1", "--theta", "-5", "--tl", "200", "--json",
                     "--extrapolate"]),
        ("forward", ["forward", m, "--units", "1", "--tl", "200", "--ts", "900", "--json"]),
        ("solve", ["solve", m, "--units", "1", "--given", "theta_unit=10", "--given", "tl=200",
                   "--json"]),
        ("plan", ["plan", m, "--units", "1", "--arc-radius", "40", "--no-twin", "--json",
                  "-o", str(folder / "plan.csv")]),
    ]


@_fuzz(40)
@given(seed=SEEDS)
def test_map_commands_on_mutated_maps(inputs, tmp_path_factory, seed):
    folder = _workdir(tmp_path_factory)
    (folder / "m.json").write_bytes(mutant(seed, json_mutant, inputs["map"]))
    for name, argv in _map_queries(folder):
        code, out = _check_contract(folder, argv, outputs=("plan.csv",))
        if code != 0:
            continue
        doc = json.loads(out)
        if name == "inverse":  # never a negative or non-finite tension
            assert doc["ts_g"] is not None and 0.0 <= doc["ts_g"] <= 1e5, doc
        if name in ("forward", "solve"):
            assert all(v is not None and abs(v) <= 90.0 for v in doc["theta_deg"].values()), doc
        if name == "solve":
            assert doc["ts_g"] is not None and 0.0 <= doc["ts_g"] <= 1e5, doc
        _fresh_outputs(folder, ("plan.csv",))


def _fresh_outputs(folder, names):
    for n in names:
        (folder / n).unlink(missing_ok=True)


@_fuzz(40)
@given(seed=SEEDS)
def test_plan_evaluate_on_mutated_configurations(inputs, tmp_path_factory, seed):
    folder = _workdir(tmp_path_factory)
    (folder / "c.csv").write_bytes(mutant(seed, csv_mutant, inputs["config"]))
    code, out = _check_contract(folder, ["plan", "evaluate", str(folder / "c.csv"),
                                         "--arc-radius", "40", "--json", "-o",
                                         str(folder / "scored.csv")], outputs=("scored.csv",))
    if code == 0:
        for step in json.loads(out)["steps"]:
            assert step["rss_mm"] is not None and math.isfinite(step["rss_mm"])


@_fuzz(15)
@given(seed=SEEDS)
def test_acquire_sim_on_mutated_bench_files(tmp_path_factory, seed):
    bench = mutant(seed, toml_mutant, BENCH)
    folder = _workdir(tmp_path_factory)
    (folder / "bench.toml").write_bytes(bench)
    code, out = _check_contract(folder, ["acquire", "--sim", "--config",
                                         str(folder / "bench.toml"), "-o", str(folder / "s.csv"),
                                         "--json", "--progress", "none"],
                                outputs=("s.csv",))
    if code == 0:  # nothing beyond the safety limit was ever commanded
        text = (folder / "s.csv").read_text()
        ts = [float(r.split(",")[4]) for r in text.splitlines()[3:] if r and r[0].isdigit()]
        assert ts and max(ts) <= 6000.0 + 1e-9
