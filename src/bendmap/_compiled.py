"""Which numerical kernels run: compiled (numba) or plain numpy.

numba is optional (``pip install 'bendmap[fast]'``). The compiled kernels (the twin's ramps
and sweeps, :mod:`bendmap.twin.kernel`; the surface bisections,
:mod:`bendmap.hysteresis._numba_surface`; the batched inverse statics,
:mod:`bendmap.statics._numba_inverse`) give the same bits as their numpy paths, which stay.
``BENDMAP_KERNEL`` chooses for all of them: ``auto`` (default: numba when it imports; a
broken install warns and falls back), ``numba`` (required: a missing or broken numba raises
with the install line) or ``numpy``. This module imports no bendmap package but ``errors``
(and numba only when asked, to check it), so the numerical packages can ask it without
importing one another.
"""

from __future__ import annotations

import os
from functools import lru_cache

from bendmap.errors import DataError, require

__all__ = ["BACKENDS", "backend", "compiled"]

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


def compiled() -> bool:
    """The compiled kernels run (:func:`backend` is ``numba``)."""
    return backend() == "numba"


@lru_cache(maxsize=1)
def _require_numba() -> None:
    require("numba", "fast")


@lru_cache(maxsize=1)
def _numba_installed() -> bool:
    """numba can be imported. Installed but broken (e.g. built for another numpy): a warning,
    once, and the numpy kernels."""
    import importlib.util

    if importlib.util.find_spec("numba") is None:
        return False
    try:
        import numba  # noqa: F401
    except (ImportError, RuntimeError, OSError) as exc:
        import warnings

        warnings.warn(f"numba is installed but cannot be imported ({exc}); the numpy kernels "
                      f"run instead (BENDMAP_KERNEL=numpy silences this)", RuntimeWarning,
                      stacklevel=3)
        return False
    return True
