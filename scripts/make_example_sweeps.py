"""Write the placeholder example sweep file ``src/bendmap/data/reference_sweeps.csv``.

This is a small, synthetic, *plausible* sweep dataset for robots of n = 1, 2 and 3 units at the
paper's T_l levels (100, 200, 300, 500, 700, 900, 1000 g), with a bending sweep (T_s rising
from T_l until every unit has reached its stop) and a releasing sweep (T_s falling back to T_l)
per level. It is a stand-in until the digital twin produces a calibrated reference dataset; no
code in bendmap depends on its particular numbers.

How the curves are shaped (all numbers from the paper's tables, nothing measured):

- pre-bending: theta stays near 0 (a slight drift of 0.1 deg) while T_s rises from T_l to the
  onset T_s of Tables 1-3; then theta jumps to the table's theta after bending;
- bending: T_s(theta) passes through the onset point and through the T_s that Tables 4-6 give
  at theta = 8, 12, 16 deg (linear in T_l through the table's T_l = 150, 400, 800 g values,
  extrapolated linearly outside), then steepens towards the stop at 19.1 deg; the curve is a
  monotone cubic (PCHIP) through these anchors, except the middle unit of the 3-unit robot,
  which is bilinear with a smoothed knee at 12.5 deg (the paper fits it with two polynomials);
- stop: theta stays at 19.1 deg while T_s keeps rising until every unit of the chain is there;
- release: theta holds at the stop until T_s has fallen by a friction margin (35 % of the
  bending range), then falls linearly with T_s to a residual angle of half the onset angle;
- noise: Gaussian, sigma 0.2 deg on theta plus a slow wiggle of 0.15 deg, sigma 4 g on T_s.

Cells missing in the tables (the T_l = 100 g onsets) are filled with plausible guesses listed
in ``ONSET_FILL``. Deterministic: a fixed seed, so the same script writes the same bytes.

Run from the repository root::

    python3 scripts/make_example_sweeps.py [--out PATH]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from scipy.interpolate import PchipInterpolator

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from bendmap import paper  # noqa: E402
from bendmap.sweeps import sweeps_from_columns, write_sweeps  # noqa: E402
from bendmap.units import unit_names  # noqa: E402

SEED = 20250630
TL_LEVELS_G = (100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0)
THETA_STOP_DEG = 19.1
N_BEND = 200
N_RELEASE = 100
THETA_NOISE_DEG = 0.2
WIGGLE_DEG = 0.15
TS_NOISE_G = 4.0
#: (n_units, unit, tl_g) -> (ts_onset_g, theta_after_deg) where the tables have no value.
ONSET_FILL = {
    (1, "unit", 100.0): (140.0, 2.0),
    (2, "distal", 100.0): (150.0, 2.0),
    (3, "distal", 100.0): (178.0, 2.5),
    (3, "middle", 100.0): (165.0, 2.5),
    (3, "proximal", 100.0): (160.0, 2.0),
}


def onset_of(n: int, unit: str, tl: float) -> tuple[float, float]:
    """(ts_onset_g, theta_after_deg) from Tables 1-3, or the fill value."""
    if (n, unit, tl) in ONSET_FILL:
        return ONSET_FILL[(n, unit, tl)]
    t = paper.onset_table(n)
    m = (t["unit"] == unit) & (t["tl_g"] == tl)
    ts, th = float(t["ts_onset_g"][m][0]), float(t["theta_after_deg"][m][0])
    return ts, th


def anchor_ts(n: int, unit: str, theta: float, tl: float) -> float:
    """T_s at ``theta`` from Tables 4-6, linear in T_l (extrapolated by the end segments)."""
    t = paper.inverse_statics_table(n)
    m = (t["unit"] == unit) & (t["theta_target_deg"] == theta)
    x, y = t["tl_g"][m], t["ts_g"][m]
    order = np.argsort(x)
    x, y = x[order], y[order]
    j = int(np.clip(np.searchsorted(x, tl) - 1, 0, len(x) - 2))
    return float(y[j] + (y[j + 1] - y[j]) * (tl - x[j]) / (x[j + 1] - x[j]))


def bend_curve(n: int, unit: str, tl: float):
    """The noiseless bending branch: (theta_after, ts_onset, ts(theta) callable)."""
    ts_on, th_on = onset_of(n, unit, tl)
    thetas = [th_on, 8.0, 12.0, 16.0]
    ts = [ts_on] + [anchor_ts(n, unit, th, tl) for th in (8.0, 12.0, 16.0)]
    ts.append(ts[3] + 1.4 * (ts[3] - ts[2]) * (THETA_STOP_DEG - 16.0) / 4.0)
    thetas.append(THETA_STOP_DEG)
    th, y = np.asarray(thetas), np.asarray(ts)
    for i in range(1, len(y)):  # keep it rising at >= 30 g/deg
        y[i] = max(y[i], y[i - 1] + 30.0 * (th[i] - th[i - 1]))
    if (n, unit) == (3, "middle"):
        knee, width = 12.5, 0.25
        s1 = (y[2] - y[0]) / (12.0 - th_on)
        y_knee = y[0] + s1 * (knee - th_on)
        s2 = (y[3] - y_knee) / (16.0 - knee)

        def f(x):
            z = (np.asarray(x, dtype=float) - knee) / width
            soft = width * np.logaddexp(0.0, z)
            return y[0] + s1 * (np.asarray(x) - th_on) + (s2 - s1) * soft
        return th_on, ts_on, f
    return th_on, ts_on, PchipInterpolator(th, y)


def chain_sweeps(n: int, tl: float, rng: np.random.Generator, sweep_id: int) -> dict:
    """Rows of one bending and one releasing sweep of an n-unit robot at ``tl``."""
    names = unit_names(n)
    curves = {u: bend_curve(n, u, tl) for u in names}
    grid = np.linspace(0.0, THETA_STOP_DEG, 4001)
    ts_stop = {u: float(c[2](THETA_STOP_DEG)) for u, c in curves.items()}
    ts_end = max(ts_stop.values())
    ts_end += 0.06 * (ts_end - tl)
    rows: dict[str, list] = {k: [] for k in (
        "n_units", "unit", "direction", "tl_g", "ts_g", "theta_deg", "sweep_id", "sample")}

    def emit(direction: str, sid: int, ts_true: np.ndarray, theta_of) -> None:
        ts_meas = ts_true + rng.normal(0.0, TS_NOISE_G, ts_true.size)
        phase = rng.uniform(0, 2 * np.pi)
        for u in names:
            th = theta_of(u, ts_true)
            th = th + rng.normal(0.0, THETA_NOISE_DEG, th.size)
            th = th + WIGGLE_DEG * np.sin(np.linspace(0, 5 * np.pi, th.size) + phase)
            th = np.clip(th, -4.9, 24.9)
            rows["n_units"] += [n] * th.size
            rows["unit"] += [u] * th.size
            rows["direction"] += [direction] * th.size
            rows["tl_g"] += [tl] * th.size
            rows["ts_g"] += list(np.maximum(ts_meas, 0.0))
            rows["theta_deg"] += list(th)
            rows["sweep_id"] += [sid] * th.size
            rows["sample"] += list(range(th.size))

    def theta_bend(u: str, ts: np.ndarray) -> np.ndarray:
        th_on, ts_on, f = curves[u]
        g = grid[grid >= th_on]
        ts_g = f(g)
        bent = np.interp(ts, ts_g, g, left=th_on, right=THETA_STOP_DEG)
        pre = 0.1 * (ts - tl) / (ts_on - tl)
        return np.where(ts < ts_on, pre, bent)

    def theta_release(u: str, ts: np.ndarray) -> np.ndarray:
        th_on = curves[u][0]
        top = ts_stop[u] - 0.35 * (ts_stop[u] - tl)
        bottom = tl + 0.1 * (top - tl)
        res = 0.5 * th_on
        frac = np.clip((ts - bottom) / (top - bottom), 0.0, 1.0)
        return res + (THETA_STOP_DEG - res) * frac

    emit("bend", sweep_id, np.linspace(tl, ts_end, N_BEND), theta_bend)
    emit("release", sweep_id + 1, np.linspace(ts_end, tl, N_RELEASE), theta_release)
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path,
                        default=ROOT / "src" / "bendmap" / "data" / "reference_sweeps.csv")
    args = parser.parse_args(argv)
    rng = np.random.default_rng(SEED)
    cols: dict[str, list] = {}
    sid = 0
    for n in (1, 2, 3):
        for tl in TL_LEVELS_G:
            part = chain_sweeps(n, tl, rng, sid)
            sid += 2
            for k, v in part.items():
                cols.setdefault(k, []).extend(v)
    arrays = {k: np.asarray(v) for k, v in cols.items()}
    sweeps = sweeps_from_columns(arrays, source="make_example_sweeps")
    write_sweeps(args.out, sweeps, comments=(
        "PLACEHOLDER synthetic sweeps for bendmap (not measured data).",
        f"Written by scripts/make_example_sweeps.py (seed {SEED}); shaped after Kim & Wi 2025, "
        "Tables 1-6.",
        "Units: tl_g, ts_g in gram-force; theta_deg in degrees.",
    ))
    print(f"wrote {args.out} ({len(sweeps)} rows)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
