"""Why the composed multi-section error grows with S: each candidate cause measured on its own.

    python3 benchmarks/section_diagnosis.py [--sections 4] [--seeds 0 1 2]

1. twin scatter (``--only scatter``): the composed grid error on twins with everything on,
   without the tendon friction scatter (``mu_sd = 0``), with only that scatter (no trial
   scatter, no sensor noise) and noise-free with ``mu_sd = 0``; then per target and section
   the mean abs., signed mean and sd over the seeds with everything on beside the noise-free
   error;
2. extrapolation: the largest equivalent T_l of a joint at the grid's solutions against the top
   of its section's calibrated levels;
3. the capstan: the composed map's prediction error against a noise-free twin with ``mu = 0``
   (no propagation at all, so only the pass-through loads couple the sections), random ramps;
4. the load path: one section of the twin brought to the same (T_l, T_s) with T_l held fixed
   while T_s ramps (the calibration's path) and with both ramped together from 200 g (the
   path a proximal joint's equivalent pair follows when the distal tendons ramp);
5. the section maps alone: each section's map against noise-free section sweeps at its own
   calibration levels and at the midpoints between them (above 400 g), mean abs. unit error,
   and the most proximal section's error level by level;
6. the decomposition on the validation path (noise-free, ``mu_sd = 0``, the grid, the composed
   solutions): from the twin's tendon tensions at every joint after the ramp (read from its
   internal state, for diagnosis only), the loads in the map's convention (every pair at the
   section's entry, inside the section in the calibration's pattern). Per section bend: (a) the map's
   angles at its own predicted loads minus the map's angles at the twin's loads (the
   propagation / tendon-direction model's error), (b) the map's angles at the twin's loads
   minus the twin's angles (the joint maps' error); (a) + (b) is the total;
7. the staircase (``--only staircase``, targets 0 and 1, the validation's noisy twins): (b)
   split in two with each section alone on the twin, along its calibration path (T_l held at
   the equivalent T_l the coupled twin's joints carry, T_s ramped), read at their equivalent
   T_s and averaged over trial seeds: (c) the map's curve minus that staircase, (d) the
   section alone minus the coupled twin (the coupled load path). (a) + (c) + (d) is the total.

A target the composed inverse refuses is run at its ``closest`` T_s (items 1 and 7, marked
"(closest)"; the validation's ``closest=True``) or reported as infeasible (item 6).
"""

from __future__ import annotations

import argparse

import _bench  # noqa: F401  (puts src on sys.path)
import numpy as np

from bendmap.errors import InfeasibleError
from bendmap.robot import default_robot
from bendmap.statics.sections import SectionsMap
from bendmap.twin.noise import DEFAULT_NOISE, NOISE_FREE, NoiseModel
from bendmap.twin.propagation import PropagationParams
from bendmap.twin.section_robot import MultiSectionTwin
from bendmap.validation.section_calibration import calibrated_sections_map
from bendmap.validation.section_targets import targets_for
from bendmap.validation.sections import trial_seed_from_seed, ts_for_target


def _bends(desc, tl, ts, prop, noise, seed, start=None):  # type: ignore[no-untyped-def]
    tw = MultiSectionTwin(desc, propagation=prop, noise=noise, seed=seed)
    tw.apply(list(tl) if start is None else start, list(tl) if start is None else start)
    tw.relax()
    tw.apply(list(tl), list(ts))
    th = np.array(list(tw.measure_theta_deg(20).values()))
    return th, np.add.reduceat(th, np.cumsum((0,) + desc.units_per_section)[:-1])


def _commanded(smap, t):  # type: ignore[no-untyped-def]
    """The composed T_s of target ``t``, or where the inverse refuses it its ``closest`` (the
    validation's ``closest=True``), and whether it was refused."""
    try:
        return ts_for_target(smap, "composed", t), False
    except InfeasibleError as exc:
        return np.asarray(exc.closest["ts_g"], float), True


def scatter(desc, smap, seeds):  # type: ignore[no-untyped-def]
    grid = targets_for(desc.n_sections)
    sols, refused = zip(*[_commanded(smap, t) for t in grid], strict=True)
    cases: list[tuple[str, PropagationParams | None, NoiseModel, list[int]]] = [
        ("everything on", None, DEFAULT_NOISE, seeds),
        ("mu_sd = 0", PropagationParams(mu_sd=0.0), DEFAULT_NOISE, seeds),
        ("mu_sd only (no trial scatter, no sensor noise)", None, NOISE_FREE, seeds),
        ("noise-free, mu_sd = 0", PropagationParams(mu_sd=0.0), NOISE_FREE, [0])]
    signed = {}
    print("| twin | mean abs. error [deg] | per section [deg] |\n| --- | ---: | --- |")
    for name, prop, noise, ss in cases:
        e = np.array([[_bends(desc, t.tl_g, ts, prop, noise, trial_seed_from_seed(s, i))[1]
                       - np.array(t.section_bend_deg)
                       for i, (t, ts) in enumerate(zip(grid, sols, strict=True))] for s in ss])
        signed[name] = e  # (seeds, targets, sections), measured - target
        a = np.abs(e)
        print(f"| {name} | {a.mean():.2f} | {' / '.join(f'{v:.2f}' for v in a.mean((0, 1)))} |",
              flush=True)
    on, free = signed["everything on"], signed["noise-free, mu_sd = 0"][0]
    print("\nPer target and section, everything on over the seeds: mean abs. / signed mean / sd "
          "(measured - target) [deg], and noise-free with mu_sd = 0 (one run)\n\n| target | "
          "mean abs. | signed | sd | noise-free |\n| ---: | --- | --- | --- | --- |")
    for i in range(len(grid)):
        cells = [np.abs(on[:, i]).mean(0), on[:, i].mean(0), on[:, i].std(0), free[i]]
        print(f"| {i}{' (closest)' if refused[i] else ''} | "
              + " | ".join(" / ".join(f"{v:+.2f}" if k in (1, 3) else f"{v:.2f}" for v in c)
                           for k, c in enumerate(cells)) + " |")


def extrapolation(smap):  # type: ignore[no-untyped-def]
    ch, arm = smap.chain, np.asarray(smap.arm_mm)
    worst = 0.0
    for t in targets_for(smap.n_sections):
        try:
            ts, tl = ts_for_target(smap, "composed", t), np.array(t.tl_g)
        except InfeasibleError:  # not commanded in the validation either
            continue
        loads = _map_loads(ch, tl, ts, smap.forward(tl, ts).theta_deg)
        for m, (mom, nor) in enumerate(loads):
            a = arm[ch.section_of_joint[m]]
            low = min((nor + mom / a) / 2, (nor - mom / a) / 2)
            worst = max(worst, low / ch.joint_maps()[m].levels_g[-1])
    print(f"largest equivalent T_l / top calibrated level: {worst:.2f}")


def capstan(desc, smap):  # type: ignore[no-untyped-def]
    m0 = SectionsMap(smap.section_maps, smap.arm_mm, 0.0)
    rng, err = np.random.default_rng(1), []
    while len(err) < 15:
        tl = rng.choice([200.0, 500.0], desc.n_sections)
        ts = tl * rng.uniform(0.3, 3.5, desc.n_sections)
        pred = m0.forward(tl, ts, errors="nan").section_bend_deg
        if np.isfinite(pred).all():
            err.append(np.abs(pred - _bends(desc, tl, ts, PropagationParams(0.0, 0.0),
                                            NOISE_FREE, 0)[1]))
    e = np.asarray(err).mean(0)
    print(f"mu = 0 prediction error per section (distal first) [deg]: "
          f"{' / '.join(f'{v:.2f}' for v in e)}")


def load_path() -> None:
    desc, prop = default_robot(1), PropagationParams(0.0, 0.0)
    print("| T_l, T_s [gf] | T_l fixed [deg] | both ramped from 200 g [deg] |")
    print("| --- | --- | --- |")
    for tl, ts in ((800.0, 1500.0), (1000.0, 1800.0), (1500.0, 2300.0), (2000.0, 2700.0)):
        a = _bends(desc, [tl], [ts], prop, NOISE_FREE, 0)[0]
        b = _bends(desc, [tl], [ts], prop, NOISE_FREE, 0, start=[200.0])[0]
        print(f"| {tl:g}, {ts:g} | {np.round(a, 2).tolist()} | {np.round(b, 2).tolist()} |")


def section_maps(desc):  # type: ignore[no-untyped-def]
    import dataclasses

    from bendmap.naming import unit_names
    from bendmap.robot import RobotDescription
    from bendmap.statics.sections import sections_map_from_sweeps
    from bendmap.sweeps.sections import section_sweeps
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    def run(d):  # type: ignore[no-untyped-def]
        return section_sweeps_from_twin(d, noise=NOISE_FREE, experiments=("section",))

    at = run(desc)
    smap = sections_map_from_sweeps(at, desc.hole_radius_mm, fit_mu=False)
    mids = RobotDescription(tuple(dataclasses.replace(s, tl_levels_g=tuple(
        float(v) for v in np.convolve(s.tl_levels_g, [0.5, 0.5], "valid") if v > 400))
        for s in desc.sections))
    print("\n| sweeps | per section (distal first), mean abs. unit error [deg] |\n| --- | --- |")
    for name, sw in (("at the levels", at), ("between the levels", run(mids))):
        errs = []
        for j, k in enumerate(desc.units_per_section):
            s = section_sweeps(sw, j)
            e = [np.abs(smap.section_maps[j].unit_map(k, u, "bend").theta_from_ts(
                s.tl_g[b], s.ts_g[b], errors="nan") - s.theta_deg[b])
                for u in unit_names(k) for b in [(s.direction == "bend") & (s.unit == u)]]
            errs.append(float(np.nanmean(np.concatenate(e))))
        print(f"| {name} | {' / '.join(f'{v:.2f}' for v in errs)} |")
        if name == "at the levels":  # the most proximal section, level by level
            bend = s.direction == "bend"
            err, tl = np.concatenate(e), np.concatenate([s.tl_g[bend & (s.unit == u)]
                                                         for u in unit_names(k)])
            per = {float(v): float(np.nanmean(err[tl == v])) for v in np.unique(tl)}
            print(f"| s{len(errs)} by T_l level | "
                  f"{', '.join(f'{v:g}: {x:.2f}' for v, x in per.items())} |")


def _map_loads(ch, tl, ts, th):  # type: ignore[no-untyped-def]
    """(J, 2) moment [g mm] and normal force [g] the composed map puts on every joint: every
    pair at its section's entry, inside the section scaled from the calibration's pattern
    (side ``c`` of the section's pair) to its direction, ``T_s exp(-mu (h - c) w)``."""
    from bendmap.statics.section_chain import ramp_directions

    arm = np.asarray(ch.arm_mm)
    h = ramp_directions(ch, tl[None], ts[None])[0]
    wrap, out = 0.0, np.zeros((ch.n_joints, 2))
    for m in range(ch.n_joints - 1, -1, -1):
        j = ch.section_of_joint[m]
        if m == ch.n_joints - 1 or ch.section_of_joint[m + 1] != j:
            entry = wrap
            f = np.exp(-ch.mu * h[:j + 1] * entry)
            side = np.sign((arm[:j + 1] * (ts[:j + 1] * f - tl[:j + 1] / f)).sum())
        f = np.exp(-ch.mu * (h[:j + 1] * entry + (h[:j + 1] - side) * (wrap - entry)))
        s_t, l_t = ts[:j + 1] * f, tl[:j + 1] / f
        out[m] = (arm[:j + 1] * (s_t - l_t)).sum(), (s_t + l_t).sum()
        wrap += np.deg2rad(abs(th[m]))
    return out


def _twin_loads(ch, tension, th):  # type: ignore[no-untyped-def]
    """The twin's (J, 2) loads from its tendon tensions (S, 2, J) at every joint, in the map's
    convention: taken back to the calibration's in-section pattern (the side ``c`` of the
    section's pair at its entry: ``T_s exp(+mu c w)``, ``T_l exp(-mu c w)``, ``w`` the twin's
    wrap inside the section proximal of the joint, ``mu`` the map's)."""
    arm, out = np.asarray(ch.arm_mm), np.zeros((ch.n_joints, 2))
    for m in range(ch.n_joints):
        j = ch.section_of_joint[m]
        k_in = ch.starts[j] + len(ch.units[j]) - 1
        e = tension[:j + 1, :, k_in]
        side = np.sign((arm[:j + 1] * (e[:, 1] - e[:, 0])).sum())
        g = np.exp(ch.mu * side * np.deg2rad(np.abs(th[m + 1:k_in + 1]).sum()))
        t = tension[:j + 1, :, m]
        out[m] = (arm[:j + 1] * (t[:, 1] * g - t[:, 0] / g)).sum(), (t[:, 1] * g
                                                                   + t[:, 0] / g).sum()
    return out


def _map_theta(ch, loads):  # type: ignore[no-untyped-def]
    """Every joint's map angle at its loads (with the composed map's onset rule)."""
    from bendmap.statics.section_pass import unit_theta

    arm, th = np.asarray(ch.arm_mm), np.zeros(ch.n_joints)
    for m, um in enumerate(ch.joint_maps()):
        a = arm[ch.section_of_joint[m]]
        s, lt = (loads[m, 1] + loads[m, 0] / a) / 2, (loads[m, 1] - loads[m, 0] / a) / 2
        th[m] = np.sign(s - lt) * float(unit_theta(um, np.array([min(s, lt)]),
                                                    np.array([max(s, lt)]))[0])
    return th


def decomposition(desc, smap):  # type: ignore[no-untyped-def]
    ch, starts = smap.chain, np.asarray(smap.chain.starts)
    print("\n| target | total / (a) loads / (b) maps, per section (distal first) [deg] |\n"
          "| ---: | --- |")
    e = []
    for i, t in enumerate(targets_for(desc.n_sections)):
        try:
            tl, ts = np.array(t.tl_g), ts_for_target(smap, "composed", t)
        except InfeasibleError:
            print(f"| {i} | infeasible on this map |")
            continue
        tw = MultiSectionTwin(desc, propagation=PropagationParams(mu_sd=0.0), noise=NOISE_FREE,
                              seed=trial_seed_from_seed(0, i))
        tw.apply(t.tl_g, t.tl_g)
        tw.relax()
        tw.apply(t.tl_g, ts.tolist())
        th_tw, tension = tw._state.theta_deg[0], tw._state.tension_g[0]
        th_map = smap.forward(tl, ts).theta_deg
        at_twin = _map_theta(ch, _twin_loads(ch, tension, th_tw))
        assert np.allclose(_map_theta(ch, _map_loads(ch, tl, ts, th_map)), th_map, atol=1e-6)
        b = [np.add.reduceat(x, starts) for x in (th_map - th_tw, th_map - at_twin,
                                                   at_twin - th_tw)]
        e.append(np.abs(b))
        print(f"| {i} | {' ; '.join(' / '.join(f'{v:+.2f}' for v in x) for x in b)} |")
    m = np.mean(e, 0)
    for name, v in zip(("total", "(a) loads", "(b) maps"), m, strict=True):
        print(f"| mean abs. {name} | {v.mean():.2f}: {' / '.join(f'{x:.2f}' for x in v)} |")


def _alone_theta(desc, lo, hi, seeds):  # type: ignore[no-untyped-def]
    """(J,) mean over trial ``seeds`` of every joint's angle with its section alone on the
    twin, T_l held at the section's ``lo`` (S,) [gf], read where T_s reaches the joint's
    ``hi`` (J,) [gf] on the bending ramp (the calibration's path)."""
    import dataclasses

    from bendmap.naming import unit_names
    from bendmap.robot import RobotDescription
    from bendmap.sweeps.sections import section_sweeps
    from bendmap.twin.section_sweeps import section_sweeps_from_twin

    lv = np.round(lo)
    one = RobotDescription(tuple(dataclasses.replace(s, tl_levels_g=(v, v + 50.0))
                                 for s, v in zip(desc.sections, lv, strict=True)))
    out = np.zeros((len(seeds), len(hi)))
    for n, seed in enumerate(seeds):
        sw = section_sweeps_from_twin(one, seed=seed, experiments=("section",))
        m = 0
        for j, k in enumerate(desc.units_per_section):
            s = section_sweeps(sw, j)
            for u in unit_names(k):
                b = (s.direction == "bend") & (s.unit == u) & (s.tl_g == lv[j])
                out[n, m] = np.interp(hi[m], s.ts_g[b], s.theta_deg[b])
                m += 1
    return out.mean(0)


def staircase(desc, smap, seeds, targets=(0, 1)):  # type: ignore[no-untyped-def]
    ch, starts = smap.chain, np.asarray(smap.chain.starts)
    arm = np.asarray(ch.arm_mm)[list(ch.section_of_joint)]
    print("\n| target | total / (a) loads / (c) map curve / (d) coupled path, per section "
          "(distal first), map - twin [deg] |\n| ---: | --- |")
    for i in targets:
        t = targets_for(desc.n_sections)[i]
        (ts, refused), tl = _commanded(smap, t), np.array(t.tl_g)
        th_map = smap.forward(tl, ts).theta_deg
        th_tw, at_tw, eq = [], [], []
        for seed in seeds:
            tw = MultiSectionTwin(desc, noise=DEFAULT_NOISE, seed=trial_seed_from_seed(seed, i))
            tw.apply(t.tl_g, t.tl_g)
            tw.relax()
            tw.apply(t.tl_g, ts.tolist())
            th, loads = tw._state.theta_deg[0], _twin_loads(ch, tw._state.tension_g[0],
                                                            tw._state.theta_deg[0])
            th_tw.append(th)
            at_tw.append(_map_theta(ch, loads))
            eq.append(np.stack([(loads[:, 1] - loads[:, 0] / arm) / 2,
                                (loads[:, 1] + loads[:, 0] / arm) / 2]))
        lo_j, hi = np.mean(eq, 0)
        lo = np.add.reduceat(lo_j, starts) / np.diff(np.append(starts, ch.n_joints))
        lo_m = lo[list(ch.section_of_joint)]
        at_eq = _map_theta(ch, np.stack([arm * (hi - lo_m), hi + lo_m], 1))
        alone = _alone_theta(desc, lo, hi, [100 + s for s in seeds])
        tw_m, at_m = np.mean(th_tw, 0), np.mean(at_tw, 0)
        parts = [th_map - tw_m, th_map - at_m, at_eq - alone, alone - tw_m + at_m - at_eq]
        cells = [" / ".join(f"{v:+.2f}" for v in np.add.reduceat(x, starts)) for x in parts]
        print(f"| {i}{' (closest)' if refused else ''} | {' ; '.join(cells)} |")
        print(f"| {i}, per joint | twin {np.round(tw_m, 2).tolist()}; alone "
              f"{np.round(alone, 2).tolist()}; map at the twin's loads "
              f"{np.round(at_m, 2).tolist()}; equivalent T_l {np.round(lo).tolist()} |")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--sections", type=int, default=4)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    ap.add_argument("--only", choices=["decomposition", "maps", "staircase", "scatter"],
                    default=None)
    ap.add_argument("--calibration-seed", type=int, default=None,
                    help="seed of the calibration sweeps (default: the reference dataset's)")
    args = ap.parse_args()
    desc = default_robot(args.sections)
    smap = calibrated_sections_map(desc, args.calibration_seed)
    if args.only:
        {"decomposition": lambda: decomposition(desc, smap), "maps": lambda: section_maps(desc),
         "staircase": lambda: staircase(desc, smap, args.seeds),
         "scatter": lambda: scatter(desc, smap, args.seeds)}[args.only]()
        return
    print(f"S = {args.sections}, mu fitted {smap.mu:.3f}\n")
    scatter(desc, smap, args.seeds)
    extrapolation(smap)
    capstan(desc, smap)
    load_path()
    section_maps(desc)
    decomposition(desc, smap)


if __name__ == "__main__":
    main()
