"""The S-bend's inflection joint (issue 12's fourteenth pass): the twin and the composed map along
the ramp, increment by increment.

Target 4 of the grid (-30, -25, 20, 25 deg at T_l 1000, 500, 1000, 1000 g) at S = 4, commanded
by the composed inverse of one calibration draw's map, is ramped on the twin from ``T_s = T_l``
(every section's T_s together, the validation's protocol) in the twin's 2 g increments
(``--refine-g``: as ``MultiSectionTwin(refine_g=)``). Diagnosis only: it reads the twin's
internal state (tendon tensions at the joints, joint parameters).

``ramp`` (one trial: the noise-free twin, ``--trial-seed N`` the validation's trial of seed N
for target 4, or ``--mc-row R`` row R of the ``mc`` batch): every ``--every``-th increment,
every increment in which the joint moves, and the last, for joint ``--joint`` (default 6, s3's
distal joint: the inflection):

- the twin: the joint's angle, moment ``M_t`` and normal force ``N`` [N mm, N], the out-of-
  balance moment ``M_t - M_d``, its static limit (Eq. 1, times the break-loose ratio before the
  joint's first slip) and the margin between them, and every tendon's tension at the joint [g]
  with its motion (``+`` hauled in, ``-`` paid out, ``=`` at rest);
- the map at the same actuator tensions: the joint's equivalent pair at its section's entry, the
  moment and normal force that pair gives at the joint (the map's in-section wrap, its larger
  tendon hauled in), the unit's observed onset T_s at the pair's T_l and the margin to it, and
  the joint's angle;

then the angles of joints ``--angles`` along the ramp (twin | map) and each s3 / s4 joint's first
slip (the twin) or first non-zero angle (the map), in T_s3.

``seeds`` (the validation's trials of ``--seeds`` for target 4): per trial the first joint of s3
to slip and its T_s3, the s3 joints' friction arms (trial scatter times the as-built factors)
relative to the noise-free twin's, s3's units at the end and s3's error.

``mc`` (``--trials`` fresh trials of the default scatter in one batch, ``--rng``): how often
s3's distal unit ends loose (> 1 deg), how often it is the first of s3 to slip, how often it has
the lowest friction arm of s3 (the order of the first slip at equal loads), and s3's error of
each group, the rows of each exception, target 4's mean section-bend error and s3's error
percentiles. ``--ts-shift`` adds offsets to the composed T_s (a what-if, every mode).

    python3 benchmarks/section_inflection.py ramp --calibration-seed 20250631
    python3 benchmarks/section_inflection.py ramp --calibration-seed 20250630 --trial-seed 4
    python3 benchmarks/section_inflection.py seeds --calibration-seed 20250630
    python3 benchmarks/section_inflection.py mc --calibration-seed 20250630 --trials 2000
"""

from __future__ import annotations

import argparse
from collections.abc import Iterator

import numpy as np
from _bench import refine_g_arg

from bendmap.errors import InfeasibleError
from bendmap.naming import N_PER_G
from bendmap.robot import default_robot
from bendmap.statics.section_chain import ramp_directions
from bendmap.statics.section_pass import theta_from_pass
from bendmap.statics.sections import SectionsMap
from bendmap.twin.model import friction_limits_nmm, rod_moment_nmm, seat_factor, static_limit_nmm
from bendmap.twin.multisection import (
    SectionJoints,
    SectionState,
    _take_rows,
    joints_from_description,
    move_sections,
    relaxed_state,
    step_sections,
)
from bendmap.twin.noise import DEFAULT_NOISE, NOISE_FREE
from bendmap.twin.propagation import PropagationParams, loads_from_tensions
from bendmap.twin.section_robot import MultiSectionTwin
from bendmap.validation.section_calibration import calibrated_sections_map
from bendmap.validation.section_targets import SECTION_TARGETS
from bendmap.validation.sections import SOLVE_TOL_DEG, trial_seed_from_seed

TARGET = 4
S3 = slice(6, 9)  # s3's joints (distal, middle, proximal) in the default 4 x 3 robot
STEP_G = 2.0


def composed_command(smap: SectionsMap, tl: np.ndarray, bend: np.ndarray) -> tuple[np.ndarray, str]:
    """The validation's composed T_s [gf] (its closest point when refused)."""
    try:
        return smap.ts_from_section_bend(bend, tl, tol_deg=SOLVE_TOL_DEG), "ok"
    except InfeasibleError as exc:
        return np.asarray((exc.closest or {})["ts_g"], float), "closest"


def map_pairs(smap: SectionsMap, tl: np.ndarray, ts: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The map's angles (Q, J) [deg], every joint's equivalent pair at its section's entry
    ``(T_s,eq, T_l,eq)`` (Q, J) [gf] and the wrap inside its section proximal of it (Q, J) [rad],
    at tensions (Q, S)."""
    chain = smap.chain
    rec: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}

    def hook(m: int, ts_eq: np.ndarray, tl_eq: np.ndarray, w: np.ndarray
             ) -> tuple[np.ndarray, np.ndarray]:
        rec[m] = (ts_eq.copy(), tl_eq.copy(), w.copy())
        return ts_eq, tl_eq

    th, _ = theta_from_pass(chain.joint_maps(), chain.section_of_joint, chain.arm_mm, chain.mu,
                            tl, ts, ramp_directions(chain, tl, ts), False, hook)
    out = [np.stack([rec[m][k] for m in range(chain.n_joints)], 1) for k in range(3)]
    return th, out[0], out[1], out[2]


def onset_ts_g(smap: SectionsMap, m: int, lo: np.ndarray) -> np.ndarray:
    """Joint ``m``'s unit's observed onset T_s [gf] at T_l = ``lo`` (interpolated over T_l)."""
    um = smap.chain.joint_maps()[m]
    j, w = um.kernel.interval(np.clip(lo, um.levels_g[0], um.levels_g[-1]))
    return um.ts_onset_g[j] + w * (um.ts_onset_g[j + 1] - um.ts_onset_g[j])


def ramp_states(joints: SectionJoints, state: SectionState, target: np.ndarray,
                refine_g: float | None) -> Iterator[tuple[np.ndarray, SectionState]]:
    """:func:`move_sections` from ``state`` to ``target`` (B, S, 2) in 2 g increments, yielding
    every increment's actuator tensions and state (the same states)."""
    start = state.act_g
    k = max(1, int(np.ceil(np.max(np.abs(target - start)) / STEP_G)))
    for f in np.arange(1, k + 1) / k:
        new = step_sections(joints, state, start + f * (target - start))
        if refine_g is not None and refine_g < STEP_G and new.slipped.any():
            new = move_sections(joints, state, new.act_g, step_g=refine_g)
        state = new
        yield new.act_g, new


def joint_limits(joints: SectionJoints, state: SectionState, m: int
                 ) -> tuple[float, float, float, float]:
    """Joint ``m`` of a one-robot batch: moment ``M_t`` [N mm], normal force [N], out-of-balance moment
    ``M_t - M_d`` and its static limit [N mm] (Eq. 1, the twin's own functions)."""
    lay = joints.layout
    sec = int(lay.section_of_joint[m])
    js, sl = joints.jsets[sec], lay.section_slice(sec)
    mt_all, n_all = loads_from_tensions(lay, state.tension_g)
    mt, nn, th = mt_all[0, sl], n_all[0, sl], state.theta_deg[0, sl]
    fct = seat_factor(js, mt, nn)
    imb = mt - rod_moment_nmm(js, th, fct)
    mfs, _ = friction_limits_nmm(js, nn)
    lim = static_limit_nmm(js, th, mfs, np.sign(imb), fct)
    i = m - int(lay.start[sec])
    return float(mt[i]), float(nn[i]), float(imb[i]), float(lim[i])


def trial_twin(trial_seed: int | None, refine_g: float | None) -> MultiSectionTwin:
    """The validation's trial for target 4 (noise-free when ``trial_seed`` is None), relaxed
    at the target's T_l as the validation leaves it before the ramp."""
    desc, tgt = default_robot(4), SECTION_TARGETS[TARGET]
    if trial_seed is None:
        twin = MultiSectionTwin(desc, propagation=PropagationParams(mu_sd=0.0), noise=NOISE_FREE,
                                seed=trial_seed_from_seed(0, TARGET), refine_g=refine_g)
    else:
        twin = MultiSectionTwin(desc, noise=DEFAULT_NOISE, seed=trial_seed_from_seed(trial_seed, TARGET),
                                refine_g=refine_g)
    twin.apply(tgt.tl_g, tgt.tl_g)
    twin.relax()
    return twin


def run_ramp(smap: SectionsMap, ts_cmd: np.ndarray, args: argparse.Namespace) -> None:
    tgt = SECTION_TARGETS[TARGET]
    tl = np.array(tgt.tl_g)
    twin: MultiSectionTwin | None = None
    if args.mc_row is None:
        twin = trial_twin(args.trial_seed, args.refine_g)
        joints, state = twin._joints, twin._state
    else:
        joints = _take_rows(mc_joints(args), np.array([args.mc_row]))
        state = relaxed_state(joints, np.stack([tl, tl], 1)[None])
    lay, m = joints.layout, args.joint
    a = float(lay.arm_mm[lay.section_of_joint[m]])
    target = np.stack([tl, ts_cmd], 1)[None]
    steps = list(ramp_states(joints, state, target, args.refine_g))
    acts = np.stack([s[0][0] for s in steps])
    th_map, pts, ptl, wmap = map_pairs(smap, acts[:, :, 0], acts[:, :, 1])
    print(f"joint {m} ({smap.unit_names[m]}), {len(steps)} increments; twin | map")
    print("  inc  T_s3 | twin: th  M_t     N    imbal  limit margin | tendons at the joint "
          "T_l/T_s [g] s1..s4 | map: T_s,eq T_l,eq M@j   N@j  onset margin  th")
    prev = 0.0
    for i, (act, st) in enumerate(steps):
        th = float(st.theta_deg[0, m])
        if not ((i + 1) % args.every == 0 or i + 1 == len(steps) or abs(th - prev) > 0.01):
            prev = th
            continue
        prev = th
        mt, nn, imb, lim = joint_limits(joints, st, m)
        tens, haul = st.tension_g[0, :, :, m], st.haul[0]
        tstr = " ".join(f"{t[0]:5.0f}{'+=-'[1 - int(h[0])]}/{t[1]:5.0f}{'+=-'[1 - int(h[1])]}"
                        for t, h in zip(tens, haul, strict=True) if t.any())
        sgn = 1.0 if pts[i, m] >= ptl[i, m] else -1.0
        ts_j = pts[i, m] * np.exp(-smap.mu * sgn * wmap[i, m])
        tl_j = ptl[i, m] * np.exp(smap.mu * sgn * wmap[i, m])
        lo, hi = min(pts[i, m], ptl[i, m]), max(pts[i, m], ptl[i, m])
        ons = float(onset_ts_g(smap, m, np.array([lo]))[0])
        print(f"{i + 1:5d} {act[0, 2, 1]:6.0f} | {th:5.2f} {mt:6.2f} {nn:6.2f} {imb:6.2f} "
              f"{lim:6.2f} {lim - abs(imb):6.2f} | {tstr} | {pts[i, m]:6.0f} {ptl[i, m]:6.0f} "
              f"{a * (ts_j - tl_j) * N_PER_G:6.2f} {(ts_j + tl_j) * N_PER_G:6.2f} {ons:6.0f} "
              f"{ons - hi:6.0f} {th_map[i, m]:5.2f}")
    twin_th = np.stack([s[1].theta_deg[0] for s in steps])
    if args.angles:
        print(f"angles [deg] of joints {args.angles} along the ramp: twin | map")
        for i in range(0, len(steps), max(1, args.every)):
            print(f"{i + 1:5d} {acts[i, 2, 1]:6.0f} | "
                  + " ".join(f"{twin_th[i, j]:6.2f}" for j in args.angles) + " | "
                  + " ".join(f"{th_map[i, j]:6.2f}" for j in args.angles))
    print("first slip (twin) / first non-zero angle (map), at T_s3 [g]:")
    for j in range(6, 12):
        first = [int(np.argmax(np.abs(x[:, j]) > 0.01)) if (np.abs(x[:, j]) > 0.01).any() else -1
                 for x in (twin_th, th_map)]
        cells = [f"{acts[f, 2, 1]:6.0f}" if f >= 0 else "  none" for f in first]
        print(f"  {smap.unit_names[j]:>10}: twin {cells[0]}  map {cells[1]}")
    note = ""
    if twin is not None:
        twin.apply(tl, ts_cmd)  # the twin's own stepping, as the validation runs it
        same = np.allclose(twin._state.theta_deg, steps[-1][1].theta_deg, atol=1e-9)
        note = "(equal to MultiSectionTwin.apply)" if same else "(DIFFERS from MultiSectionTwin.apply)"
    print("end, twin [deg]:", np.round(steps[-1][1].theta_deg[0], 2).tolist(), note)
    print("end, map  [deg]:", np.round(th_map[-1], 2).tolist())
    print("section bends, twin [deg]:",
          np.round(np.add.reduceat(steps[-1][1].theta_deg[0], lay.start), 2).tolist())


def first_slips(steps: list[tuple[np.ndarray, SectionState]]
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per robot: the first of s3's joints to leave 0 (0 distal, 1 middle, 2 proximal; ties to
    the lowest), T_s3 [g] then, and T_s3 [g] when each of s3's joints first left 0 (B, 3; NaN:
    never)."""
    th = np.stack([s[1].theta_deg[:, S3] for s in steps])  # (K, B, 3)
    moved = np.abs(th) > 0.01
    inc = np.where(moved.any(0), np.argmax(moved, 0), len(steps))  # (B, 3)
    first = np.argmin(inc, 1)
    k = np.minimum(inc[np.arange(len(first)), first], len(steps) - 1)
    ts3_all = np.stack([s[0][:, 2, 1] for s in steps])  # (K, B)
    ts3 = ts3_all[k, np.arange(len(first))]
    each = np.where(inc < len(steps), ts3_all[np.minimum(inc, len(steps) - 1),
                                              np.arange(len(first))[:, None]], np.nan)
    return first, ts3, each


def run_seeds(ts_cmd: np.ndarray, args: argparse.Namespace) -> None:
    tl = np.array(SECTION_TARGETS[TARGET].tl_g)
    nominal = trial_twin(None, None)._joints.jsets[2].fric_mm
    print("seed | first of s3 to slip, at T_s3 | s3 friction arm / noise-free (distal middle "
          "proximal) | s3 units at the end [deg] | s3 error [deg]")
    for seed in args.seeds:
        twin = trial_twin(seed, args.refine_g)
        target = np.stack([tl, ts_cmd], 1)[None]
        steps = list(ramp_states(twin._joints, twin._state, target, args.refine_g))
        first, ts3, _ = first_slips(steps)
        rel = twin._joints.jsets[2].fric_mm / nominal
        end = steps[-1][1].theta_deg[0, S3]
        names = ("distal", "middle", "proximal")
        print(f"{seed:4d} | {names[int(first[0])]:>8} {ts3[0]:6.0f} | "
              + " ".join(f"{r:5.3f}" for r in rel) + " | "
              + " ".join(f"{t:6.2f}" for t in end) + f" | {end.sum() - 20.0:+6.2f}")


def mc_joints(args: argparse.Namespace) -> SectionJoints:
    """``--trials`` robots of the default scatter (trial and tendon friction), ``--rng``."""
    return joints_from_description(default_robot(4), noise=DEFAULT_NOISE,
                                   rng=np.random.default_rng(args.rng), batch=int(args.trials))


def run_mc(ts_cmd: np.ndarray, args: argparse.Namespace) -> None:
    tl, b = np.array(SECTION_TARGETS[TARGET].tl_g), int(args.trials)
    joints = mc_joints(args)
    state = relaxed_state(joints, np.stack([tl, tl], 1)[None])
    target = np.repeat(np.stack([tl, ts_cmd], 1)[None], b, 0)
    steps = list(ramp_states(joints, state, target, args.refine_g))
    first, _, each = first_slips(steps)
    end = steps[-1][1].theta_deg[:, S3]
    err = end.sum(1) - 20.0
    loose = end[:, 0] > 1.0
    weakest = np.argmin(joints.jsets[2].fric_mm.reshape(b, 3), 1) == 0
    print(f"{b} trials (default scatter, rng {args.rng}), T_s {np.round(ts_cmd, 1).tolist()}")
    groups = (("all", np.ones(b, bool)), ("distal ends loose (> 1 deg)", loose),
              ("distal first of s3 to slip", first == 0),
              ("distal lowest friction arm of s3", weakest),
              ("loose, not first", loose & (first != 0)), ("not loose", ~loose),
              ("not loose, a unit of s3 at 0 besides the distal", ~loose & (np.abs(end[:, 1:]) < 1.0).any(1)),
              ("not loose, middle and proximal bent", ~loose & (np.abs(end[:, 1:]) >= 1.0).all(1)))
    for name, g in groups:
        if g.any():
            print(f"  {name:34s} {g.sum():5d} ({100 * g.mean():5.2f} %)  s3 error mean abs. "
                  f"{np.abs(err[g]).mean():5.2f}, signed {err[g].mean():+5.2f} deg")
        else:
            print(f"  {name:34s}     0")
    rel = joints.jsets[2].fric_mm.reshape(b, 3) / trial_twin(None, None)._joints.jsets[2].fric_mm
    print("  loose, not first (row: s3's joints' first slips at T_s3 [g] distal middle proximal | "
          "friction arms / noise-free | s3 units [deg]):")
    for r in np.flatnonzero(loose & (first != 0))[:args.list]:
        print(f"    {r:5d}: " + " ".join(f"{v:6.0f}" for v in each[r]) + " | "
              + " ".join(f"{v:5.3f}" for v in rel[r]) + " | "
              + " ".join(f"{v:6.2f}" for v in end[r]))
    bends = np.add.reduceat(steps[-1][1].theta_deg, joints.layout.start, axis=1)
    sec_err = np.abs(bends - np.array(SECTION_TARGETS[TARGET].section_bend_deg))
    print("  target 4's mean abs. section-bend error [deg], s1..s4 and all: "
          + " ".join(f"{v:.3f}" for v in sec_err.mean(0)) + f" | {sec_err.mean():.3f}")
    q = np.percentile(err, [1, 5, 25, 50, 75, 95, 99])
    print("  s3 error percentiles 1 5 25 50 75 95 99 [deg]: " + " ".join(f"{v:+.2f}" for v in q))
    same = first == np.argmin(joints.jsets[2].fric_mm.reshape(b, 3), 1)
    tie = (np.abs(each - np.nanmin(each, 1, keepdims=True)) < 1e-9).sum(1) > 1
    print(f"  first of s3 to slip is its lowest friction arm in {100 * same.mean():.1f} % of trials"
          f" ({(~same).sum()} not; of them {(~same & tie).sum()} with two of s3's joints first "
          "slipping in the same increment, counted distal first)")
    for r in np.flatnonzero(~same)[:args.list]:
        print(f"    {r:5d}: first {int(first[r])}, first slips at T_s3 "
              + " ".join(f"{v:6.0f}" for v in each[r]) + " | friction arms / noise-free "
              + " ".join(f"{v:5.3f}" for v in rel[r]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mode", choices=("ramp", "seeds", "mc"))
    ap.add_argument("--calibration-seed", type=int, default=20250630)
    ap.add_argument("--trial-seed", type=int, default=None,
                    help="ramp: the validation's trial of this seed (default: noise-free twin)")
    ap.add_argument("--joint", type=int, default=6)
    ap.add_argument("--every", type=int, default=100)
    ap.add_argument("--angles", type=int, nargs="*", default=[])
    ap.add_argument("--seeds", type=int, nargs="+", default=list(range(10)))
    ap.add_argument("--trials", type=int, default=2000)
    ap.add_argument("--rng", type=int, default=1)
    ap.add_argument("--list", type=int, default=20, help="mc: rows listed per group")
    ap.add_argument("--mc-row", type=int, default=None,
                    help="ramp: row R of the mc batch (--trials, --rng) instead of a trial seed")
    ap.add_argument("--refine-g", type=refine_g_arg, default=None)
    ap.add_argument("--ts-shift", type=float, nargs=4, default=(0.0,) * 4,
                    help="added to the composed T_s [gf] (a what-if)")
    args = ap.parse_args()
    tgt = SECTION_TARGETS[TARGET]
    smap = calibrated_sections_map(default_robot(4), args.calibration_seed)
    tl, bend = np.array(tgt.tl_g), np.array(tgt.section_bend_deg)
    ts_cmd, status = composed_command(smap, tl, bend)
    ts_cmd = ts_cmd + np.array(args.ts_shift)
    print(f"draw {args.calibration_seed}: mu {smap.mu:.4f}, T_s {np.round(ts_cmd, 1).tolist()} "
          f"({status}), T_l {tl.tolist()}, refine_g {args.refine_g}")
    {"ramp": lambda: run_ramp(smap, ts_cmd, args), "seeds": lambda: run_seeds(ts_cmd, args),
     "mc": lambda: run_mc(ts_cmd, args)}[args.mode]()


if __name__ == "__main__":
    main()
