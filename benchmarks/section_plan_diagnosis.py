"""Why a multi-section plan reaches far from what it planned (issue 13): the gap decomposed by
cause on one path, for one or more planners.

    python benchmarks/section_plan_diagnosis.py [--path transoral] [--planners sections-ftl,sections-history]
        [--step-g G] [--refine-g G|off]

For each planner (mean ``rss_mm`` over the steps with a unit outside [mm]):

- ``planned``: the planner's own prediction (the map from rest; ``sections-history``: its
  history-aware prediction);
- ``model from rest``: the composed bending forward at each step's tensions with the channel's
  joints held straight (``SectionsRelease.forward_free``), no history;
- ``twin from rest``: the twin brought from rest (``T_s = T_l`` at each section's ``T_l``, then
  ``T_s``) to each step's tensions, step by step with no history: against ``model from rest``,
  the map's static error at the plan's own tensions;
- ``direct`` / ``auto`` / ``relax`` / ``relax-insert``: the twin driven through the whole
  schedule (:func:`verify_sections_plan`, with the twin's tendon-friction scatter; sensor and
  trial noise are off);
- the same split over the steps whose tensions move monotonically (no ``T_s`` falls, no ``T_l``
  rises: the bending branch) and the others;
- ``model <approach>``: the history-aware forward (:mod:`bendmap.statics.section_release`) on
  the same schedule (:func:`predicted_theta_from_plan`): what a planner that knows the
  releasing branches predicts.

The twin moves in the verifier's increments, ``--step-g`` and ``--refine-g`` (default
``planning.sections_verify.VERIFY_STEP_G`` and ``VERIFY_REFINE_G``; the twin from rest was a
fixed 10 g). The map and its releasing branches are fitted from twin sweeps once and cached
(``BENDMAP_CACHE``, else ``XDG_CACHE_HOME``, else ``~/.cache``: ``bendmap plan``'s cache).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent / "src"))
sys.path.insert(0, str(HERE))

from _bench import add_verification_args  # noqa: E402
from bench_plan_sections import PATHS, refine_label  # noqa: E402

from bendmap.planning.scoring import scores_from_theta  # noqa: E402
from bendmap.planning.sections_history import HISTORY_APPROACHES, predicted_theta_from_plan  # noqa: E402
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps, unit_of  # noqa: E402
from bendmap.planning.sections_registry import (  # noqa: E402
    cached_sections_release,
    default_cache_folder,
    get_sections_planner,
    needs_release,
)
from bendmap.planning.sections_verify import APPROACHES, verify_sections_plan  # noqa: E402
from bendmap.robot import default_robot  # noqa: E402
from bendmap.twin.multisection import joints_from_description, move_sections, relaxed_state  # noqa: E402
from bendmap.twin.noise import NOISE_FREE  # noqa: E402
from bendmap.twin.propagation import PropagationParams  # noqa: E402


def from_rest_rss(plan, steps, desc, unit, step_g, refine_g):
    """Each step reached from rest on a fresh noise-free twin (no history, no mu scatter), in
    increments of ``step_g`` refined to ``refine_g`` [gf] (None: not refined)."""
    out = []
    for st, ps in zip(steps, plan.steps, strict=True):
        joints = joints_from_description(desc, propagation=PropagationParams(mu_sd=0.0),
                                         noise=NOISE_FREE)
        clamp = ~st.outside[None]
        state = relaxed_state(joints, np.full((1, desc.n_sections, 2), REST_TL_G), clamp)
        new = np.stack([np.asarray(ps.tl_g), np.asarray(ps.ts_g)], axis=1)[None]
        mid = new.copy()
        mid[..., 1] = mid[..., 0]
        for target in (mid, new):
            state = move_sections(joints, state, target, step_g=step_g, clamp=clamp,
                                  refine_g=refine_g)
        theta = np.where(st.outside, state.theta_deg[0], 0.0)
        out.append(scores_from_theta(theta, st.insertion, unit=unit).rss_mm)
    return np.array(out)


def model_rss(rel, steps, x, unit, approach):
    """The history-aware forward's rss (K,) of the schedule ``x`` (K, 2 S) with ``approach``."""
    theta = predicted_theta_from_plan(rel, steps, x, approach)
    return np.array([scores_from_theta(t, st.insertion, unit=unit).rss_mm
                     for t, st in zip(theta, steps, strict=True)])


def model_from_rest_rss(rel, steps, x, unit):
    """The bending forward's rss (K,) at each step's tensions, the channel's joints straight."""
    s = x.shape[1] // 2
    return np.array([scores_from_theta(np.nan_to_num(rel.forward_free(xi[None, :s], xi[None, s:],
                                                                      st.n_outside)[0]),
                                       st.insertion, unit=unit).rss_mm
                     for xi, st in zip(x, steps, strict=True)])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--path", default="transoral", choices=sorted(PATHS))
    ap.add_argument("--planners", default="sections-ftl,sections-history")
    add_verification_args(ap)
    args = ap.parse_args()
    cache = default_cache_folder()
    desc = default_robot(4)
    rel = cached_sections_release(desc, cache)
    path = PATHS[args.path]()
    steps = sections_insertion_steps(path, desc)
    unit = unit_of(desc)
    out = np.array([st.n_outside > 0 for st in steps])
    print(f"path {args.path}, 4 sections x 3 units, {int(out.sum())} steps with a unit outside; "
          f"twin step_g {args.step_g:g} g, refine_g {refine_label(args.refine_g)}")
    models = HISTORY_APPROACHES
    head = (["planned", "model from rest", "twin from rest"] + list(APPROACHES)
            + [f"model {a}" for a in models])
    print("| planner | steps | " + " | ".join(head) + " |")
    print("| --- " * (len(head) + 2) + "|")
    for name in args.planners.split(","):
        plan = get_sections_planner(name)(path, rel if needs_release(name) else rel.smap, desc)
        x = np.array([s.tl_g + s.ts_g for s in plan.steps])
        s = desc.n_sections
        prev = np.vstack([np.full((1, 2 * s), REST_TL_G), x[:-1]])
        mono = ~(((x[:, s:] - prev[:, s:]) < -1e-6).any(1) | ((x[:, :s] - prev[:, :s]) > 1e-6).any(1))
        cols = {"planned": np.array([p.rss_mm for p in plan.steps]),
                "model from rest": model_from_rest_rss(rel, steps, x, unit),
                "twin from rest": from_rest_rss(plan, steps, desc, unit, args.step_g,
                                                args.refine_g)}
        for a in APPROACHES:
            v = verify_sections_plan(plan, path, desc, approach=a, step_g=args.step_g,
                                     refine_g=args.refine_g)
            cols[a] = np.array([p.reached.rss_mm for p in v.steps])
        for a in models:
            cols[f"model {a}"] = model_rss(rel, steps, x, unit, a)
        for label, sel in (("all", out), ("monotone", out & mono), ("non-monotone", out & ~mono)):
            cells = " | ".join(f"{np.mean(v[sel]):.2f}" for v in cols.values())
            print(f"| {name} | {label} ({int(sel.sum())}) | {cells} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
