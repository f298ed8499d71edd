"""The settings of the validation protocol (:class:`ValidationSettings`): the grid of target
angles and T_l, the units, repetitions, the approach and the settling and measuring windows;
the defaults are the paper's grid (Section 3.1). The protocol that uses them is
:mod:`bendmap.validation.protocol`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from bendmap.errors import DataError

__all__ = ["APPROACHES", "ValidationSettings", "check_approach", "PAPER_THETA_DEG", "PAPER_TL_G"]

#: Approach protocols accepted by ``--approach``.
APPROACHES: tuple[str, ...] = ("bend", "release", "mixed", "sequence")
#: The paper's validation grid (Section 3.1).
PAPER_THETA_DEG: tuple[float, ...] = (8.0, 12.0, 16.0)
PAPER_TL_G: tuple[float, ...] = (150.0, 400.0, 800.0)


def check_approach(approach: str) -> str:
    """Validate an approach name and return it."""
    if approach not in APPROACHES:
        raise DataError(f"unknown approach {approach!r}; valid: {', '.join(APPROACHES)}")
    return approach


def _grid(name: str, values: Any, lo: float, hi: float, unit: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in values)
    except (TypeError, ValueError):
        raise DataError(f"{name} must be a list of numbers, got {values!r}") from None
    if not vals:
        raise DataError(f"{name} must hold at least one value")
    for v in vals:
        if not (math.isfinite(v) and lo <= v <= hi):
            raise DataError(f"{name}: value {v:g} out of range {lo:g}..{hi:g} {unit}")
    if len(set(vals)) != len(vals):
        raise DataError(f"{name}: values repeat in {vals}")
    return vals


@dataclass(frozen=True)
class ValidationSettings:
    """Options of the protocol; the defaults are the paper's grid.

    Attributes
    ----------
    theta_deg : tuple of float
        Target angles [deg] (0 < theta <= 19.1); default 8, 12, 16.
    tl_g : tuple of float
        T_l values [gf] (> 0); default 150, 400, 800.
    units : tuple of str or None
        Units to validate (None: every unit of the robot).
    repetitions : int
        Trials per point (1..100).
    approach : {"bend", "release", "mixed", "sequence"}
    overshoot_deg : float
        How far past the target the release approach bends first [deg] (0 < x <= 10).
    settle_s : float
        Waiting time before measuring [s] (0..60; the twin is quasi-static and needs none).
    settle_samples : int
        Readings discarded before measuring (0..1000).
    window_samples : int
        Readings averaged into the measured angle (1..10000).
    """

    theta_deg: tuple[float, ...] = PAPER_THETA_DEG
    tl_g: tuple[float, ...] = PAPER_TL_G
    units: tuple[str, ...] | None = None
    repetitions: int = 1
    approach: str = "bend"
    overshoot_deg: float = 3.0
    settle_s: float = 0.0
    settle_samples: int = 5
    window_samples: int = 20

    def __post_init__(self) -> None:
        object.__setattr__(self, "theta_deg", _grid("theta_deg", self.theta_deg, 1e-9, 19.1,
                                                    "deg"))
        object.__setattr__(self, "tl_g", _grid("tl_g", self.tl_g, 1e-9, 20000.0, "gf"))
        check_approach(self.approach)
        for name, lo, hi in (("repetitions", 1, 100), ("settle_samples", 0, 1000),
                             ("window_samples", 1, 10000)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or not lo <= v <= hi:
                raise DataError(f"{name} must be an integer in {lo}..{hi}, got {v!r}")
        for name, flo, fhi in (("overshoot_deg", 0.0, 10.0), ("settle_s", 0.0, 60.0)):
            x = getattr(self, name)
            ok = isinstance(x, (int, float)) and math.isfinite(x)
            if not ok or not (flo < x <= fhi if name == "overshoot_deg" else flo <= x <= fhi):
                raise DataError(f"{name} must be in {flo:g}..{fhi:g}, got {x!r}")
        if self.units is not None:
            object.__setattr__(self, "units", tuple(self.units))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        d = asdict(self)
        d["theta_deg"], d["tl_g"] = list(self.theta_deg), list(self.tl_g)
        d["units"] = None if self.units is None else list(self.units)
        return d
