"""bendmap: inverse statics, digital twin and path planning for tendon-driven discrete continuum
robots (TDCRs) with ball-socket joints and Nitinol rods, after Kim & Wi, Robotics 2025, 14(7), 91.

Conventions (units, unit names, directions, signs, frames) are in ``docs/conventions.md``.
"""

from __future__ import annotations

__version__ = "0.1.0"

from bendmap.errors import (
    BendmapError,
    DataError,
    DeviceError,
    InfeasibleError,
    MissingDependencyError,
)

__all__ = [
    "__version__",
    "BendmapError",
    "DataError",
    "DeviceError",
    "InfeasibleError",
    "MissingDependencyError",
]
