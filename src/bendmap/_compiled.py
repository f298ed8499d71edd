"""Which numerical kernels run: compiled (numba) or plain numpy.

numba is optional (``pip install 'bendmap[fast]'``). The compiled kernels (the twin's ramps
and sweeps, :mod:`bendmap.twin.kernel`; the surface bisections,
:mod:`bendmap.hysteresis._numba_surface`) give the same bits as their numpy paths, which stay.
``BENDMAP_KERNEL`` chooses for all of them: ``auto`` (default: numba when it is installed),
``numba`` (required: a missing numba raises with the install line) or ``numpy``. This module
imports neither numba nor any bendmap package but ``errors``, so the numerical packages can
ask it without importing one another.
"""

from __future__ import annotations

import os
from functools import lru_cache

from bendmap.errors import DataError, require

__all__ = ["BACKENDS", "backend"]

#: Values of ``BENDMAP_KERNEL``.
BACKENDS: tuple[str, ...] = ("auto", "numba", "numpy")
_ENV = "BENDMAP_KERNEL"


def backend() -> str:
    """The kernels in use: ``numba`` or ``numpy`` (``BENDMAP_KERNEL``; DataError on a bad value,
    MissingDependencyError for ``numba`` when it is not installed)."""
    choice = os.environ.get(_ENV, "auto").strip().lower() or "auto"
    if choice not in BACKENDS:
        raise DataError(f"{_ENV}={choice!r}: expected one of {', '.join(BACKENDS)}")
    if choice == "numpy":
        return "numpy"
    if choice == "numba":
        _require_numba()
        return "numba"
    return "numba" if _numba_installed() else "numpy"


@lru_cache(maxsize=1)
def _require_numba() -> None:
    require("numba", "fast")


@lru_cache(maxsize=1)
def _numba_installed() -> bool:
    import importlib.util

    return importlib.util.find_spec("numba") is not None
