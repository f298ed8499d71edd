"""The exception hierarchy of bendmap.

Every error that bendmap raises on purpose is a :class:`BendmapError`, so that a caller (and the
command line) can catch one type. The subclasses say what went wrong:

- :class:`DataError`: input data (a file, a table, an argument) is malformed or out of range;
  messages name the file, line, field, value and the valid range.
- :class:`InfeasibleError`: a request lies outside what the robot or the calibrated map can do;
  carries the reason and, where one exists, the closest feasible point.
- :class:`DeviceError`: a hardware device (or its simulation) faulted or stopped answering.
- :class:`MissingDependencyError`: an optional extra is not installed; says what to install.
"""

from __future__ import annotations

from typing import Any

__all__ = [
    "BendmapError",
    "DataError",
    "InfeasibleError",
    "DeviceError",
    "MissingDependencyError",
]


class BendmapError(Exception):
    """Base class of every error bendmap raises on purpose."""


class DataError(BendmapError, ValueError):
    """Malformed or out-of-range input data or arguments."""


class InfeasibleError(BendmapError, ValueError):
    """A request outside the feasible (calibrated) domain.

    Attributes
    ----------
    reason : str
        Short machine-readable reason, e.g. ``"below_onset"``, ``"above_max"``, ``"tl_range"``.
    closest : dict or None
        The closest feasible point, keyed by variable name with units (e.g. ``{"theta_deg": 2.5}``).
    """

    def __init__(self, message: str, *, reason: str = "infeasible",
                 closest: dict[str, Any] | None = None) -> None:
        super().__init__(message)
        self.reason = reason
        self.closest = closest


class DeviceError(BendmapError, RuntimeError):
    """A hardware device (real or simulated) faulted, timed out or reported an alarm."""


class MissingDependencyError(BendmapError, ImportError):
    """An optional dependency is missing; the message carries the install hint."""


def require(module: str, extra: str) -> Any:
    """Import an optional dependency lazily, or raise with an install hint.

    Parameters
    ----------
    module : str
        Importable module name, e.g. ``"serial"``.
    extra : str
        The bendmap extra that installs it, e.g. ``"serial"``.
    """
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError as exc:
        missing = exc.name if isinstance(exc, ModuleNotFoundError) else None
        if missing is not None and (module == missing or module.startswith(missing + ".")):
            raise MissingDependencyError(
                f"optional dependency {module!r} is not installed; "
                f"install it with: python3 -m pip install 'bendmap[{extra}]'"
            ) from exc
        raise MissingDependencyError(  # installed, but broken (e.g. built for another numpy)
            f"optional dependency {module!r} is installed but cannot be imported ({exc}); "
            f"reinstall it with: python3 -m pip install --upgrade 'bendmap[{extra}]'"
        ) from exc
