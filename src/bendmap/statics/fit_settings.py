"""The settings of the curve fits (:class:`FitSettings`): candidate orders, the criterion, the
two-piece test, the monotone solver; validated on construction and written to map files.

The fits they drive are made by :func:`bendmap.statics.fitting.fit_curve` (the method is in that
module's docstring and ``docs/statics.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from bendmap.errors import DataError
from bendmap.statics import lsq

__all__ = ["FitSettings", "CRITERIA", "REFINEMENTS", "LEGACY_MONOTONE_SOLVER"]

CRITERIA = ("aicc", "bic", "cv")
REFINEMENTS = ("brent", "parabola")
#: The monotone solver of a map whose ``fit_settings`` do not name one (written before
#: ``nnls`` became the default).
LEGACY_MONOTONE_SOLVER = "slsqp"


@dataclass(frozen=True)
class FitSettings:
    """How curves are fitted (the method: :mod:`bendmap.statics.fitting`).

    Attributes
    ----------
    orders : tuple of int
        Candidate polynomial orders (each 1..7; the paper uses 3..5).
    criterion : str
        ``aicc`` (default), ``bic`` or ``cv`` (k-fold cross-validated squared error).
    cv_folds : int
        Folds for ``cv`` (interleaved, deterministic).
    piecewise : bool
        Whether to test a two-piece fit at all.
    piecewise_alpha : float
        Significance level of the F-test for the second piece.
    piecewise_min_gain : float
        Smallest relative drop of the residual RMS that a second piece must bring.
    n_breakpoints : int
        Candidate breakpoints scanned before the breakpoint is refined.
    refine_breakpoint : str
        How the best candidate breakpoint of the grid is refined: ``brent`` (default), a
        bounded Brent search between its neighbours (``xatol`` 0.005 deg); ``parabola``, one
        step to the vertex of the parabola through the three grid residuals, kept if its
        residual is lower (the studies' fast fit, ``bendmap.studies.fit``). Written by
        :meth:`to_dict` only when not ``brent``, so maps of the default fit are byte for byte
        what they were before the field existed.
    two_piece_screen : float
        0 (default): every two-piece fit is refined and tested. ``s`` in (0, 1): the two-piece
        fit is dropped before its refinement when the breakpoint grid's best residual
        (largest orders) cannot give a gain of ``s * piecewise_min_gain`` over the best single
        polynomial (the studies' fast fit; ``f_test_p`` is then None). Written by
        :meth:`to_dict` only when not 0.
    monotone_solver : str
        How a curve with no monotone unconstrained polynomial is refitted under the slope
        constraint (:func:`bendmap.statics.lsq.monotone_lstsq`): ``nnls`` (default), the exact
        optimum, or ``slsqp``, SLSQP from the unconstrained fit, which can stop short of it
        (the default until maps wrote this field: a map file without it was fitted with
        ``slsqp`` and is read so, :data:`LEGACY_MONOTONE_SOLVER`). Always written by
        :meth:`to_dict`.
    min_piece_fraction : float
        Smallest share of the samples on each side of a breakpoint.
    stop_tol_deg : float
        A sample within this of the maximum angle has reached the stop [deg]; the fit uses the
        samples from the onset up to the first one that reaches the stop.
    """

    orders: tuple[int, ...] = (3, 4, 5)
    criterion: str = "aicc"
    cv_folds: int = 5
    piecewise: bool = True
    piecewise_alpha: float = 1e-3
    piecewise_min_gain: float = 0.1
    n_breakpoints: int = 16
    refine_breakpoint: str = "brent"
    two_piece_screen: float = 0.0
    monotone_solver: str = "nnls"
    min_piece_fraction: float = 0.15
    stop_tol_deg: float = 0.25

    def __post_init__(self) -> None:
        orders = tuple(self.orders)
        if not orders or any(int(p) != p or not 1 <= p <= 7 for p in orders):
            raise DataError(f"orders must be integers in 1..7, got {self.orders!r}")
        object.__setattr__(self, "orders", tuple(sorted({int(p) for p in orders})))
        if self.criterion not in CRITERIA:
            raise DataError(f"unknown criterion {self.criterion!r}; valid: {', '.join(CRITERIA)}")
        if int(self.cv_folds) != self.cv_folds or self.cv_folds < 2:
            raise DataError(f"cv_folds must be an integer >= 2, got {self.cv_folds!r}")
        if not 0 < self.piecewise_alpha < 1:
            raise DataError(f"piecewise_alpha must be in (0, 1), got {self.piecewise_alpha!r}")
        if not 0 <= self.piecewise_min_gain < 1:
            raise DataError(f"piecewise_min_gain must be in [0, 1), got {self.piecewise_min_gain!r}")
        if int(self.n_breakpoints) != self.n_breakpoints or self.n_breakpoints < 3:
            raise DataError(f"n_breakpoints must be an integer >= 3, got {self.n_breakpoints!r}")
        if self.refine_breakpoint not in REFINEMENTS:
            raise DataError(f"unknown refine_breakpoint {self.refine_breakpoint!r}; "
                            f"valid: {', '.join(REFINEMENTS)}")
        if not 0 <= self.two_piece_screen < 1:
            raise DataError(f"two_piece_screen must be in [0, 1), got {self.two_piece_screen!r}")
        if self.monotone_solver not in lsq.MONOTONE_SOLVERS:
            raise DataError(f"unknown monotone_solver {self.monotone_solver!r}; "
                            f"valid: {', '.join(lsq.MONOTONE_SOLVERS)}")
        if not 0 < self.min_piece_fraction < 0.5:
            raise DataError(f"min_piece_fraction must be in (0, 0.5), got {self.min_piece_fraction!r}")
        if not (math.isfinite(self.stop_tol_deg) and self.stop_tol_deg >= 0):
            raise DataError(f"stop_tol_deg must be >= 0, got {self.stop_tol_deg!r}")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready values."""
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["orders"] = list(self.orders)
        if self.refine_breakpoint == "brent":
            del d["refine_breakpoint"]
        if d["two_piece_screen"] == 0.0:
            del d["two_piece_screen"]
        return d
