"""Build the real bench from a :class:`~bendmap.hardware.config.BenchConfig`: the tracker, the
T_s force sensor (Net F/T or a serial gauge), the linear guide and its tension loop, and the
T_l source (hanging weights or an actuator), each from its section of ``bench.toml``.

Nothing here talks to a device: it constructs driver objects, which connect only when the
runner opens them. The simulated bench, the plan and the device listing are in
:mod:`bendmap.hardware.build`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from bendmap.errors import DataError
from bendmap.hardware.angle_calibration import BASE_SENSOR, load_calibration
from bendmap.hardware.bench import Bench
from bendmap.hardware.config import BenchConfig, ConfigSection
from bendmap.hardware.protocols import TendonActuator, TensionSensor, TlSource
from bendmap.hardware.samples import ForceCalibration
from bendmap.hardware.tension import TensionLoop
from bendmap.naming import MAX_UNITS, unit_names

if TYPE_CHECKING:
    from bendmap.hardware.aurora import AuroraTracker

__all__ = ["tracker_from_config", "LabDevices", "lab_devices_from_config", "lab_bench_from_config"]

_GRBL_KEYS = {"kind", "url", "baudrate", "axis", "travel_mm", "safe_position_mm",
              "feed_mm_per_min", "gain_mm_per_g", "tolerance_g", "max_step_mm", "max_iterations",
              "timeout_s"}
_NETFT_KEYS = {"kind", "host", "port", "axis", "counts_per_unit", "unit", "sign", "tare_g",
               "timeout_s", "retries"}
_GAUGE_KEYS = {"kind", "url", "baudrate", "request", "line_regex", "unit", "counts_per_unit",
               "sign", "tare_g", "timeout_s"}
_TRACKER_KEYS = {"kind", "serial_port", "ports_to_probe", "port_handles", "calibration",
                 "known_bend_deg"}


def _force_sensor(s: ConfigSection) -> TensionSensor:
    kind = s.string("kind", choices=("netft", "gauge"))
    if kind == "netft":
        from bendmap.hardware.netft import RDT_PORT, NetFTSensor
        s.check_keys(_NETFT_KEYS)
        cal = ForceCalibration(counts_per_unit=s.number("counts_per_unit", 1_000_000, lo=0.0,
                                                        lo_open=True),
                               unit=s.string("unit", "N", choices=("N", "lbf")),
                               sign=s.number("sign", 1.0, lo=-1.0, hi=1.0),
                               tare_g=s.number("tare_g", 0.0))
        return NetFTSensor(s.string("host"), s.integer("port", RDT_PORT, lo=1, hi=65535),
                           calibration=cal, axis=s.string("axis", "Fz", choices=("Fx", "Fy", "Fz")),
                           timeout_s=s.number("timeout_s", 0.25, lo=0.0, hi=10.0, lo_open=True),
                           retries=s.integer("retries", 2, lo=0, hi=10))
    from bendmap.hardware.force_gauge import DEFAULT_LINE_REGEX, SerialForceGauge
    s.check_keys(_GAUGE_KEYS)
    cal = ForceCalibration(counts_per_unit=s.number("counts_per_unit", 1.0, lo=0.0, lo_open=True),
                           unit=s.string("unit", "N", choices=("N", "lbf", "g", "gf", "kgf")),
                           sign=s.number("sign", 1.0, lo=-1.0, hi=1.0),
                           tare_g=s.number("tare_g", 0.0))
    request = s.string("request", "?\r")
    return SerialForceGauge(s.string("url"), calibration=cal, request=request or None,
                            line_regex=s.string("line_regex", DEFAULT_LINE_REGEX),
                            baudrate=s.integer("baudrate", 9600, lo=300, hi=4_000_000),
                            timeout_s=s.number("timeout_s", 0.5, lo=0.0, hi=10.0, lo_open=True))


def _guide_and_loop(s: ConfigSection, sensor: TensionSensor) -> tuple[TendonActuator, TensionLoop, float]:
    from bendmap.hardware.grbl import GrblGuide
    s.string("kind", "grbl", choices=("grbl",))
    s.check_keys(_GRBL_KEYS)
    travel = s.numbers("travel_mm", length=2)
    if travel[0] >= travel[1]:
        raise DataError(f"{s.source}: [{s.name}] travel_mm = {list(travel)!r}: min must be < max")
    safe = s.number("safe_position_mm", travel[0], lo=travel[0], hi=travel[1])
    guide = GrblGuide(s.string("url"), axis=s.string("axis", "X", choices=("X", "Y", "Z")),
                      travel_mm=(travel[0], travel[1]),
                      feed_mm_per_min=s.number("feed_mm_per_min", 60.0, lo=0.0, hi=10000.0,
                                               lo_open=True),
                      baudrate=s.integer("baudrate", 115200, lo=300, hi=4_000_000),
                      timeout_s=s.number("timeout_s", 2.0, lo=0.0, hi=60.0, lo_open=True))
    loop = TensionLoop(guide, sensor,
                       gain_mm_per_g=s.number("gain_mm_per_g", 0.005, lo=0.0, hi=1.0, lo_open=True),
                       tolerance_g=s.number("tolerance_g", 2.0, lo=0.0, lo_open=True),
                       max_step_mm=s.number("max_step_mm", 0.5, lo=0.0, hi=50.0, lo_open=True),
                       max_iterations=s.integer("max_iterations", 50, lo=1, hi=10000))
    return guide, loop, safe


def tracker_from_config(cfg: BenchConfig, n_units: int) -> AuroraTracker:
    """The configured tracker, with a sensor for each unit of ``n_units`` (and ``base``)."""
    from bendmap.hardware.aurora import AuroraTracker

    t = cfg.section("tracker")
    t.check_keys(_TRACKER_KEYS)
    t.string("kind", "aurora", choices=("aurora",))
    handles_sec = t.table("port_handles")
    names = unit_names(n_units)
    handles_sec.check_keys({u for k in range(1, MAX_UNITS + 1) for u in unit_names(k)} | {BASE_SENSOR})
    handles = {n: handles_sec.integer(n, lo=0, hi=255) for n in (*names, BASE_SENSOR)
               if handles_sec.has(n) or n != BASE_SENSOR}
    port: str | int | None = t.data.get("serial_port")
    if port is not None and not isinstance(port, (str, int)):
        raise DataError(f"{t.source}: [tracker] serial_port = {port!r}: expected a name or index")
    tracker = AuroraTracker(handles, serial_port=port,
                            ports_to_probe=t.integer("ports_to_probe", 20, lo=1, hi=256))
    return tracker


@dataclass(frozen=True)
class LabDevices:
    """The real devices a configuration describes (built, not connected)."""

    tracker: AuroraTracker
    sensor: TensionSensor
    actuator: TendonActuator
    loop: TensionLoop
    safe_position_mm: float
    tl_source: TlSource

    def all(self) -> dict[str, Any]:
        """Name -> device, in the order of :func:`devices_from_config`."""
        return {"tracker": self.tracker, "tension": self.sensor, "actuator": self.actuator,
                "tl_source": self.tl_source}


def lab_devices_from_config(cfg: BenchConfig, n_units: int, *,
                            prompt: Callable[[str], str] = input) -> LabDevices:
    """The real devices of the configuration for a robot of ``n_units``."""
    from bendmap.hardware.tl_source import ActuatorTlSource, HangingWeights

    tracker = tracker_from_config(cfg, n_units)
    sensor = _force_sensor(cfg.section("tension"))
    guide, loop, safe = _guide_and_loop(cfg.section("actuator"), sensor)
    tl = cfg.sections.get("tl_source", ConfigSection(cfg.source, "tl_source", {}))
    kind = tl.string("kind", "weights", choices=("weights", "actuator"))
    source: TlSource
    if kind == "weights":
        tl.check_keys({"kind"})
        source = HangingWeights(prompt)
    else:
        tl.check_keys({"kind", "actuator", "tension"})
        _, tl_loop, _ = _guide_and_loop(tl.table("actuator"), _force_sensor(tl.table("tension")))
        source = ActuatorTlSource(tl_loop)
    return LabDevices(tracker, sensor, guide, loop, safe, source)


def lab_bench_from_config(cfg: BenchConfig, n_units: int, *,
                          prompt: Callable[[str], str] = input) -> Bench:
    """The real bench described by the configuration, for a robot of ``n_units``."""
    t = cfg.section("tracker")
    cal_path = t.path("calibration", cfg.folder, None)
    if cal_path is None:
        raise DataError(f"{t.source}: [tracker] calibration: missing (required); run "
                        "'bendmap calibrate-tracker' first")
    calibration = load_calibration(cal_path)
    d = lab_devices_from_config(cfg, n_units, prompt=prompt)
    return Bench(n_units=n_units, tracker=d.tracker, sensor=d.sensor, actuator=d.actuator,
                 tl_source=d.tl_source, loop=d.loop, calibration=calibration,
                 safe_position_mm=d.safe_position_mm)
