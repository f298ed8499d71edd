"""Where the composed map and the twin disagree, joint by joint, on a multi-section plan (issue 13).

    python benchmarks/section_plan_joints.py [--path transoral] [--planner sections-history]
        [--from-step 25] [--min-deg 2] [--schedule X.npy] [--calibration-wrap on|off]
        [--step-g G] [--refine-g G|off]
    python benchmarks/section_plan_joints.py --onsets
    python benchmarks/section_plan_joints.py --reached [--min-deg 3]

For every step of the plan (``--schedule``: a saved (K, 2 S) schedule instead of planning),
each joint outside the channel, brought from rest (every section at ``T_s = T_l = 200 g``, the
channel's joints straight) to the step's tensions along a straight ramp (the last leg of
``relax-insert``, no history), on the verification twin and on the map
(``SectionsRelease.forward_free``). Printed per step: every joint whose angles differ by more
than ``--min-deg``, with the map's equivalent pair at the joint (``lo`` = the smaller tension,
``hi`` the larger, every pair at its section's entry), the map's observed onset T_s at ``lo``
and the twin's own pair at the joint (its tendons' tensions there). Then a summary of the
angle error split by the map's regime (dead band: ``|theta_map| < 0.5 deg``) and by the number
of sections whose tendons cross the joint. ``--onsets``: every unit's observed onset ratio
``T_s / T_l`` over its levels, at its section's entry (as the map holds it) and at the joint
(the calibration's in-section wrap taken off: ``statics.section_wrap``). The twin moves in
the verifier's increments, ``--step-g`` and ``--refine-g`` (default
``planning.sections_verify.VERIFY_STEP_G`` and ``VERIFY_REFINE_G``; they were a fixed 10 g).
"""

from __future__ import annotations

import argparse

import numpy as np
from _bench import add_verification_args  # (puts the tree's src first)
from bench_plan_sections import PATHS  # noqa: E402

from bendmap.naming import N_PER_G  # noqa: E402
from bendmap.planning.scoring import scores_from_theta  # noqa: E402
from bendmap.planning.sections_insertion import REST_TL_G, sections_insertion_steps, unit_of  # noqa: E402
from bendmap.planning.sections_registry import (  # noqa: E402
    PLANNING_CALIBRATION_WRAP,
    cached_sections_release,
    default_cache_folder,
    get_sections_planner,
    needs_release,
    with_calibration_wrap,
)
from bendmap.planning.sections_verify import twin_joints  # noqa: E402
from bendmap.robot import default_robot  # noqa: E402
from bendmap.statics.section_release import excess_from_tensions  # noqa: E402
from bendmap.twin.multisection import move_sections, relaxed_state  # noqa: E402
from bendmap.twin.propagation import loads_from_tensions  # noqa: E402

DEAD_DEG = 0.5


def twin_from_rest(desc, st, x, joints, step_g, refine_g):
    """Angles (J,) and the twin's (lo, hi) pair at every joint (J,) [gf] after the ramp from
    rest, in increments of ``step_g`` refined to ``refine_g`` [gf] (None: not refined)."""
    s = desc.n_sections
    clamp = ~st.outside[None]
    state = relaxed_state(joints, np.full((1, s, 2), REST_TL_G), clamp)
    new = np.stack([x[:s], x[s:]], axis=1)[None]
    state = move_sections(joints, state, new, step_g=step_g, clamp=clamp, refine_g=refine_g)
    m, n = loads_from_tensions(joints.layout, state.tension_g)
    arm = joints.layout.arm_mm[joints.layout.section_of_joint]
    mg, ng = m[0] / N_PER_G / arm, n[0] / N_PER_G
    return state.theta_deg[0], (ng - np.abs(mg)) / 2, (ng + np.abs(mg)) / 2


def onset_ratios(rel):
    """Per section and unit: the observed onset ratio ``T_s / T_l`` over the levels at the
    section's entry, and at the joint with the wrap its section's proximal units have there
    (``statics.section_wrap.calibration_wrap_rad``): min-max of each."""
    from bendmap.statics.section_wrap import calibration_wrap_rad

    mu = rel.smap.mu
    print("| section | unit | onset ratio at the entry | at the joint |")
    print("| --- | --- | --- | --- |")
    for j, units in enumerate(rel.smap.chain.units):
        for u, um in enumerate(units):
            lv, on = um.levels_g.astype(float), um.ts_onset_g.astype(float)
            w = calibration_wrap_rad(units[u + 1:], lv, on - 1.0)  # just before the onset
            r, rj = on / lv, on / lv * np.exp(-2 * mu * w)
            print(f"| s{j + 1} | {u} | {r.min():.2f}-{r.max():.2f} | {rj.min():.2f}-{rj.max():.2f} |")


def reached_against_predicted(rel, path, desc, steps, plan, from_step, min_deg, step_g,
                              refine_g):
    """The plan verified on the twin (relax-insert): every outside joint whose reached angle is
    off its predicted one (the plan's, history-aware) by more than ``min_deg``, and the squared
    error split by whether the prediction holds the joint off its bending branch."""
    from bendmap.planning.sections_verify import verify_sections_plan

    s = desc.n_sections
    ver = verify_sections_plan(plan, path, desc, approach="relax-insert", step_g=step_g,
                               refine_g=refine_g)
    print(f"reached (relax-insert) {ver.summary()['reached_mean_rss_mm']:.2f} mm")
    print("| step | joint | predicted [deg] | reached [deg] | bending forward [deg] |")
    print("| --- | --- | --- | --- | --- |")
    rows = []
    for k, (st, p) in enumerate(zip(steps, ver.steps, strict=True)):
        if k + 1 < from_step or not st.n_outside:
            continue
        x = np.array([p.tl_g + p.ts_g])
        tb = np.nan_to_num(rel.forward_free(x[:, :s], x[:, s:], st.n_outside)[0])
        for m in range(st.n_outside):
            pred, got = p.theta_deg[m], p.reached.theta_deg[m]
            rows.append((got - pred, abs(pred - tb[m]) > 0.3))
            if abs(got - pred) > min_deg:
                print(f"| {k + 1} | {rel.smap.unit_names[m]} | {pred:.2f} | {got:.2f} | "
                      f"{tb[m]:.2f} |")
    e = np.array([r[0] for r in rows])
    held = np.array([r[1] for r in rows])
    for lab, sel in (("held off the bending branch", held), ("on the bending branch", ~held)):
        print(f"{lab}: {int(sel.sum())} joint-steps, share of the squared error "
              f"{np.sum(e[sel] ** 2) / np.sum(e ** 2):.2f}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--path", default="transoral", choices=sorted(PATHS))
    ap.add_argument("--planner", default="sections-history")
    ap.add_argument("--from-step", type=int, default=25)
    ap.add_argument("--min-deg", type=float, default=2.0)
    ap.add_argument("--schedule", default="", help="a saved (K, 2 S) .npy schedule")
    ap.add_argument("--save", default="", help="save the plan's schedule to this .npy")
    ap.add_argument("--calibration-wrap", choices=("on", "off"),
                    default="on" if PLANNING_CALIBRATION_WRAP else "off",
                    help="the composed map's calibration-wrap correction (default: bendmap plan's)")
    ap.add_argument("--reached", action="store_true",
                    help="verify the plan on the twin and print the joints it reaches off its "
                    "prediction (with its history), then stop")
    ap.add_argument("--onsets", action="store_true",
                    help="print the units' onset ratios at the entry and at the joint, and stop")
    add_verification_args(ap)
    args = ap.parse_args()
    cache = default_cache_folder()
    desc = default_robot(4)
    rel = with_calibration_wrap(cached_sections_release(desc, cache),
                                args.calibration_wrap == "on")
    if args.onsets:
        onset_ratios(rel)
        return 0
    path = PATHS[args.path]()
    steps = sections_insertion_steps(path, desc)
    unit = unit_of(desc)
    s = desc.n_sections
    if args.schedule:
        x = np.load(args.schedule)
    else:
        plan = get_sections_planner(args.planner)(path, rel if needs_release(args.planner)
                                                  else rel.smap, desc)
        x = np.array([p.tl_g + p.ts_g for p in plan.steps])
        if args.save:
            np.save(args.save, x)
        if args.reached:
            reached_against_predicted(rel, path, desc, steps, plan, args.from_step, args.min_deg,
                                      args.step_g, args.refine_g)
            return 0
    joints = twin_joints(desc)
    maps = rel.smap.chain.joint_maps()
    names = rel.smap.unit_names
    sec_of = np.asarray(rel.smap.chain.section_of_joint)
    rows = []
    rss = []
    print(f"path {args.path}, planner {args.planner}; joints off by > {args.min_deg} deg from "
          f"step {args.from_step}; twin step_g {args.step_g:g} g, refine_g "
          f"{'off' if args.refine_g is None else f'{args.refine_g:g} g'}")
    print("| step | joint | crossing | map [deg] | twin [deg] | map lo / hi [g] | map onset T_s "
          "at lo [g] | twin lo / hi [g] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for k, st in enumerate(steps):
        if not st.n_outside:
            continue
        xi = x[k]
        th_map = np.nan_to_num(rel.forward_free(xi[None, :s], xi[None, s:], st.n_outside)[0])
        lo, d = excess_from_tensions(rel.smap, xi[None, :s], xi[None, s:], th_map[None])
        lo, hi = lo[0], lo[0] + np.abs(d[0])
        th_twin, tlo, thi = twin_from_rest(desc, st, xi, joints, args.step_g, args.refine_g)
        th_twin = np.where(st.outside, th_twin, 0.0)
        rss.append((k + 1, scores_from_theta(th_map, st.insertion, unit=unit).rss_mm,
                    scores_from_theta(th_twin, st.insertion, unit=unit).rss_mm))
        for m in range(st.n_outside):
            um = maps[m]
            onset = float(np.interp(lo[m], um.levels_g, um.ts_onset_g))
            crossing = int(sec_of[m]) + 1  # sections whose tendons cross joint m (i <= j)
            err = th_twin[m] - th_map[m]
            rows.append((k + 1, m, crossing, th_map[m], th_twin[m], err))
            if k + 1 >= args.from_step and abs(err) > args.min_deg:
                print(f"| {k + 1} | {names[m]} | {crossing} | {th_map[m]:.2f} | {th_twin[m]:.2f} | "
                      f"{lo[m]:.0f} / {hi[m]:.0f} | {onset:.0f} | {tlo[m]:.0f} / {thi[m]:.0f} |")
    a = np.array(rows)
    r = np.array(rss)
    deep = a[:, 0] >= args.from_step
    dead = np.abs(a[:, 3]) < DEAD_DEG
    print()
    print(f"rss from rest, map / twin: all {r[:, 1].mean():.2f} / {r[:, 2].mean():.2f}; steps "
          f">= {args.from_step}: {r[r[:, 0] >= args.from_step, 1].mean():.2f} / "
          f"{r[r[:, 0] >= args.from_step, 2].mean():.2f} mm")
    early = ~deep
    print(f"joint angle error twin - map, RMS: steps < {args.from_step} "
          f"{np.sqrt(np.mean(a[early, 5] ** 2)):.2f}, steps >= {args.from_step} "
          f"{np.sqrt(np.mean(a[deep, 5] ** 2)):.2f} deg")
    print("| steps | map regime | crossing sections | joints | mean abs err [deg] | "
          "share of sum sq err | mean twin - map [deg] |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    tot = np.sum(a[deep, 5] ** 2)
    for lab, reg in (("dead band", dead), ("bending", ~dead)):
        for c in range(1, s + 1):
            sel = deep & reg & (a[:, 2] == c)
            if sel.any():
                print(f"| >= {args.from_step} | {lab} | {c} | {int(sel.sum())} | "
                      f"{np.mean(np.abs(a[sel, 5])):.2f} | {np.sum(a[sel, 5] ** 2) / tot:.2f} | "
                      f"{np.mean(a[sel, 5]):+.2f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
