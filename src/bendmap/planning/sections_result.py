"""Plans of a multi-section robot: one row per insertion step, tensions per section.

Angles are physical joint angles, distal first (every unit of the robot, 0 inside the channel);
tensions travel as tuples of one value per section, distal first (``docs/conventions.md``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from bendmap.fileio import text_table
from bendmap.planning.result import SCORE_FIELDS, Reached

__all__ = ["SectionsPlanStep", "SectionsPlan"]


@dataclass(frozen=True, kw_only=True)
class SectionsPlanStep:
    """One insertion step of a multi-section plan.

    Attributes
    ----------
    step, depth_mm, n_outside, n_active
        Step number (from 1), depth [mm], units outside, sections with a unit outside.
    theta_deg : tuple of float
        Planned angle of every unit, distal first [deg].
    tl_g, ts_g : tuple of float
        Planned tensions of every section, distal first [gf].
    rss_mm, mean_mm, max_mm, mean_pct, max_pct : float
        Scores of the planned configuration.
    bound_rss_mm : float
        The free-joint bound's ``rss_mm`` at this step (NaN when not computed).
    reached : Reached or None
        What the twin reached, once verified.
    """

    step: int
    depth_mm: float
    n_outside: int
    n_active: int
    theta_deg: tuple[float, ...]
    tl_g: tuple[float, ...]
    ts_g: tuple[float, ...]
    rss_mm: float
    mean_mm: float
    max_mm: float
    mean_pct: float
    max_pct: float
    bound_rss_mm: float = math.nan
    reached: Reached | None = None


def _mean(values: list[float]) -> float:
    return sum(values) / len(values) if values else math.nan


@dataclass(frozen=True)
class SectionsPlan:
    """A multi-section plan: its steps, the robot's unit names and how it was made.

    ``plan_seconds`` is the planner's wall time (the bound and verification excluded);
    ``warnings`` are one-line notes on the request (e.g. path bends tighter than the robot can
    follow, :func:`bendmap.planning.sections_checks.kink_warnings`).
    """

    planner: str
    unit_names: tuple[str, ...]
    steps: tuple[SectionsPlanStep, ...]
    plan_seconds: float = math.nan
    info: dict[str, float | str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    @property
    def n_sections(self) -> int:
        return len(self.steps[0].tl_g) if self.steps else 0

    def with_bound(self, bound_rss_mm: list[float]) -> SectionsPlan:
        """This plan with the free-joint bound of every step filled in."""
        steps = tuple(replace(s, bound_rss_mm=float(b))
                      for s, b in zip(self.steps, bound_rss_mm, strict=True))
        return replace(self, steps=steps)

    def summary(self) -> dict[str, float]:
        """Means over the steps with a unit outside: ``mean_rss_mm``, ``max_rss_mm``,
        ``mean_mean_mm``, ``bound_mean_rss_mm``, ``reached_mean_rss_mm`` (NaN when not
        verified), the largest tension change between steps ``max_dt_g`` and ``plan_seconds``."""
        sel = [s for s in self.steps if s.n_outside > 0]
        out = {"mean_rss_mm": _mean([s.rss_mm for s in sel]),
               "max_rss_mm": max((s.rss_mm for s in sel), default=math.nan),
               "mean_mean_mm": _mean([s.mean_mm for s in sel]),
               "bound_mean_rss_mm": _mean([s.bound_rss_mm for s in sel]),
               "reached_mean_rss_mm": math.nan, "reached_max_rss_mm": math.nan}
        if sel and all(s.reached is not None for s in sel):
            rr = [s.reached.rss_mm for s in sel if s.reached is not None]
            out["reached_mean_rss_mm"], out["reached_max_rss_mm"] = _mean(rr), max(rr)
        pairs = zip(sel[:-1], sel[1:], strict=True)
        out["max_dt_g"] = max((abs(x - y) for a, b in pairs
                               for x, y in zip(a.tl_g + a.ts_g, b.tl_g + b.ts_g, strict=True)),
                              default=math.nan)
        out["plan_seconds"] = self.plan_seconds
        return out

    def to_dict(self) -> dict[str, object]:
        """JSON-ready: ``{"planner", "n_sections", "unit_names", "info", "warnings", "steps",
        "summary"}``."""
        steps = []
        for s in self.steps:
            row: dict[str, object] = {
                "step": s.step, "depth_mm": s.depth_mm, "n_outside": s.n_outside,
                "n_active": s.n_active, "theta_deg": dict(zip(self.unit_names, s.theta_deg,
                                                               strict=True)),
                "tl_g": list(s.tl_g), "ts_g": list(s.ts_g),
                **{k: getattr(s, k) for k in SCORE_FIELDS}, "bound_rss_mm": s.bound_rss_mm}
            if s.reached is not None:
                row["reached"] = {"theta_deg": dict(zip(self.unit_names, s.reached.theta_deg,
                                                        strict=True)),
                                  **{k: getattr(s.reached, k) for k in SCORE_FIELDS}}
            steps.append(row)
        return {"planner": self.planner, "n_sections": self.n_sections,
                "unit_names": list(self.unit_names), "info": dict(self.info),
                "warnings": list(self.warnings), "steps": steps,
                "summary": self.summary()}

    def to_csv_text(self) -> str:
        """One row per step: angles per unit, tensions per section, scores, reached scores."""
        sec = [f"s{j + 1}" for j in range(self.n_sections)]
        cols = ["step", "depth_mm", "n_outside", "n_active",
                *(f"theta_{n}_deg" for n in self.unit_names), *(f"tl_{s}_g" for s in sec),
                *(f"ts_{s}_g" for s in sec), *SCORE_FIELDS, "bound_rss_mm",
                *(f"reached_{k}" for k in SCORE_FIELDS)]
        lines = [",".join(cols)]
        for s in self.steps:
            r = s.reached
            vals: list[float | int] = [s.step, s.depth_mm, s.n_outside, s.n_active, *s.theta_deg,
                                       *s.tl_g, *s.ts_g, *(getattr(s, k) for k in SCORE_FIELDS),
                                       s.bound_rss_mm,
                                       *(getattr(r, k) if r else math.nan for k in SCORE_FIELDS)]
            lines.append(",".join(_fmt(v) for v in vals))
        return "\n".join(lines) + "\n"

    def format_table(self) -> str:
        """Aligned text: per step the tensions, planned / reached rss and the bound."""
        head = ["step", "out", "tl_g", "ts_g", "rss_mm", "reached", "bound"]
        rows = [head]
        for s in self.steps:
            if s.n_outside == 0:
                continue
            r = s.reached
            rows.append([str(s.step), str(s.n_outside), "/".join(f"{v:.0f}" for v in s.tl_g),
                         "/".join(f"{v:.0f}" for v in s.ts_g), f"{s.rss_mm:.2f}",
                         f"{r.rss_mm:.2f}" if r else "-", f"{s.bound_rss_mm:.2f}"])
        text = text_table(head, rows[1:])
        sm = self.summary()
        text.append(f"mean rss: planned {sm['mean_rss_mm']:.2f} mm, reached "
                    f"{sm['reached_mean_rss_mm']:.2f} mm, free-joint bound "
                    f"{sm['bound_mean_rss_mm']:.2f} mm; planned in {sm['plan_seconds']:.2f} s")
        text.extend(f"warning: {w}" for w in self.warnings)
        return "\n".join(text)


def _fmt(v: float | int) -> str:
    if isinstance(v, float):
        return "" if not math.isfinite(v) else repr(round(v, 6))
    return str(v)
