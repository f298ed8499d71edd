"""What a validation run gives: one :class:`ValidationRow` per trial, the
:class:`ValidationResult` of a run and the error summaries (:func:`summary_from_rows`; overall,
per unit, per approach). The protocol that produces them is :mod:`bendmap.validation.protocol`;
their files and tables are in :mod:`bendmap.validation.io`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from bendmap.naming import unit_names
from bendmap.validation.settings import ValidationSettings

__all__ = ["ValidationRow", "ValidationResult", "summary_from_rows"]


@dataclass(frozen=True, kw_only=True)
class ValidationRow:
    """One validation trial (``status`` is ``"ok"`` or why the point was not commanded).

    ``commands``: T_s set-points the method sent for the target (1 for an open-loop method;
    the closed loop's count, ``bendmap.control``).
    """

    n_units: int
    unit: str
    approach: str
    repetition: int
    theta_target_deg: float
    tl_g: float
    ts_g: float
    branch: str
    theta_start_deg: float
    theta_measured_deg: float
    abs_error_deg: float
    pct_error: float
    status: str = "ok"
    commands: int = 1


def _stats(x: np.ndarray) -> tuple[float, float]:
    if x.size == 0:
        return float("nan"), float("nan")
    return float(np.mean(x)), float(np.std(x, ddof=1)) if x.size > 1 else 0.0


def summary_from_rows(rows: tuple[ValidationRow, ...] | list[ValidationRow]
                      ) -> dict[str, Any]:
    """Averages and sample standard deviations (ddof = 1) of the errors.

    Returns ``{"mean_abs_error_deg", "std_abs_error_deg", "mean_pct_error", "std_pct_error",
    "max_abs_error_deg", "n_points", "n_not_commanded", "mean_commands", "max_commands"}``
    over every row.
    """
    ok = [r for r in rows if r.status == "ok"]
    abs_e = np.asarray([r.abs_error_deg for r in ok], dtype=float)
    pct = np.asarray([r.pct_error for r in ok], dtype=float)
    m_abs, s_abs = _stats(abs_e)
    m_pct, s_pct = _stats(pct)
    return {"mean_abs_error_deg": m_abs, "std_abs_error_deg": s_abs, "mean_pct_error": m_pct,
            "std_pct_error": s_pct,
            "max_abs_error_deg": float(abs_e.max()) if abs_e.size else float("nan"),
            "n_points": len(ok), "n_not_commanded": len(rows) - len(ok),
            "mean_commands": float(np.mean([r.commands for r in ok])) if ok else float("nan"),
            "max_commands": max((r.commands for r in ok), default=0)}


@dataclass(frozen=True)
class ValidationResult:
    """Rows of one validation run and what produced them."""

    n_units: int
    method: str
    robot: str
    settings: ValidationSettings
    rows: tuple[ValidationRow, ...]
    meta: Mapping[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        return (f"ValidationResult(n_units={self.n_units}, method={self.method!r}, "
                f"robot={self.robot!r}, approach={self.settings.approach!r}, "
                f"rows={len(self.rows)})")

    def summary(self) -> dict[str, Any]:
        """Overall summary (:func:`summary_from_rows`)."""
        return summary_from_rows(self.rows)

    def unit_summaries(self) -> dict[str, dict[str, Any]]:
        """Summary per unit, distal first."""
        return {u: summary_from_rows([r for r in self.rows if r.unit == u])
                for u in unit_names(self.n_units) if any(r.unit == u for r in self.rows)}

    def approach_summaries(self) -> dict[str, dict[str, Any]]:
        """Summary per approach present."""
        return {a: summary_from_rows([r for r in self.rows if r.approach == a])
                for a in ("bend", "release", "sequence")
                if any(r.approach == a for r in self.rows)}
