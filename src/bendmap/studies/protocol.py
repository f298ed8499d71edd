"""How much each virtual robot of a study goes through: :class:`StudyProtocol`.

The default is the paper's: sweeps at the seven T_l levels of Section 2 at 1 g steps (sampled
every 3 g, not the reference dataset's 6 g: at 6 g one as-built robot in eight leaves fewer
than 7 samples on a releasing branch at 1000 g, too few for its 5th-order fit), the
validation grid of Section 3.1 (8, 12, 16 deg x 150, 400, 800 g) with both methods and the
``bend`` and ``mixed`` approaches, and Algorithm 1 on the R = 40 mm arc verified on the robot.
:data:`REDUCED_PROTOCOL` is a smaller one for tests and quick looks.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from bendmap.errors import DataError
from bendmap.hysteresis.methods import check_method
from bendmap.planning.registry import get_planner
from bendmap.twin.generate import PAPER_TL_LEVELS_G
from bendmap.validation.settings import (
    PAPER_THETA_DEG,
    PAPER_TL_G,
    ValidationSettings,
    check_approach,
)

__all__ = ["StudyProtocol", "PAPER_PROTOCOL", "REDUCED_PROTOCOL"]


@dataclass(frozen=True)
class StudyProtocol:
    """What each robot of a study runs.

    Attributes
    ----------
    tl_levels_g : tuple of float
        T_l levels of the calibration sweeps [gf].
    sweep_step_g, record_every_g : float
        Simulation step and sample spacing of the sweeps [gf]
        (:func:`bendmap.twin.generate.sweeps_from_twin`).
    theta_deg, tl_g : tuple of float
        Validation grid [deg] x [gf].
    approaches : tuple of str
        Validation approaches (``bend``, ``mixed``, ...).
    methods : tuple of str
        Validated methods (``paper``, ``bendmap``).
    planner : str
        Planner of the R = 40 mm arc (verified on the robot, "as reached").
    """

    tl_levels_g: tuple[float, ...] = PAPER_TL_LEVELS_G
    sweep_step_g: float = 1.0
    record_every_g: float = 3.0
    theta_deg: tuple[float, ...] = PAPER_THETA_DEG
    tl_g: tuple[float, ...] = PAPER_TL_G
    approaches: tuple[str, ...] = ("bend", "mixed")
    methods: tuple[str, ...] = ("paper", "bendmap")
    planner: str = "algorithm1"

    def __post_init__(self) -> None:
        object.__setattr__(self, "tl_levels_g", tuple(float(v) for v in self.tl_levels_g))
        if len(self.tl_levels_g) < 3:
            raise DataError(f"study protocol: need >= 3 T_l levels, got {self.tl_levels_g}")
        if not 0 < self.sweep_step_g <= self.record_every_g <= 50:
            raise DataError("study protocol: need 0 < sweep_step_g <= record_every_g <= 50 g, "
                            f"got {self.sweep_step_g!r}, {self.record_every_g!r}")
        for a in self.approaches:
            check_approach(a)
        for m in self.methods:
            check_method(m)
        get_planner(self.planner)
        self.validation("bend")  # validates the grid

    def validation(self, approach: str) -> ValidationSettings:
        """The validation settings of one approach."""
        return ValidationSettings(theta_deg=self.theta_deg, tl_g=self.tl_g, approach=approach)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready dict."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in self.__dict__.items()}


PAPER_PROTOCOL = StudyProtocol()
REDUCED_PROTOCOL = StudyProtocol(tl_levels_g=(100.0, 300.0, 500.0, 700.0, 1000.0),
                                 sweep_step_g=1.0, record_every_g=3.0, theta_deg=(12.0,),
                                 tl_g=(400.0,), approaches=("bend", "mixed"))
