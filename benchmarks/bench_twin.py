"""Benchmark of the digital twin: today's increment-by-increment stepping against the batched
twin (:mod:`bendmap.twin.batch`), side by side in one run, and the reference dataset.

    python3 benchmarks/bench_twin.py [--repeat N] [--no-demo]

- joint-steps per second: the same slow ramps (a validation-like loading history per chain)
  followed by ``theta_from_history`` chain by chain (today's path, and the baseline), by
  ``theta_from_ramps`` one chain per call (what ``TwinRobot.apply`` does) and by
  ``theta_from_ramps`` for 64 chains in one call;
- ``bendmap validate --robot twin --units 3 --approach mixed``: the validation run (methods
  built once beforehand, as the CLI builds them once), with ``TwinRobot.apply`` stepping as
  before and as now;
- ``bendmap demo`` (the whole run, both ways).

Old and new runs alternate (interleaved repeats); each ratio is the median of the per-repeat
ratios ``old / new`` (so > 1 means the new path is faster). The results are checked equal
before anything is timed.
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile
import time
from collections.abc import Callable, Iterator

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np
from _bench import emit, old_vs_new, row

from bendmap.errors import DataError
from bendmap.sweeps.table import TENSION_RANGE_G
from bendmap.twin.batch import increments_of_ramps, theta_from_ramps
from bendmap.twin.calibrate import error_table
from bendmap.twin.chain import step_joints, theta_from_history
from bendmap.twin.generate import reference_sweeps_text, sweeps_from_twin
from bendmap.twin.joints import joint_set_from_params
from bendmap.twin.params import shipped_twin_params
from bendmap.twin.robot import TwinRobot

P = shipped_twin_params()


def _reference_apply(self: TwinRobot, tl_g: float, ts_g: float) -> None:
    """``TwinRobot.apply`` as it was: every increment through ``step_joints``."""
    lo, hi = TENSION_RANGE_G
    if not all(np.isfinite(v) and lo <= v <= hi for v in (tl_g, ts_g)):
        raise DataError(f"tensions ({tl_g!r}, {ts_g!r}) outside {lo:g}..{hi:g} g")
    history = np.array([[self._tl, self._ts], [tl_g, ts_g]], float)
    self._state = theta_from_history(self._js, history, theta0_deg=self._state.theta_deg,
                                     step_g=self._step_g)
    self._tl, self._ts = float(tl_g), float(ts_g)


@contextlib.contextmanager
def reference_stepping() -> Iterator[None]:
    """Every TwinRobot steps increment by increment inside the block (today's twin)."""
    new = TwinRobot.apply
    TwinRobot.apply = _reference_apply  # type: ignore[method-assign]
    try:
        yield
    finally:
        TwinRobot.apply = new  # type: ignore[method-assign]


def _ramps(n_chain: int) -> tuple[list[int], np.ndarray, list[np.ndarray]]:
    """Chains of 1-3 units and a validation-like history: T_l, bend, release, bend again."""
    rng = np.random.default_rng(0)
    chains = [int(n) for n in rng.integers(1, 4, n_chain)]
    tl = rng.choice([150.0, 400.0, 800.0], n_chain)
    points = [np.column_stack([tl, tl])]
    for lo, hi in ((1.6, 3.4), (1.2, 1.8), (1.8, 3.0)):
        points.append(np.column_stack([tl, tl * rng.uniform(lo, hi, n_chain)]))
    return chains, tl, points


def joint_steps_rows(repeat: int) -> list[dict[str, object]]:
    chains, tl, points = _ramps(64)
    js = joint_set_from_params(P, chains)
    singles = [joint_set_from_params(P, [n]) for n in chains]
    owner = np.repeat(np.arange(len(chains)), chains)
    theta0 = step_joints(js, np.zeros(len(js)), tl[owner], tl[owner]).theta_deg
    cut = np.cumsum([0, *chains])
    steps = sum(int((increments_of_ramps(a, b, 1.0) * np.asarray(chains)).sum())
                for a, b in zip(points[:-1], points[1:], strict=True))

    def old() -> np.ndarray:
        out = []
        for c, sub in enumerate(singles):
            th = theta0[cut[c]:cut[c + 1]]
            for a, b in zip(points[:-1], points[1:], strict=True):
                th = theta_from_history(sub, np.array([a[c], b[c]]), theta0_deg=th).theta_deg
            out.append(th)
        return np.concatenate(out)

    def per_chain() -> np.ndarray:
        out = []
        for c, sub in enumerate(singles):
            th = theta0[cut[c]:cut[c + 1]]
            for a, b in zip(points[:-1], points[1:], strict=True):
                th = theta_from_ramps(sub, [chains[c]], th, a[c:c + 1], b[c:c + 1]).theta_deg
            out.append(th)
        return np.concatenate(out)

    def batched() -> np.ndarray:
        th = theta0
        for a, b in zip(points[:-1], points[1:], strict=True):
            th = theta_from_ramps(js, chains, th, a, b).theta_deg
        return th

    want = old()
    assert np.array_equal(per_chain(), want) and np.array_equal(batched(), want)
    rows = []
    for case, fn in (("theta_from_ramps, one chain per call", per_chain),
                     ("theta_from_ramps, 64 chains in one call", batched)):
        t_old, t_new, ratio = old_vs_new(old, fn, repeat)
        rows.append(row("twin throughput", "theta_from_history, chain by chain (today)",
                        steps / t_old, "joint-steps/s"))
        rows.append(row("twin throughput", case, steps / t_new, "joint-steps/s", ratio=ratio,
                        ratio_to="faster than today"))
    return rows


def validate_rows(repeat: int) -> list[dict[str, object]]:
    from bendmap.validation.protocol import run_validation
    from bendmap.validation.runs import method_for, robot_for
    from bendmap.validation.settings import ValidationSettings

    rows = []
    settings = ValidationSettings(approach="mixed")
    for name in ("bendmap", "paper"):
        method = method_for(name)

        def new(method: object = method) -> object:
            return run_validation(robot_for("twin", 3, seed=0), method, settings).rows

        def old(new: Callable[[], object] = new) -> object:
            with reference_stepping():
                return new()

        assert repr(old()) == repr(new())  # NaN-aware: rows not commanded hold NaN
        t_old, t_new, ratio = old_vs_new(old, new, repeat)
        case = f"validate --robot twin --units 3 --approach mixed --method {name}"
        rows.append(row("validation", case + " (today)", t_old, "s"))
        rows.append(row("validation", case, t_new, "s", ratio=ratio,
                        ratio_to="faster than today"))
    return rows


def demo_rows(repeat: int) -> list[dict[str, object]]:
    from bendmap.demo import run_demo

    def new() -> object:
        with tempfile.TemporaryDirectory() as out:
            res = run_demo(out, echo=lambda _: None)
        return res.timings_s

    def old() -> object:
        with reference_stepping():
            return new()

    t_old, t_new, ratio = old_vs_new(old, new, repeat)
    return [row("demo", "bendmap demo (today)", t_old, "s"),
            row("demo", "bendmap demo", t_new, "s", ratio=ratio, ratio_to="faster than today")]


def dataset_rows() -> list[dict[str, object]]:
    t0 = time.perf_counter()
    sw = sweeps_from_twin(P)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    text = reference_sweeps_text()
    t_txt = time.perf_counter() - t0
    t0 = time.perf_counter()
    error_table(P)
    t_err = time.perf_counter() - t0
    return [row("calibration", "error table (Tables 1-6, event-by-event branch)", 1e3 * t_err,
                "ms"),
            row("reference dataset", f"simulate 21 sweeps, 1 g steps ({len(sw)} rows)", t_sim,
                "s"),
            row("reference dataset", f"simulate + CSV text ({len(text.encode()) / 1e6:.2f} MB)",
                t_txt, "s")]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="interleaved repeats (default 3)")
    ap.add_argument("--no-demo", action="store_true", help="skip the demo (~30 s a pair)")
    args = ap.parse_args()
    rows = joint_steps_rows(args.repeat) + validate_rows(args.repeat)
    if not args.no_demo:
        rows += demo_rows(max(1, args.repeat - 1))
    emit(rows + dataset_rows())


if __name__ == "__main__":
    main()
