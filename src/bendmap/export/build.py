"""Compiling the C export with the system compiler and calling it from Python (ctypes).

Used by the export tests (C vs Python on random queries) and the benchmarks; on a controller
the generated files are compiled into the firmware instead.
"""

from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from bendmap.errors import DataError, MissingDependencyError

__all__ = ["C_FLAGS", "find_compiler", "compile_shared", "CExport"]

#: Flags the export is checked with: strict C99, all warnings as errors, no FMA contraction
#: (so the arithmetic is the same as numpy's, operation by operation).
C_FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-pedantic", "-Werror", "-ffp-contract=off")


def find_compiler() -> str:
    """The C compiler: ``$CC``, else ``cc``, else ``gcc``; MissingDependencyError if none."""
    for name in (os.environ.get("CC"), "cc", "gcc"):
        if name and shutil.which(name):
            return str(shutil.which(name))
    raise MissingDependencyError("no C compiler found (set CC, or install cc/gcc, e.g. "
                                 "apt-get install -y gcc)")


def compile_shared(sources: Sequence[str | os.PathLike[str]], output: str | os.PathLike[str],
                   *, flags: Sequence[str] = C_FLAGS) -> Path:
    """Compile C sources into a shared library; DataError with the compiler's message."""
    cc = find_compiler()
    out = Path(output)
    cmd = [cc, *flags, "-shared", "-fPIC", "-o", str(out), *map(str, sources)]
    res = subprocess.run(cmd, capture_output=True, text=True, check=False)
    if res.returncode != 0:
        raise DataError(f"compiling {', '.join(map(str, sources))} failed:\n{res.stderr.strip()}")
    return out


_D = ctypes.POINTER(ctypes.c_double)
_I = ctypes.POINTER(ctypes.c_int)


def _ptr(a: np.ndarray, kind: type) -> object:
    return a.ctypes.data_as(kind)


class CExport:
    """A compiled export loaded with ctypes; numpy-array wrappers of its batch functions.

    Parameters
    ----------
    library : path
        The shared library built by :func:`compile_shared`.
    prefix : str
        The export's identifier prefix.
    """

    def __init__(self, library: str | os.PathLike[str], prefix: str = "bendmap") -> None:
        self._lib = ctypes.CDLL(str(Path(library).resolve()))
        self.prefix = prefix
        self._c: dict[str, Any] = {}
        f = self._fn
        f("map_index", ctypes.c_int, [ctypes.c_int] * 3)
        f("feasibility", ctypes.c_int, [ctypes.c_int, ctypes.c_double, ctypes.c_double])
        for name in ("ts_from_theta_batch", "theta_from_ts_batch"):
            f(name, ctypes.c_long, [ctypes.c_int, ctypes.c_long, _D, _D, _D, _I])
        for name in ("ts_from_theta", "theta_from_ts"):
            f(name, ctypes.c_int, [ctypes.c_int, ctypes.c_double, ctypes.c_double, _D])
        f("chain_theta_from_ts", ctypes.c_int,
          [ctypes.c_int, ctypes.c_int, ctypes.c_double, ctypes.c_double, _D])
        self.has_table = hasattr(self._lib, f"{prefix}_ts_from_theta_table")
        if self.has_table:
            f("ts_from_theta_table", ctypes.c_int,
              [ctypes.c_int, ctypes.c_double, ctypes.c_double, _D])
            f("table_bound_g", ctypes.c_double, [ctypes.c_int])

    def _fn(self, name: str, restype: object, argtypes: list[object]) -> None:
        fn = getattr(self._lib, f"{self.prefix}_{name}")
        fn.restype = restype
        fn.argtypes = argtypes
        self._c[name] = fn

    def map_index(self, n_units: int, unit: int, direction: int) -> int:
        """The C map index of (n_units, unit index, direction index), or -1."""
        return int(self._c["map_index"](n_units, unit, direction))

    def _batch(self, fn: Any, m: int, a: np.ndarray, b: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray]:
        a = np.ascontiguousarray(a, dtype=float)
        b = np.ascontiguousarray(b, dtype=float)
        if a.shape != b.shape or a.ndim != 1:
            raise DataError(f"batch inputs must be 1-d arrays of one shape, got {a.shape}, "
                            f"{b.shape}")
        out = np.empty_like(a)
        status = np.empty(a.shape, dtype=np.intc)
        fn(m, a.size, _ptr(a, _D), _ptr(b, _D), _ptr(out, _D), _ptr(status, _I))
        return out, status

    def ts_from_theta(self, m: int, theta_deg: np.ndarray, tl_g: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Inverse statics of map ``m``: ``(ts_g, status)`` arrays (NaN where not OK)."""
        return self._batch(self._c["ts_from_theta_batch"], m, theta_deg, tl_g)

    def theta_from_ts(self, m: int, tl_g: np.ndarray, ts_g: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Forward statics of map ``m``: ``(theta_deg, status)`` arrays."""
        return self._batch(self._c["theta_from_ts_batch"], m, tl_g, ts_g)

    def theta_from_ts_one(self, m: int, tl_g: float, ts_g: float) -> tuple[int, float]:
        """Forward statics of one query through the one-query C function: ``(status, theta)``."""
        out = ctypes.c_double()
        code = self._c["theta_from_ts"](m, tl_g, ts_g, ctypes.byref(out))
        return int(code), float(out.value)

    def feasibility(self, m: int, theta_deg: float, tl_g: float) -> int:
        """Feasibility code of one inverse query."""
        return int(self._c["feasibility"](m, theta_deg, tl_g))

    def chain_theta_from_ts(self, n_units: int, direction: int, tl_g: float, ts_g: float
                            ) -> tuple[int, np.ndarray]:
        """Forward statics of a whole chain: ``(status, theta_deg per unit, distal first)``."""
        out = np.full(n_units, np.nan)
        code = self._c["chain_theta_from_ts"](n_units, direction, tl_g, ts_g, _ptr(out, _D))
        return int(code), out

    def ts_from_theta_table(self, m: int, theta_deg: float, tl_g: float) -> tuple[int, float]:
        """Inverse statics from the dense table: ``(status, ts_g)``."""
        if not self.has_table:
            raise DataError("this export has no table (write it with table=True / --table)")
        out = ctypes.c_double()
        code = self._c["ts_from_theta_table"](m, theta_deg, tl_g, ctypes.byref(out))
        return int(code), float(out.value)

    def table_bound_g(self, m: int) -> float:
        """The table's interpolation error bound for map ``m`` [gf]."""
        return float(self._c["table_bound_g"](m))
