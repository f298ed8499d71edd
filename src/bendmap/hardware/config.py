"""The bench configuration file (``BENCH.toml``), validated.

Every key is checked; a mistake raises :class:`~bendmap.errors.DataError` naming the file, the
table and key, the value and what is allowed. The format, with a full example, is in
``docs/acquisition.md``; ``examples/bench_sim.toml`` and ``examples/bench_lab.toml`` are
ready to copy. TOML is read with :mod:`tomllib` (Python >= 3.11) or, on Python 3.10, with the
``tomli`` package (``python3 -m pip install tomli``).
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bendmap.errors import DataError
from bendmap.fileio import toml_from_file
from bendmap.hardware.safety import RunSettings, check_levels_g
from bendmap.naming import MAX_UNITS

__all__ = ["BenchConfig", "ConfigSection", "load_config", "config_from_dict", "SECTIONS"]

SECTIONS = ("experiment", "safety", "tracker", "tension", "actuator", "tl_source", "sim")
_EXPERIMENT = {"n_units", "levels_g", "ramp_rate_g_per_s", "sample_period_s", "stop_angle_deg",
               "sync_every"}
_SAFETY = {"ts_max_g", "angle_limit_deg", "ts_jump_g", "max_bad_frames", "max_quality",
           "max_ramp_rate_g_per_s"}
_MISSING = object()


@dataclass(frozen=True)
class ConfigSection:
    """One table of the file, with typed, range-checked getters that name the file and key."""

    source: str
    name: str
    data: Mapping[str, Any]

    def _where(self, key: str) -> str:
        return f"{self.source}: [{self.name}] {key}"

    def check_keys(self, allowed: set[str]) -> None:
        """Fail on a key that is not in ``allowed`` (a misspelt key is never ignored)."""
        for key in self.data:
            if key not in allowed:
                raise DataError(f"{self._where(key)}: unknown key; allowed: "
                                f"{', '.join(sorted(allowed))}")

    def has(self, key: str) -> bool:
        """True when the key is present."""
        return key in self.data

    def _get(self, key: str, default: Any) -> Any:
        value = self.data.get(key, default)
        if value is _MISSING:
            raise DataError(f"{self._where(key)}: missing (required)")
        return value

    def number(self, key: str, default: Any = _MISSING, *, lo: float = -math.inf,
               hi: float = math.inf, lo_open: bool = False) -> float:
        """A real number in ``[lo, hi]`` (``(lo, hi]`` with ``lo_open``)."""
        v = self._get(key, default)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise DataError(f"{self._where(key)} = {v!r}: expected a finite number")
        if v < lo or v > hi or (lo_open and v == lo):
            left = "(" if lo_open else "["
            raise DataError(f"{self._where(key)} = {v!r}: out of range {left}{lo:g}, {hi:g}]")
        return float(v)

    def integer(self, key: str, default: Any = _MISSING, *, lo: int = -sys.maxsize,
                hi: int = sys.maxsize) -> int:
        """An integer in ``[lo, hi]``."""
        v = self._get(key, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise DataError(f"{self._where(key)} = {v!r}: expected an integer")
        if not lo <= v <= hi:
            raise DataError(f"{self._where(key)} = {v!r}: out of range {lo}..{hi}")
        return v

    def string(self, key: str, default: Any = _MISSING, *,
               choices: Sequence[str] | None = None) -> str:
        """A string (one of ``choices`` when given)."""
        v = self._get(key, default)
        if not isinstance(v, str):
            raise DataError(f"{self._where(key)} = {v!r}: expected a string")
        if choices is not None and v not in choices:
            raise DataError(f"{self._where(key)} = {v!r}: not one of {', '.join(choices)}")
        return v

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        """``true`` or ``false``."""
        v = self._get(key, default)
        if not isinstance(v, bool):
            raise DataError(f"{self._where(key)} = {v!r}: expected true or false")
        return v

    def numbers(self, key: str, default: Any = _MISSING, *, lo: float = -math.inf,
                hi: float = math.inf, length: int | None = None) -> tuple[float, ...]:
        """A list of numbers in ``[lo, hi]`` (of ``length`` items when given)."""
        v = self._get(key, default)
        if not isinstance(v, (list, tuple)) or not v:
            raise DataError(f"{self._where(key)} = {v!r}: expected a non-empty list of numbers")
        if length is not None and len(v) != length:
            raise DataError(f"{self._where(key)} = {v!r}: expected {length} numbers")
        sub = ConfigSection(self.source, self.name, {f"{key}[{i}]": x for i, x in enumerate(v)})
        return tuple(sub.number(f"{key}[{i}]", lo=lo, hi=hi) for i in range(len(v)))

    def table(self, key: str) -> ConfigSection:
        """A sub-table ``[name.key]``."""
        v = self._get(key, _MISSING)
        if not isinstance(v, Mapping):
            raise DataError(f"{self._where(key)}: expected a table")
        return ConfigSection(self.source, f"{self.name}.{key}", v)

    def path(self, key: str, base: Path, default: Any = _MISSING) -> Path | None:
        """A file path, relative to the configuration file's folder."""
        v = self._get(key, default)
        if v is None:
            return None
        p = Path(self.string(key))
        return p if p.is_absolute() else base / p


@dataclass(frozen=True)
class BenchConfig:
    """A validated bench configuration.

    ``tracker``, ``tension``, ``actuator``, ``tl_source`` and ``sim`` stay as
    :class:`ConfigSection` objects; :mod:`bendmap.hardware.build` (the simulated bench) and
    :mod:`bendmap.hardware.lab` (the real devices) read (and check) them when they build the
    devices, so a simulated run does not need a complete lab section.
    """

    source: str
    folder: Path
    n_units: int
    levels_g: tuple[float, ...]
    sync_every: int
    settings: RunSettings
    sections: Mapping[str, ConfigSection] = field(default_factory=dict)

    def section(self, name: str) -> ConfigSection:
        """A device section (``tracker``, ``tension``, ``actuator``, ``tl_source``, ``sim``)."""
        if name not in self.sections:
            raise DataError(f"{self.source}: missing table [{name}]")
        return self.sections[name]


def config_from_dict(data: Mapping[str, Any], source: str = "<memory>",
                     folder: Path | None = None, *, sim: bool = False) -> BenchConfig:
    """Validate a parsed configuration; ``sim`` picks the simulation's defaults (no pacing)."""
    for key in data:
        if key not in SECTIONS:
            raise DataError(f"{source}: unknown table [{key}]; allowed: {', '.join(SECTIONS)}")
    sections = {k: ConfigSection(source, k, v) for k, v in data.items() if isinstance(v, Mapping)}
    for k, v in data.items():
        if not isinstance(v, Mapping):
            raise DataError(f"{source}: {k} must be a table [{k}], got {v!r}")
    exp = sections.get("experiment", ConfigSection(source, "experiment", {}))
    exp.check_keys(_EXPERIMENT)
    saf = sections.get("safety", ConfigSection(source, "safety", {}))
    saf.check_keys(_SAFETY)
    n_units = exp.integer("n_units", 1, lo=1, hi=MAX_UNITS)
    levels = exp.numbers("levels_g", [100, 200, 300, 500, 700, 900, 1000], lo=1.0, hi=20000.0)
    realtime = not sim
    if sim and "sim" in sections and sections["sim"].has("realtime"):
        realtime = sections["sim"].boolean("realtime")
    defaults = RunSettings()
    try:
        settings = RunSettings(
            ramp_rate_g_per_s=exp.number("ramp_rate_g_per_s", defaults.ramp_rate_g_per_s,
                                         lo=0.0, lo_open=True),
            sample_period_s=exp.number("sample_period_s", defaults.sample_period_s, lo=0.0,
                                       hi=60.0, lo_open=True),
            stop_angle_deg=exp.number("stop_angle_deg", defaults.stop_angle_deg, lo=0.0, hi=25.0,
                                      lo_open=True),
            ts_max_g=saf.number("ts_max_g", defaults.ts_max_g, lo=0.0, hi=20000.0, lo_open=True),
            angle_limit_deg=saf.number("angle_limit_deg", defaults.angle_limit_deg, lo=0.0,
                                       hi=25.0, lo_open=True),
            ts_jump_g=saf.number("ts_jump_g", defaults.ts_jump_g, lo=0.0, lo_open=True),
            max_bad_frames=saf.integer("max_bad_frames", defaults.max_bad_frames, lo=1, hi=1000),
            max_quality=saf.number("max_quality", defaults.max_quality, lo=0.0, lo_open=True)
            if saf.has("max_quality") else math.inf,
            max_ramp_rate_g_per_s=saf.number("max_ramp_rate_g_per_s",
                                             defaults.max_ramp_rate_g_per_s, lo=0.0,
                                             lo_open=True),
            realtime=realtime,
        )
    except DataError as exc:
        raise DataError(f"{source}: {exc}") from None
    levels = check_levels_g(levels, settings, f"{source}: [experiment] levels_g")
    return BenchConfig(source=source, folder=folder or Path("."), n_units=n_units,
                       levels_g=levels, sync_every=exp.integer("sync_every", 8, lo=1, hi=10000),
                       settings=settings, sections=sections)


def load_config(path: str | os.PathLike[str], *, sim: bool = False) -> BenchConfig:
    """Read and validate a ``BENCH.toml`` file."""
    p = Path(path)
    data = toml_from_file(p, "bench configuration")  # also: not UTF-8, binary, not TOML
    return config_from_dict(data, source=str(p), folder=p.parent, sim=sim)
