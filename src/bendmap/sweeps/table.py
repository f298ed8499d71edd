"""The sweep table: one row per sample of a T_s sweep at a fixed T_l level.

Columns (``docs/conventions.md``), in this order:

========== ======= ==================================================================
column     type    meaning [unit]
========== ======= ==================================================================
n_units    int     number of serial units in the robot under test (1 .. 12)
unit       str     unit name for that size (:func:`bendmap.naming.unit_names`)
direction  str     ``bend`` (T_s rising) or ``release`` (T_s falling)
tl_g       float   T_l, the fixed (proximal-side) tendon tension [gf]
ts_g       float   T_s, the pulled tendon tension [gf]
theta_deg  float   bending angle of the unit [deg], -5 .. 25 (-25 .. 25 with ``section``)
sweep_id   int     identifies one sweep (one T_l level of one run); >= 0
sample     int     sample index within the sweep; >= 0
host_time_s  float optional: host clock at the sample [s]
device_frame int   optional: the tracker's frame number
n_sections int     optional (multi-section robots): sections of the robot, 1 .. 8
section    int     optional: the row's section, 1 (distal) .. n_sections; ``n_units``,
                   ``unit``, ``tl_g`` and ``ts_g`` are then that section's
experiment str     optional: ``section`` (the section alone, the sections proximal to it
                   held straight) or ``coupling`` (the whole robot; the other sections'
                   tensions are in their own rows of the same sweep_id and sample)
========== ======= ==================================================================

The three multi-section columns come together or not at all (``docs/multisection.md``).

A sample of an n-unit robot produces n rows (one per unit) with the same ``sweep_id`` and
``sample``. :class:`Sweeps` holds the columns as read-only numpy arrays; the CSV form is read
and written by :mod:`bendmap.sweeps.io`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bendmap.errors import DataError
from bendmap.naming import DIRECTIONS

__all__ = [
    "REQUIRED_COLUMNS",
    "OPTIONAL_COLUMNS",
    "INT_COLUMNS",
    "FLOAT_COLUMNS",
    "STR_COLUMNS",
    "SECTION_COLUMNS",
    "EXPERIMENTS",
    "THETA_RANGE_DEG",
    "SECTION_THETA_RANGE_DEG",
    "MIN_SAMPLES_PER_LEVEL",
    "Sweeps",
    "SweepKey",
    "concat_sweeps",
]

REQUIRED_COLUMNS: tuple[str, ...] = (
    "n_units", "unit", "direction", "tl_g", "ts_g", "theta_deg", "sweep_id", "sample",
)
#: Optional columns of a single-section bench (what the recorder writes).
OPTIONAL_COLUMNS: tuple[str, ...] = ("host_time_s", "device_frame")
INT_COLUMNS = ("n_units", "sweep_id", "sample", "device_frame", "n_sections", "section")
FLOAT_COLUMNS = ("tl_g", "ts_g", "theta_deg", "host_time_s")
STR_COLUMNS = ("unit", "direction", "experiment")
#: The columns of a multi-section table, present together or not at all.
SECTION_COLUMNS: tuple[str, ...] = ("n_sections", "section", "experiment")
#: Values of the ``experiment`` column.
EXPERIMENTS: tuple[str, ...] = ("section", "coupling")
_OPTIONAL = OPTIONAL_COLUMNS + SECTION_COLUMNS

#: Valid range of a measured bending angle [deg].
THETA_RANGE_DEG: tuple[float, float] = (-5.0, 25.0)
#: Valid range in a multi-section table (``section`` column): sections bend both ways, and a
#: driven proximal section bends the sections distal to it the other way (tension propagation).
SECTION_THETA_RANGE_DEG: tuple[float, float] = (-25.0, 25.0)
#: Valid range of a tension [gf].
TENSION_RANGE_G: tuple[float, float] = (0.0, 20000.0)
#: Fewest samples a (n_units, unit, direction, tl_g) group needs to be fitted.
MIN_SAMPLES_PER_LEVEL = 8


@dataclass(frozen=True)
class SweepKey:
    """Identifies one curve: a unit of an n-unit robot, a direction and a T_l level."""

    n_units: int
    unit: str
    direction: str
    tl_g: float


def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, copy=True)
    a.setflags(write=False)
    return a


@dataclass(frozen=True)
class Sweeps:
    """A validated sweep table (struct of read-only arrays, one element per row).

    Build it with :func:`~bendmap.sweeps.columns.sweeps_from_columns` or
    :func:`~bendmap.sweeps.io.read_sweeps`, which validate; the
    constructor only checks lengths. ``source`` names where the rows came from (for messages).
    """

    n_units: np.ndarray
    unit: np.ndarray
    direction: np.ndarray
    tl_g: np.ndarray
    ts_g: np.ndarray
    theta_deg: np.ndarray
    sweep_id: np.ndarray
    sample: np.ndarray
    host_time_s: np.ndarray | None = None
    device_frame: np.ndarray | None = None
    n_sections: np.ndarray | None = None
    section: np.ndarray | None = None
    experiment: np.ndarray | None = None
    source: str = field(default="<memory>", compare=False)

    def __post_init__(self) -> None:
        n = len(self.n_units)
        for name in REQUIRED_COLUMNS + _OPTIONAL:
            value = getattr(self, name)
            if value is None:
                continue
            if len(value) != n:
                raise DataError(f"{self.source}: column {name!r} has {len(value)} rows, "
                                f"expected {n}")
            object.__setattr__(self, name, _readonly(value))

    def __len__(self) -> int:
        return len(self.n_units)

    def columns(self) -> dict[str, np.ndarray]:
        """The columns present, in file order."""
        out = {name: getattr(self, name) for name in REQUIRED_COLUMNS}
        for name in _OPTIONAL:
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out

    def mask(self, **where: Any) -> np.ndarray:
        """Boolean row mask where every given column equals the given value."""
        m = np.ones(len(self), dtype=bool)
        for name, value in where.items():
            col = getattr(self, name)
            if col is None:
                raise DataError(f"{self.source}: no column {name!r}")
            if isinstance(value, str) and col.dtype.kind == "U":
                codes, code_of = self._codes(name)
                m &= codes == code_of.get(value, -1)
            else:
                m &= col == value
        return m

    def _codes(self, name: str) -> tuple[np.ndarray, dict[str, int]]:
        """A string column as integer codes, and the code of each value (computed once: the
        fitting stages mask the same table hundreds of times)."""
        cache: dict[str, tuple[np.ndarray, dict[str, int]]] = self.__dict__.setdefault(
            "_code_cache", {})
        if name not in cache:
            values, codes = np.unique(getattr(self, name), return_inverse=True)
            cache[name] = (codes.ravel(), {str(v): i for i, v in enumerate(values)})
        return cache[name]

    def _code_parts(self, name: str) -> tuple[list[str], np.ndarray]:
        """The distinct values of a string column (sorted) and each row's index into them."""
        codes, code_of = self._codes(name)
        return sorted(code_of, key=code_of.__getitem__), codes

    def take(self, mask_or_index: np.ndarray) -> Sweeps:
        """A new table of the selected rows (boolean mask or integer index). The string
        columns' codes computed so far go along (the selected rows' codes, the same value ->
        code table), so the new table does not sort its strings again."""
        cols = {k: v[mask_or_index] for k, v in self.columns().items()}
        out = Sweeps(**cols, source=self.source)
        cache = self.__dict__.get("_code_cache")
        if cache:
            out.__dict__["_code_cache"] = {name: (codes[mask_or_index], code_of)
                                           for name, (codes, code_of) in cache.items()}
        return out

    def sizes(self) -> tuple[int, ...]:
        """The robot sizes present, ascending."""
        return tuple(int(v) for v in np.unique(self.n_units))

    def levels(self, n_units: int, direction: str = "bend") -> np.ndarray:
        """The T_l levels [gf] present for a robot size and direction, ascending."""
        return np.unique(self.tl_g[self.mask(n_units=n_units, direction=direction)])

    def group_codes(self) -> tuple[list[tuple[Any, np.ndarray]], np.ndarray]:
        """One integer per row naming its (n_units, unit, direction, tl_g) group (no Python
        loop over the rows), and the (values, inverse) parts it was mixed from, in that order:
        ``code = ((n * U + u) * D + d) * L + l``."""
        parts: list[tuple[Any, np.ndarray]] = [
            np.unique(self.n_units, return_inverse=True), self._code_parts("unit"),
            self._code_parts("direction"), np.unique(self.tl_g, return_inverse=True)]
        code = np.zeros(len(self), dtype=np.int64)
        for values, inverse in parts:
            code = code * len(values) + inverse.ravel()
        return parts, code

    def keys(self) -> list[SweepKey]:
        """Every (n_units, unit, direction, tl_g) group present, sorted."""
        if len(self) == 0:
            return []
        parts, code = self.group_codes()
        seen = set()
        for c in np.unique(code).tolist():
            idx = []
            for values, _ in reversed(parts):
                c, i = divmod(c, len(values))
                idx.append(values[i])
            n, u, d, t = reversed(idx)
            seen.add((int(n), str(u), str(d), float(t)))
        order = {name: i for i, name in enumerate(("distal", "middle", "proximal", "unit"))}
        return [SweepKey(*k) for k in sorted(
            seen, key=lambda k: (k[0], order.get(k[1], 9), k[1], DIRECTIONS.index(k[2]), k[3]))]

    def curve(self, key: SweepKey) -> tuple[np.ndarray, np.ndarray]:
        """``(ts_g, theta_deg)`` of one group, in recorded order (sweep_id, sample)."""
        m = self.mask(n_units=key.n_units, unit=key.unit, direction=key.direction) & (
            self.tl_g == key.tl_g)
        idx = np.flatnonzero(m)
        idx = idx[np.lexsort((self.sample[idx], self.sweep_id[idx]))]
        return self.ts_g[idx], self.theta_deg[idx]

    def groups(self) -> Iterator[tuple[SweepKey, np.ndarray, np.ndarray]]:
        """Iterate ``(key, ts_g, theta_deg)`` over every group."""
        for key in self.keys():
            ts, th = self.curve(key)
            yield key, ts, th


def concat_sweeps(parts: list[Sweeps], *, source: str = "<memory>") -> Sweeps:
    """Concatenate tables (optional columns kept only when every part has them)."""
    if not parts:
        raise DataError("concat_sweeps: no tables given")
    cols: dict[str, np.ndarray] = {}
    for name in REQUIRED_COLUMNS + _OPTIONAL:
        vals = [getattr(p, name) for p in parts]
        if any(v is None for v in vals):
            continue
        cols[name] = np.concatenate(vals)
    return Sweeps(**cols, source=source)
