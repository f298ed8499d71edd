"""A fitted curve T_s(theta) of one T_l level and its evaluation.

:class:`CurveFit` holds one or two polynomial :class:`Piece` s (power basis in a scaled variable
``u`` in [-1, 1], continuous at the breakpoint) with the fit's statistics;
:func:`ts_from_curve` and :func:`dts_dtheta_from_curve` evaluate T_s [gf] and its slope
[gf/deg]. The fits are made by :mod:`bendmap.statics.fitting`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

Floats = NDArray[np.float64]

__all__ = ["Piece", "CurveFit", "ts_from_curve", "dts_dtheta_from_curve", "dcoef_from_coef"]


@dataclass(frozen=True)
class Piece:
    """One polynomial piece: ``T_s = sum_k coef[k] * u**k``, ``u`` = theta mapped to [-1, 1].

    Attributes
    ----------
    theta_lo_deg, theta_hi_deg : float
        The piece's domain [deg]; ``u = (2 theta - lo - hi) / (hi - lo)``.
    coef : tuple of float
        Power-basis coefficients in ``u``, lowest first [gf].
    """

    theta_lo_deg: float
    theta_hi_deg: float
    coef: tuple[float, ...]

    @property
    def order(self) -> int:
        """Polynomial order of the piece."""
        return len(self.coef) - 1

    def u_from_theta(self, theta_deg: ArrayLike) -> Floats:
        """The scaled variable ``u`` of angles [deg] (shape of ``theta_deg``)."""
        return (2.0 * np.asarray(theta_deg, dtype=float) - self.theta_lo_deg - self.theta_hi_deg) / (
            self.theta_hi_deg - self.theta_lo_deg)


@dataclass(frozen=True)
class CurveFit:
    """A fitted curve T_s(theta) of one (n_units, unit, direction, T_l level).

    Attributes
    ----------
    theta_min_deg, theta_max_deg : float
        The range the curve is valid on [deg] (onset angle .. maximum reached).
    pieces : tuple of Piece
        One or two pieces; with two, they meet (continuously) at ``breakpoint_deg``.
    breakpoint_deg : float or None
        Where the second piece starts [deg].
    r2 : float
        Coefficient of determination on the fitted samples.
    rmse_g : float
        Residual RMS [gf].
    n_samples : int
        Samples fitted.
    monotone : bool
        T_s rises strictly with theta on the whole range.
    min_slope_g_per_deg : float
        Smallest dT_s/dtheta on the range [gf/deg].
    f_test_p : float or None
        p-value of the two-piece F-test (None when not tested).
    """

    theta_min_deg: float
    theta_max_deg: float
    pieces: tuple[Piece, ...]
    breakpoint_deg: float | None
    r2: float
    rmse_g: float
    n_samples: int
    monotone: bool
    min_slope_g_per_deg: float
    f_test_p: float | None = None
    n_units: int = 0
    unit: str = ""
    direction: str = "bend"
    tl_g: float = float("nan")
    criterion: str = field(default="aicc")

    @property
    def orders(self) -> tuple[int, ...]:
        """Polynomial order of each piece."""
        return tuple(p.order for p in self.pieces)


def _horner(coef: Sequence[float], u: Floats) -> Floats:
    r = np.zeros_like(u) + coef[-1]
    for c in coef[-2::-1]:
        r = r * u + c
    return r


def ts_from_curve(fit: CurveFit, theta_deg: ArrayLike) -> Floats:
    """Evaluate a fitted curve T_s(theta) [gf] (no range check; shape of ``theta_deg``)."""
    th = np.asarray(theta_deg, dtype=float)
    pieces = fit.pieces
    out = _horner(pieces[0].coef, pieces[0].u_from_theta(th))
    if len(pieces) == 2:
        right = th > fit.breakpoint_deg
        out = np.where(right, _horner(pieces[1].coef, pieces[1].u_from_theta(th)), out)
    return out


def dcoef_from_coef(coef: Sequence[float]) -> tuple[float, ...]:
    """Power-basis coefficients of d/du of a piece (``(0.0,)`` for a constant)."""
    return tuple(k * c for k, c in enumerate(coef))[1:] or (0.0,)


def dts_dtheta_from_curve(fit: CurveFit, theta_deg: ArrayLike) -> Floats:
    """dT_s/dtheta of a fitted curve [gf/deg] (shape of ``theta_deg``)."""
    th = np.asarray(theta_deg, dtype=float)
    d = [_horner(dcoef_from_coef(pc.coef), pc.u_from_theta(th)) * 2.0 / (pc.theta_hi_deg - pc.theta_lo_deg)
         for pc in fit.pieces]
    return d[0] if len(d) == 1 else np.where(th > fit.breakpoint_deg, d[1], d[0])
