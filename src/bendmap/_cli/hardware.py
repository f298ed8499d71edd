"""``bendmap acquire``, ``bendmap calibrate-tracker`` and ``bendmap devices``.

    bendmap acquire --config BENCH.toml -o SWEEPS.csv [--resume] [--sim] [--units N]
                    [--tl 100,200,...] [--progress text|jsonl|none] [--json]
    bendmap calibrate-tracker --config BENCH.toml -o CAL.json [--sim] [--units N] [--frames K]
    bendmap devices [--config BENCH.toml] [--probe] [--json]

The configuration format is documented in ``docs/acquisition.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from bendmap._cli._common import add_out, add_units, floats_from_text, print_json, sizes_from_text
from bendmap.errors import DataError


def register(subparsers: Any) -> None:
    """Add the ``acquire``, ``calibrate-tracker`` and ``devices`` parsers."""
    p = subparsers.add_parser(
        "acquire", help="run the sweep experiment on the bench (or on the twin with --sim)",
        description="For each T_l level: set T_l, ramp T_s up until every unit reaches its "
        "maximum angle, release back down, recording every sample to a sweep file that survives "
        "a crash (--resume continues it).")
    p.add_argument("--config", required=True, metavar="BENCH.toml", help="bench configuration")
    add_out(p, "SWEEPS.csv", "the sweep file to write (kept, and continued by --resume)",
            required=True)
    p.add_argument("--resume", action="store_true", help="continue an interrupted file")
    p.add_argument("--sim", action="store_true", help="simulated bench (the digital twin)")
    p.add_argument("--units", metavar="N,N,..",
                   help="robot size (default [experiment] n_units); --sim accepts a list")
    p.add_argument("--tl", metavar="G,G,..",
                   help="T_l levels [g] (default [experiment] levels_g)")
    p.add_argument("--levels", dest="tl", help=argparse.SUPPRESS)
    p.add_argument("--progress", choices=("text", "jsonl", "none"), default="text",
                   help="progress on stderr as text, or JSON lines on stdout (default text)")
    p.add_argument("--json", action="store_true", help="print the run report as JSON")
    p.set_defaults(func=run_acquire)

    c = subparsers.add_parser(
        "calibrate-tracker", help="calibrate the bending angles from tracker poses",
        description="Record the tracker with the robot straight, then with every unit on its "
        "stop (a known angle), and save the calibration (zero, plane, scale per unit) as JSON.")
    c.add_argument("--config", required=True, metavar="BENCH.toml", help="bench configuration")
    add_out(c, "CAL.json", "the calibration file to write", required=True)
    c.add_argument("--sim", action="store_true", help="calibrate the simulated tracker")
    add_units(c, "robot size, number of units (default [experiment] n_units)")
    c.add_argument("--frames", type=int, default=20, metavar="K",
                   help="tracker frames recorded per pose (default 20)")
    c.add_argument("--json", action="store_true", help="machine-readable output")
    from bendmap._cli._progress import add_progress

    add_progress(c)
    c.set_defaults(func=run_calibrate)

    d = subparsers.add_parser(
        "devices", help="list the configured devices and installed extras",
        description="List the optional extras (installed or not) and, with --config, the "
        "devices of a bench configuration (--probe: try to open each).")
    d.add_argument("--config", metavar="BENCH.toml", help="bench configuration")
    d.add_argument("--probe", action="store_true", help="try to open every configured device")
    d.add_argument("--json", action="store_true", help="machine-readable output")
    d.set_defaults(func=run_devices)




class _Progress:
    def __init__(self, mode: str, n_sweeps: int) -> None:
        self.mode, self.n_sweeps = mode, n_sweeps

    def emit(self, record: dict[str, Any]) -> None:
        if self.mode == "jsonl":
            sys.stdout.write(json.dumps(record) + "\n")
            sys.stdout.flush()

    def __call__(self, event: Any) -> None:
        rec = {k: v for k, v in vars(event).items() if v not in (None, "")}
        rec["event"] = rec.pop("kind")
        if self.mode == "text" and event.kind == "sample" and sys.stderr.isatty():
            angles = " ".join(f"{u}={th:5.2f}" for u, th in (event.theta_deg or {}).items())
            print(f"\r  {event.direction:7s} T_s={event.ts_g:7.1f} g  {angles} deg ",
                  end="", file=sys.stderr, flush=True)
        if self.mode == "text" and event.kind in ("sweep_start", "sweep_end", "bad_frame"):
            if event.kind == "bad_frame":
                print(f"  tracker: {event.message}", file=sys.stderr)
            else:
                what = "start" if event.kind == "sweep_start" else f"done, {event.sample} samples"
                print(f"sweep {event.sweep_id + 1}/{self.n_sweeps} (n_units={event.n_units}, "
                      f"T_l={event.tl_g:g} g): {what}", file=sys.stderr)
        self.emit(rec)

    def synced(self, n: int) -> None:
        self.emit({"event": "synced", "samples_synced": n})


def run_acquire(args: argparse.Namespace) -> int:
    """``bendmap acquire``."""
    from bendmap.hardware.build import plan_from_config, sim_bench_from_config
    from bendmap.hardware.config import load_config
    from bendmap.hardware.lab import lab_bench_from_config
    from bendmap.hardware.recorder import SweepRecorder
    from bendmap.hardware.resume import resume_state
    from bendmap.hardware.runner import ExperimentRunner
    from bendmap.hardware.safety import AcquisitionFault, check_levels_g

    cfg = load_config(args.config, sim=args.sim)
    units = sizes_from_text(args.units, "--units") if args.units else (cfg.n_units,)
    if not args.sim and len(units) != 1:
        raise DataError("--units: a bench holds one robot size per acquisition; give one N "
                        "(a list is for --sim)")
    levels = (check_levels_g(floats_from_text(args.tl, "--tl"), cfg.settings, "--tl")
              if args.tl is not None else cfg.levels_g)
    extra = {"bench": "sim", "sim": dict(cfg.sections["sim"].data) if "sim" in cfg.sections
             else {}} if args.sim else {"bench": "lab"}
    plan = plan_from_config(cfg, units, levels, extra)
    progress = _Progress(args.progress, len(plan.sweeps))
    out = Path(args.out)

    def open_bench(n: int) -> Any:
        return sim_bench_from_config(cfg, n) if args.sim else lab_bench_from_config(cfg, n)

    for n in units:  # build (not open) every bench first: a configuration error leaves no file
        open_bench(n)
    state = None
    if args.resume and out.exists():
        state = resume_state(out, plan)
        for r in state.repaired:
            print(f"bendmap acquire: repaired {out}: {r}", file=sys.stderr)
        recorder = SweepRecorder.append(out, state, sync_every=cfg.sync_every, on_sync=progress.synced)
    else:
        recorder = SweepRecorder.create(out, plan, sync_every=cfg.sync_every,
                                        on_sync=progress.synced)
    progress.synced(recorder.samples_synced)
    runner = ExperimentRunner(plan, cfg.settings, recorder, open_bench, progress=progress)
    try:
        report = runner.run(state)
    except AcquisitionFault as exc:
        progress.emit({"event": "fault", **vars(exc.report)})
        raise
    finally:
        recorder.close()
    summary = {"output": str(out), "sweeps_completed": report.sweeps_completed,
               "samples_recorded": report.samples_recorded,
               "samples_in_file": recorder.samples_synced, "bad_frames": report.bad_frames,
               "tension_limited": {str(k): list(v) for k, v in report.tension_limited.items()},
               "repaired": list(report.repaired)}
    if args.json:
        print_json(summary)
    elif args.progress != "jsonl":
        print(f"acquired {report.samples_recorded} samples in {len(report.sweeps_completed)} "
              f"sweep(s); {recorder.samples_synced} samples in {out}", file=sys.stderr)
        for sid, missing in report.tension_limited.items():
            print(f"  sweep {sid}: tension limit reached before {', '.join(missing)} reached "
                  "the stop angle", file=sys.stderr)
    return 0


def _frames(tracker: Any, k: int, pose: str, done: int) -> list[Any]:
    """``k`` tracker frames of one pose, each a progress step (of ``2 k``) on stderr."""
    import logging

    from bendmap._cli._progress import end_progress_line

    log = logging.getLogger("bendmap.calibrate_tracker")
    log.info("recording %d tracker frames, robot %s", k, pose)
    out = []
    for i in range(k):
        out.append(tracker.read_frame())
        log.debug("calibrate-tracker: frame %d of %d, robot %s", i + 1, k, pose,
                  extra={"progress": (done + i + 1, 2 * k)})
    end_progress_line()  # the next prompt starts on its own line
    return out


def run_calibrate(args: argparse.Namespace) -> int:
    """``bendmap calibrate-tracker``."""
    from bendmap.hardware.angle_calibration import calibration_from_frames, save_calibration
    from bendmap.hardware.build import sim_bench_from_config
    from bendmap.hardware.config import load_config

    cfg = load_config(args.config, sim=args.sim)
    n = args.units or cfg.n_units
    if args.frames < 1:
        raise DataError(f"--frames must be >= 1, got {args.frames}")
    if args.sim:
        import logging

        logging.getLogger("bendmap.calibrate_tracker").info(
            "calibrating the simulated tracker (%d units)", n)
        cal = sim_bench_from_config(cfg, n).calibration
    else:
        from bendmap.hardware.lab import tracker_from_config
        from bendmap.naming import unit_names

        known = cfg.section("tracker").number("known_bend_deg", 19.1, lo=1.0, hi=25.0)
        tracker = tracker_from_config(cfg, n)
        with tracker:
            input("Let every unit hang straight (T_s = T_l, relaxed), then press Enter: ")
            straight = _frames(tracker, args.frames, "straight", 0)
            input(f"Pull every unit onto its stop ({known:g} deg), then press Enter: ")
            bent = _frames(tracker, args.frames, f"on the stops ({known:g} deg)", args.frames)
        cal = calibration_from_frames(unit_names(n), straight, [(known, bent)],
                                      note=f"{args.frames} frames straight and at {known:g} deg")
    save_calibration(args.out, cal)
    rows = {u: {"scale": c.scale, "out_of_plane_deg": c.out_of_plane_deg, "below": c.below}
            for u, c in cal.units.items()}
    if args.json:
        print_json({"output": args.out, "units": rows})
    else:
        for u, r in rows.items():
            print(f"{u}: scale {r['scale']:.4f}, out of plane {r['out_of_plane_deg']:.2f} deg, "
                  f"relative to {r['below'] or 'the tracker frame'}")
        print(f"saved {args.out}")
    return 0


def run_devices(args: argparse.Namespace) -> int:
    """``bendmap devices``."""
    from bendmap.hardware.build import devices_from_config, extras_installed, probe_device
    from bendmap.hardware.config import load_config
    from bendmap.hardware.lab import lab_devices_from_config

    extras = extras_installed()
    devices: list[dict[str, str]] = []
    if args.config:
        cfg = load_config(args.config)
        devices = devices_from_config(cfg)
        if args.probe:
            built = lab_devices_from_config(cfg, cfg.n_units).all()
            for row in devices:
                if row["device"] in built:
                    row["status"] = probe_device(built[row["device"]])
    if args.json:
        print_json({"extras": extras, "devices": devices})
        return 0
    print("optional extras:")
    for name, ok in extras.items():
        print(f"  {name}: {'installed' if ok else 'not installed'}")
    if devices:
        print(f"devices in {args.config}:")
        for row in devices:
            status = f" [{row['status']}]" if "status" in row else ""
            where = f" at {row['where']}" if row["where"] else ""
            print(f"  {row['device']}: {row['kind']}{where}{status}")
    return 0
