"""How far the studies' fast fit drifts from the exact fit (docs/studies.md, "The fast fit").

The procedure of ``tests/test_studies_fit.py``, measured rather than asserted: the largest
drift (:func:`bendmap.studies.fit.drift_from_maps`) of the fast fit's map from the exact
fit's (``bendmap fit``, NNLS fallback) and of both from the SLSQP fallback's (the fit before
NNLS became the default), on the reference sweeps and on as-built robots of seed 1 (paper
protocol, 3 units); then the validation mean % errors of the exact and fast study fits on
the 2-unit small protocol (robots of seed 5).

    python3 benchmarks/fit_drift.py [--robots 8] [--validation-robots 6]
"""

from __future__ import annotations

import argparse

import _bench  # noqa: F401  (puts the tree's src first)
import numpy as np

from bendmap.reference import reference_sweeps
from bendmap.statics.fit_settings import FitSettings
from bendmap.statics.map import map_from_sweeps
from bendmap.studies.fit import drift_from_maps, fit_settings
from bendmap.studies.montecarlo import MonteCarloConfig, calibrate, robot_row
from bendmap.studies.protocol import PAPER_PROTOCOL, StudyProtocol
from bendmap.studies.scatter import params_from_scatter, robot_seeds
from bendmap.twin.params import shipped_twin_params

#: The small protocol of the validation test (tests/test_studies_fit.py).
SMALL = StudyProtocol(tl_levels_g=(100.0, 500.0, 1000.0), theta_deg=(8.0, 14.0),
                      tl_g=(150.0, 400.0), approaches=("bend", "mixed"))


def _robot_sweeps(index: int):
    s_params, s_sweeps, _, _ = (int(v) for v in robot_seeds(1, index).generate_state(4))
    params = params_from_scatter(shipped_twin_params(), MonteCarloConfig().scatter,
                                 np.random.default_rng(s_params))
    return calibrate(params, 3, PAPER_PROTOCOL, s_sweeps)


def _rmse_rise_pct(a, b) -> float:
    """Largest relative RMSE of a curve of map ``a`` above the same curve of map ``b`` [%]."""
    return max(100.0 * (ca.rmse_g / cb.rmse_g - 1.0)
               for ua, ub in zip(a.unit_maps, b.unit_maps, strict=True)
               for ca, cb in zip(ua.curves, ub.curves, strict=True))


def drift_line(name: str, sw) -> str:
    exact, fast = map_from_sweeps(sw), map_from_sweeps(sw, fit_settings("fast"))
    slsqp = map_from_sweeps(sw, FitSettings(monotone_solver="slsqp"))
    d = drift_from_maps(fast, exact)
    e_s = drift_from_maps(exact, slsqp)
    f_s = drift_from_maps(fast, slsqp)
    return (f"| {name} | {d.ts_g:.1f} | {d.r2:.1e} | {d.rmse_pct:.3f} | {d.order_changes} of "
            f"{d.curves} | {e_s.ts_g:.1f} | {f_s.ts_g:.1f} | {_rmse_rise_pct(fast, slsqp):+.3f} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robots", type=int, default=8)
    ap.add_argument("--validation-robots", type=int, default=6)
    args = ap.parse_args()
    print("| sweeps | fast - exact T_s [g] | R^2 | RMSE [%] | order changes | exact - SLSQP "
          "T_s [g] | fast - SLSQP T_s [g] | fast RMSE above SLSQP's, largest [%] |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    print(drift_line("reference", reference_sweeps()), flush=True)
    for i in range(args.robots):
        print(drift_line(f"robot {i} of seed 1", _robot_sweeps(i)), flush=True)
    print()
    print("| robot of seed 5 (2 units, small protocol) | largest |fast - exact| validation "
          "[points] | column |")
    print("| --- | ---: | --- |")
    for i in range(args.validation_robots):
        rows = {fit: robot_row(i, MonteCarloConfig(n_units=2, robots=args.validation_robots,
                                                   seed=5, protocol=SMALL, fit=fit))
                for fit in ("exact", "fast")}
        cols = [k for k in rows["exact"].values if k.startswith("validation_")]
        d = {k: abs(rows["exact"].values[k] - rows["fast"].values[k]) for k in cols}
        k = max(d, key=d.__getitem__)
        print(f"| {i} | {d[k]:.3f} | {k} |", flush=True)


if __name__ == "__main__":
    main()
