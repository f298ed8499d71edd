"""Build the simulated bench, the acquisition plan and the device listing from a
:class:`~bendmap.hardware.config.BenchConfig`; the real bench's devices are built in
:mod:`bendmap.hardware.lab`.

Nothing here talks to a device: it constructs driver objects, which connect only when the
runner opens them (:func:`probe_device` opens one on request).
"""

from __future__ import annotations

import importlib
import importlib.util
import sys
from collections.abc import Callable, Sequence
from typing import Any

from bendmap.errors import BendmapError, DataError
from bendmap.hardware.angle_calibration import load_calibration
from bendmap.hardware.bench import Bench
from bendmap.hardware.config import BenchConfig, ConfigSection
from bendmap.hardware.recorder import AcquisitionPlan, PlannedSweep
from bendmap.robot import Robot

__all__ = [
    "DEFAULT_SIM_ROBOT",
    "plan_from_config",
    "sim_robot_factory",
    "sim_bench_from_config",
    "probe_device",
    "extras_installed",
    "devices_from_config",
]

#: The simulated robot used by ``--sim`` unless ``[sim] robot`` names a ``module:callable``.
DEFAULT_SIM_ROBOT = "twin"
_SIM_KEYS = {"robot", "seed", "noise", "noise_scale", "stiffness_g_per_mm", "force_noise_g",
             "force_resolution_g", "realtime", "travel_mm", "tolerance_g", "calibration",
             "known_bend_deg"}


def plan_from_config(cfg: BenchConfig, units: Sequence[int], levels_g: Sequence[float],
                     extra: dict[str, Any]) -> AcquisitionPlan:
    """The sweeps (every size in ``units`` x every level, in order) and the shaping settings."""
    sweeps: list[PlannedSweep] = []
    for n in units:
        for tl in levels_g:
            sweeps.append(PlannedSweep(len(sweeps), int(n), float(tl)))
    settings = {**cfg.settings.plan_settings(), **extra}
    return AcquisitionPlan(sweeps=tuple(sweeps), settings=settings)


def _sim_section(cfg: BenchConfig) -> ConfigSection:
    s = cfg.sections.get("sim", ConfigSection(cfg.source, "sim", {}))
    s.check_keys(_SIM_KEYS)
    return s


def _twin_noise(s: ConfigSection) -> Any:
    from bendmap.twin.noise import noise_from_name

    try:
        return noise_from_name(s.string("noise", "default",
                                        choices=("default", "reassembled", "none")),
                               s.number("noise_scale", 1.0, lo=0.0, hi=10.0))
    except DataError as exc:
        raise DataError(f"{s.source}: [sim] {exc}") from None


def sim_robot_factory(cfg: BenchConfig) -> Callable[[int, int], Robot]:
    """``factory(n_units, seed)``: the twin (``[sim] robot = "twin"``, with ``[sim] noise``),
    or any ``"module:callable"`` called as ``callable(n_units=, seed=)``."""
    s = _sim_section(cfg)
    spec = s.string("robot", DEFAULT_SIM_ROBOT)
    if spec == "twin":
        from bendmap.twin.robot import TwinRobot

        noise = _twin_noise(s)
        return lambda n_units, seed: TwinRobot(n_units, noise=noise, seed=seed)
    module, _, attr = spec.partition(":")
    if not module or not attr:
        raise DataError(f"{cfg.source}: [sim] robot = {spec!r}: expected 'twin' or "
                        "'module:callable'")
    try:
        obj = getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise DataError(f"{cfg.source}: [sim] robot = {spec!r}: cannot import it ({exc})") from None
    except Exception as exc:  # the named module's own code failed on import
        raise DataError(f"{cfg.source}: [sim] robot = {spec!r}: importing it failed "
                        f"({type(exc).__name__}: {exc})") from None
    where = f"{cfg.source}: [sim] robot = {spec!r}"
    if not callable(obj):
        raise DataError(f"{where}: {type(obj).__name__} is not callable; expected a class or "
                        "function called as callable(n_units=, seed=) that returns a robot")

    def factory(n_units: int, seed: int) -> Robot:
        try:  # before any tension is applied: user code that fails is a configuration error
            robot = obj(n_units=n_units, seed=seed)
        except Exception as exc:
            raise DataError(f"{where}: calling it as callable(n_units={n_units}, seed={seed}) "
                            f"failed ({type(exc).__name__}: {exc})") from None
        if not isinstance(robot, Robot):
            raise DataError(f"{where}: returned a {type(robot).__name__}, not a robot (it needs "
                            "n_units, unit_names, relax, apply, measure_theta_deg, tensions_g)")
        return robot

    return factory


def sim_bench_from_config(cfg: BenchConfig, n_units: int) -> Bench:
    """A simulated bench (``--sim``) for a robot of ``n_units``.

    The force sensor's noise and resolution default to the twin's noise model (its
    ``force_sd_g`` and ``force_resolution_g``).
    """
    from bendmap.hardware.sim_bench import sim_bench

    s = _sim_section(cfg)
    seed = s.integer("seed", 0, lo=0)
    robot = sim_robot_factory(cfg)(n_units, seed + n_units)
    twin = s.string("robot", DEFAULT_SIM_ROBOT) == "twin"
    noise = _twin_noise(s) if twin else None
    cal_path = s.path("calibration", cfg.folder, None)
    return sim_bench(robot, seed=seed,
                     stiffness_g_per_mm=s.number("stiffness_g_per_mm", 200.0, lo=0.0, lo_open=True),
                     force_noise_g=s.number("force_noise_g", noise.force_sd_g if noise else 0.3,
                                            lo=0.0, hi=100.0),
                     force_resolution_g=s.number(
                         "force_resolution_g", (noise.force_resolution_g or 0.01) if noise else 0.1,
                         lo=0.0, hi=50.0, lo_open=True),
                     travel_mm=s.numbers("travel_mm", [0.0, 100.0], length=2),  # type: ignore[arg-type]
                     tolerance_g=s.number("tolerance_g", 2.0, lo=0.0, lo_open=True),
                     calibration=None if cal_path is None else load_calibration(cal_path),
                     known_deg=s.number("known_bend_deg", 19.1, lo=1.0, hi=25.0))


def probe_device(device: Any) -> str:
    """Open a device, take one reading (frame, tension or status), close it; a status line."""
    try:
        device.open()
        try:
            for reader in ("read_frame", "read", "status"):
                if hasattr(device, reader):
                    getattr(device, reader)()
                    break
        finally:
            device.close()
    except BendmapError as exc:
        return f"not connected: {exc}"
    return "connected"


def _importable(module: str) -> bool:
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):  # ValueError: already imported without a spec
        return module in sys.modules


def extras_installed() -> dict[str, bool]:
    """Which optional dependencies of the drivers are importable."""
    return {
        "serial (pyserial; GRBL guide, force gauge)": _importable("serial"),
        "aurora (scikit-surgerynditracker)": _importable("sksurgerynditracker"),
    }


def devices_from_config(cfg: BenchConfig) -> list[dict[str, str]]:
    """The devices a configuration names, one dict each (kind, where), without connecting."""
    out = []
    for name in ("tracker", "tension", "actuator", "tl_source"):
        sec = cfg.sections.get(name)
        if sec is None:
            out.append({"device": name, "kind": "(not configured)", "where": ""})
            continue
        kind = str(sec.data.get("kind", "?"))
        where = str(sec.data.get("url") or sec.data.get("host") or sec.data.get("serial_port")
                    or ("operator" if kind == "weights" else "probe"))
        if "port" in sec.data and "host" in sec.data:
            where += f":{sec.data['port']}"
        out.append({"device": name, "kind": kind, "where": where})
    sim = cfg.sections.get("sim")
    out.append({"device": "sim robot", "kind": str((sim.data if sim else {}).get(
        "robot", DEFAULT_SIM_ROBOT)), "where": "--sim"})
    return out

