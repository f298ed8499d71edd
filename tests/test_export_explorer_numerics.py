"""The explorer's ported library routines (solveLinear, cond2, brentq, the two max rules)
against the numpy and scipy functions they port, run by node."""

from __future__ import annotations

import json
import math
import subprocess

import numpy as np
import pytest
from scipy.optimize import brentq

from _browser import NODE, needs_node
from bendmap.export.explorer_numerics import NUMERICS
from bendmap.export.explorer_sections_inverse import SECTIONS_INVERSE


def _js(expression: str) -> object:
    """The value (as JSON; NaN as null) of ``expression`` after the routines."""
    js = NUMERICS + f"console.log(JSON.stringify({expression}));\n"
    out = subprocess.run([NODE, "-"], input=js, capture_output=True, text=True, timeout=60,
                         check=True)
    return json.loads(out.stdout)


def test_the_inverse_carries_the_routines():
    for name in ("solveLinear", "cond2", "brentq"):
        assert f"function {name}(" in NUMERICS
    assert NUMERICS in SECTIONS_INVERSE


@needs_node
def test_solve_linear_and_cond_equal_numpy():
    rng = np.random.default_rng(7)
    mats = [rng.normal(size=(n, n)) for n in (1, 2, 3, 4)] + [np.array([[1e-3, 1.0], [1.0, 1.0]])]
    rhs = [rng.normal(size=a.shape[0]) for a in mats]
    a_js, b_js = json.dumps([a.tolist() for a in mats]), json.dumps([b.tolist() for b in rhs])
    got = _js(f"[{a_js}.map((a, i) => solveLinear(a, {b_js}[i])), {a_js}.map(cond2)]")
    for a, b, x, c in zip(mats, rhs, got[0], got[1], strict=True):
        np.testing.assert_allclose(x, np.linalg.solve(a, b), rtol=1e-12, atol=1e-12)
        assert c == pytest.approx(np.linalg.cond(a), rel=1e-10)
    assert _js("solveLinear([[1, 2], [2, 4]], [1, 1])") is None  # singular


@needs_node
def test_brentq_equals_scipy():
    cases = [("(x) => x * x * x - 2 * x - 5", lambda x: x**3 - 2 * x - 5, 2.0, 3.0),
             ("(x) => Math.cos(x) - x", lambda x: math.cos(x) - x, 0.0, 1.0),
             ("(x) => Math.exp(x) - 1000", lambda x: math.exp(x) - 1000, 0.0, 20.0)]
    got = _js("[" + ", ".join(f"brentq({f}, {a}, {b}, 1e-6)" for f, _, a, b in cases) + "]")
    for (_, f, a, b), x in zip(cases, got, strict=True):
        assert x == pytest.approx(brentq(f, a, b, xtol=1e-6), rel=0, abs=1e-12)


@needs_node
def test_the_two_max_rules_on_nan():
    # Python's max() keeps the first item when a NaN comes later; numpy's max is NaN
    got = _js("[pyMax([1, NaN]), pyMax([2, 1]), npMax([1, NaN]), npMax([2, 3]), zeros(3)]")
    assert got == [max([1.0, math.nan]), 2, None, 3, [0, 0, 0]]
