"""Speed of the composed multi-section statics (``SectionsMap``), each case against the
strongest implementation it replaces.

    python3 benchmarks/bench_sections.py [--sections 4] [--repeat 5] [--n 20000] [--queries 1000]

- batched forward of an S-section robot [queries/s]: the forward pass as of c56260e
  (``bench_sections_baseline.old_theta_from_chain``: every pass-through pair's capstan factor
  and loads recomputed per joint) and the new one (prefix sums of the pairs' loads, the unit
  maps' solve called without re-checking its arguments), checked equal to 1e-9 deg first;
- inverse of all S sections [ms per query]: the one-query Newton on the exact Jacobian
  (``ts_from_section_bend`` in a loop, plain Python) and the batched one
  (``ts_from_section_bends``, all queries together), on the same feasible targets (bends of
  random tensions) where the one-query Newton converges without its slow search (the others
  are counted and left out: both paths hand them to the same search).
Old and new runs alternate (interleaved repeats); the ratio is the median of the per-repeat
ratios old / new. The map is fitted to noise-free twin sweeps first (a few tens of seconds).
"""

from __future__ import annotations

import argparse

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np
from _bench import emit, old_vs_new, row
from bench_sections_baseline import old_theta_from_chain

from bendmap.robot import default_robot
from bendmap.statics.section_chain import theta_from_chain
from bendmap.statics.section_chain_scalar import start_ts_scalar
from bendmap.statics.section_newton import newton_scalar
from bendmap.statics.sections import sections_map_from_sweeps
from bendmap.twin.noise import NOISE_FREE
from bendmap.twin.section_sweeps import section_sweeps_from_twin


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sections", type=int, default=4)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--n", type=int, default=20000, help="forward batch (default 20000)")
    ap.add_argument("--queries", type=int, default=1000, help="inverse queries (default 1000)")
    args = ap.parse_args(argv)
    desc = default_robot(args.sections)
    sw = section_sweeps_from_twin(desc, noise=NOISE_FREE, record_every_g=6.0, step_g=2.0)
    smap = sections_map_from_sweeps(sw, desc.hole_radius_mm)
    rng = np.random.default_rng(0)
    s, chain = args.sections, smap.chain
    tl = rng.uniform(150, 450, (args.n, s))
    ts = tl * rng.uniform(0.6, 3.0, (args.n, s))
    a, b = old_theta_from_chain(chain, tl, ts), theta_from_chain(chain, tl, ts)
    assert np.array_equal(np.isnan(a), np.isnan(b)), "forward NaNs differ from the baseline"
    assert np.nanmax(np.abs(a - b)) < 1e-9, "forward differs from the baseline"
    t_old, t_new, ratio = old_vs_new(lambda: old_theta_from_chain(chain, tl, ts),
                                      lambda: smap.forward(tl, ts, errors="nan"), args.repeat)
    rows = [row("sections", f"forward S={s} old", args.n / t_old, "queries/s"),
            row("sections", f"forward S={s} new", args.n / t_new, "queries/s", ratio=ratio,
                ratio_to="old")]
    m = min(args.n, 2 * args.queries)
    fw = smap.forward(tl[:m], ts[:m], errors="nan")
    cand = np.flatnonzero(np.isfinite(fw.theta_deg).all(1))[:args.queries]
    conv = [i for i in cand if newton_scalar(
        chain, fw.section_bend_deg[i].tolist(), tl[i].tolist(),
        [start_ts_scalar(chain, j, float(fw.section_bend_deg[i, j]), float(tl[i, j]))
         for j in range(s)], 1e-5)[1] is not None]
    bend, tl_q = fw.section_bend_deg[conv], tl[conv]

    def one_by_one() -> np.ndarray:
        return np.array([smap.ts_from_section_bend(x, t) for x, t in zip(bend, tl_q, strict=True)])

    def batched() -> np.ndarray:
        return smap.ts_from_section_bends(bend, tl_q)

    np.testing.assert_allclose(batched(), one_by_one(), atol=1e-3)
    t_old, t_new, ratio = old_vs_new(one_by_one, batched, max(1, args.repeat // 2))
    k = len(conv)
    rows += [row("sections", f"inverse S={s} one query ({k} targets, {len(cand) - k} left out)",
                 1e3 * t_old / k, "ms/query"),
             row("sections", f"inverse S={s} batched ({k} targets)", 1e3 * t_new / k,
                 "ms/query", ratio=ratio, ratio_to="one query")]
    emit(rows)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
