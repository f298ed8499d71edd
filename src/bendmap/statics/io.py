"""The statics map as versioned JSON (never pickle); the multi-section map is in
:mod:`bendmap.statics.io_sections`, the hysteresis map in :mod:`bendmap.statics.io_hysteresis`,
both reading fields through this module's checked accessors.

The file holds the schema name and version, the bendmap version that wrote it, the SHA-256 of
the source sweeps (:func:`bendmap.statics.map.sweeps_sha256`), the fit and onset settings and, per
(n_units, unit, direction) and T_l level, the onset, the angle range and every polynomial
coefficient (floats written with full precision, so a loaded map evaluates bit for bit like
the saved one). Loading checks every field and rejects unknown schema versions; errors name the
file and the field.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_json, json_from_file
from bendmap.naming import check_direction, check_n_units, check_unit
from bendmap.statics.curve import CurveFit, Piece
from bendmap.statics.fit_settings import LEGACY_MONOTONE_SOLVER, FitSettings
from bendmap.statics.map import StaticsMap, UnitMap
from bendmap.statics.mapcheck import check_unit_map
from bendmap.statics.unitmap import LEVEL_FIELDS
from bendmap.sweeps.onset import OnsetSettings

__all__ = ["SCHEMA", "SCHEMA_VERSION", "check_schema", "map_to_dict", "map_from_dict", "save_map",
           "load_map"]

SCHEMA = "bendmap.statics_map"
SCHEMA_VERSION = 1
_CURVE_FLOATS = ("theta_min_deg", "theta_max_deg", "r2", "rmse_g", "min_slope_g_per_deg")
#: JSON key of each :data:`~bendmap.statics.unitmap.LEVEL_FIELDS` column in a level record
#: (one record per level, so the column ``levels_g`` is that level's ``tl_g``).
_LEVEL_KEYS = {name: ("tl_g" if name == "levels_g" else name) for name in LEVEL_FIELDS}


def _curve_to_dict(c: CurveFit) -> dict[str, Any]:
    return {
        "theta_min_deg": c.theta_min_deg, "theta_max_deg": c.theta_max_deg,
        "breakpoint_deg": c.breakpoint_deg, "r2": c.r2, "rmse_g": c.rmse_g,
        "n_samples": c.n_samples, "monotone": c.monotone,
        "min_slope_g_per_deg": c.min_slope_g_per_deg, "f_test_p": c.f_test_p,
        "criterion": c.criterion,
        "pieces": [{"theta_lo_deg": p.theta_lo_deg, "theta_hi_deg": p.theta_hi_deg,
                    "coef_g": list(p.coef)} for p in c.pieces],
    }


def map_to_dict(smap: StaticsMap) -> dict[str, Any]:
    """The JSON-ready content of a map (see the module docstring)."""
    units = []
    for um in smap.unit_maps:
        levels = []
        for i, curve in enumerate(um.curves):
            lev: dict[str, Any] = {key: float(getattr(um, name)[i])
                                   for name, key in _LEVEL_KEYS.items()}
            lev["curve"] = _curve_to_dict(curve)
            levels.append(lev)
        units.append({"n_units": um.n_units, "unit": um.unit, "direction": um.direction,
                      "levels": levels})
    return {
        "schema": SCHEMA, "schema_version": SCHEMA_VERSION,
        "bendmap_version": smap.bendmap_version, "source": smap.source,
        "source_sha256": smap.source_sha256,
        "fit_settings": smap.settings.to_dict(),
        "onset_settings": {k: getattr(smap.onset_settings, k)
                           for k in smap.onset_settings.__dataclass_fields__},
        "unit_maps": units,
    }


def save_map(smap: StaticsMap, path: str | os.PathLike[str]) -> None:
    """Write a map as JSON, atomically (temp file + rename)."""
    # an unwritable path is a one-line DataError from the atomic writer, naming the path
    atomic_write_json(path, map_to_dict(smap), allow_nan=False)


class _Fields:
    """Typed access to parsed JSON, with errors that name the file and the field."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, where: str, msg: str) -> DataError:
        return DataError(f"{self.source}: field {where!r}: {msg}")

    def get(self, obj: Any, key: str, where: str, kind: str) -> Any:
        if not isinstance(obj, dict):
            return self._raise(where, f"expected an object, got {type(obj).__name__}")
        name = f"{where}.{key}" if where else key
        if key not in obj:
            raise self.fail(name, "missing")
        return self.check(obj[key], name, kind)

    def _raise(self, where: str, msg: str) -> Any:
        raise self.fail(where, msg)

    def check(self, v: Any, name: str, kind: str) -> Any:
        if kind == "float":
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise self.fail(name, f"expected a finite number, got {v!r}")
            return float(v)
        if kind == "float?":
            return None if v is None else self.check(v, name, "float")
        if kind == "int":
            if isinstance(v, bool) or not isinstance(v, int):
                raise self.fail(name, f"expected an integer, got {v!r}")
            return v
        if kind == "bool":
            if not isinstance(v, bool):
                raise self.fail(name, f"expected true or false, got {v!r}")
            return v
        if kind == "str":
            if not isinstance(v, str):
                raise self.fail(name, f"expected a string, got {v!r}")
            return v
        if kind == "list":
            if not isinstance(v, list) or not v:
                raise self.fail(name, f"expected a non-empty list, got {v!r:.60}")
            return v
        if kind == "dict":
            if not isinstance(v, dict):
                raise self.fail(name, f"expected an object, got {v!r:.60}")
            return v
        raise AssertionError(kind)  # pragma: no cover - internal


_S = TypeVar("_S", FitSettings, OnsetSettings)
#: JSON kind of a setting, from the type of its default value.
_KINDS = {bool: "bool", int: "int", float: "float", str: "str", tuple: "orders"}


def _setting(f: _Fields, v: Any, name: str, default: Any) -> Any:
    kind = _KINDS[type(default)]
    if kind == "orders":
        return tuple(f.check(p, f"{name}[{k}]", "int") for k, p in
                     enumerate(f.check(v, name, "list")))
    return f.check(v, name, kind)


def _settings(cls: type[_S], d: dict[str, Any], f: _Fields, where: str) -> _S:
    known = cls.__dataclass_fields__
    extra = sorted(set(d) - set(known))
    if extra:
        raise f.fail(f"{where}.{extra[0]}", f"unknown setting; known: {', '.join(known)}")
    defaults = cls()
    vals = {k: _setting(f, v, f"{where}.{k}", getattr(defaults, k)) for k, v in d.items()}
    try:
        return cls(**vals)
    except (DataError, TypeError, ValueError, OverflowError) as exc:
        raise f.fail(where, str(exc)) from None


def check_schema(d: Any, source: str, schema: str, what: str,
                 versions: tuple[int, ...] = (SCHEMA_VERSION,)) -> _Fields:
    """The field reader of document ``d`` once it is a JSON object of ``schema`` at one of
    ``versions`` (default :data:`SCHEMA_VERSION`; DataError naming ``source`` and the field
    otherwise)."""
    f = _Fields(source)
    if not isinstance(d, dict):
        raise DataError(f"{source}: not {what} (expected a JSON object)")
    got = f.get(d, "schema", "", "str")
    if got != schema:
        raise f.fail("schema", f"expected {schema!r}, got {got!r}")
    version = f.get(d, "schema_version", "", "int")
    if version not in versions:
        raise f.fail("schema_version", f"unsupported version {version}; this bendmap reads "
                                       f"version {', '.join(map(str, versions))}")
    return f


def map_from_dict(d: Any, *, source: str = "<memory>") -> StaticsMap:
    """Rebuild a map from :func:`map_to_dict` content; DataError names source and field."""
    f = check_schema(d, source, SCHEMA, "a statics map")
    fit_doc = f.get(d, "fit_settings", "", "dict")
    fit_doc = {"monotone_solver": LEGACY_MONOTONE_SOLVER, **fit_doc}
    fit_settings = _settings(FitSettings, fit_doc, f, "fit_settings")
    onset_settings = _settings(OnsetSettings, f.get(d, "onset_settings", "", "dict"), f,
                               "onset_settings")
    maps = []
    for i, u in enumerate(f.get(d, "unit_maps", "", "list")):
        w = f"unit_maps[{i}]"
        n, unit, direction = _names(u, f, w)
        cols: dict[str, list[float]] = {k: [] for k in LEVEL_FIELDS}
        curves = []
        for j, lev in enumerate(f.get(u, "levels", w, "list")):
            wl = f"{w}.levels[{j}]"
            for k, key in _LEVEL_KEYS.items():
                cols[k].append(f.get(lev, key, wl, "float"))
            curves.append(_curve(f.get(lev, "curve", wl, "dict"), f, f"{wl}.curve", n, unit,
                                 direction, cols["levels_g"][-1]))
        try:
            um = UnitMap(n, unit, direction, **{k: np.asarray(v) for k, v in cols.items()},
                         curves=tuple(curves))
        except DataError as exc:
            raise f.fail(w, str(exc)) from None
        maps.append(check_unit_map(um, source, w))
    try:
        return StaticsMap(tuple(maps), fit_settings, onset_settings,
                          source_sha256=f.get(d, "source_sha256", "", "str"),
                          source=f.get(d, "source", "", "str"),
                          bendmap_version=f.get(d, "bendmap_version", "", "str"))
    except DataError as exc:
        raise DataError(f"{source}: {exc}") from None


def _names(u: Any, f: _Fields, w: str, *, with_direction: bool = True) -> tuple[int, str, str]:
    """``(n_units, unit, direction)`` of a record, each checked against :mod:`bendmap.naming`
    (``direction`` is ``bend`` for records without one)."""
    n = f.get(u, "n_units", w, "int")
    unit = f.get(u, "unit", w, "str")
    direction = f.get(u, "direction", w, "str") if with_direction else "bend"
    try:
        check_n_units(n)
    except DataError as exc:
        raise f.fail(f"{w}.n_units", str(exc)) from None
    try:
        check_unit(n, unit)
    except DataError as exc:
        raise f.fail(f"{w}.unit", str(exc)) from None
    try:
        check_direction(direction)
    except DataError as exc:
        raise f.fail(f"{w}.direction", str(exc)) from None
    return n, unit, direction


def _curve(c: dict[str, Any], f: _Fields, w: str, n: int, unit: str, direction: str,
           tl: float) -> CurveFit:
    vals = {k: f.get(c, k, w, "float") for k in _CURVE_FLOATS}
    pieces = []
    for i, p in enumerate(f.get(c, "pieces", w, "list")):
        wp = f"{w}.pieces[{i}]"
        coef = f.get(p, "coef_g", wp, "list")
        coef = tuple(f.check(v, f"{wp}.coef_g[{k}]", "float") for k, v in enumerate(coef))
        lo, hi = f.get(p, "theta_lo_deg", wp, "float"), f.get(p, "theta_hi_deg", wp, "float")
        if not hi > lo:
            raise f.fail(wp, f"empty domain [{lo}, {hi}] deg")
        if len(coef) > 8:
            raise f.fail(f"{wp}.coef_g", f"{len(coef)} coefficients; at most 8 (order 7)")
        pieces.append(Piece(lo, hi, coef))
    bp = f.get(c, "breakpoint_deg", w, "float?")
    if (bp is None) != (len(pieces) == 1) or len(pieces) > 2:
        raise f.fail(f"{w}.pieces", "expected one piece without a breakpoint or two with one")
    return CurveFit(pieces=tuple(pieces), breakpoint_deg=bp,
                    n_samples=f.get(c, "n_samples", w, "int"),
                    monotone=f.get(c, "monotone", w, "bool"),
                    f_test_p=f.get(c, "f_test_p", w, "float?"),
                    criterion=f.get(c, "criterion", w, "str"),
                    n_units=n, unit=unit, direction=direction, tl_g=tl, **vals)


def load_map(path: str | os.PathLike[str]) -> StaticsMap:
    """Read a map written by :func:`save_map`.

    Raises
    ------
    DataError
        When the file cannot be read, is not JSON, has another schema or an unknown schema
        version, or a field is missing or malformed (the message names file and field).
    """
    return map_from_dict(json_from_file(path, "map file"), source=str(Path(path)))
