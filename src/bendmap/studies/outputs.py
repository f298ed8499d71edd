"""What a finished study leaves in its folder besides the rows: the JSON summary and figures."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from bendmap.fileio import atomic_write_json
from bendmap.studies.montecarlo import RobotRow

__all__ = ["json_ready", "write_summary", "write_histograms", "write_responses"]


def json_ready(obj: Any) -> Any:
    """``obj`` with NaN and inf as None and tuples as lists (strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_ready(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_summary(folder: Path, doc: dict[str, Any]) -> Path:
    """``summary.json`` (NaN as null)."""
    path = folder / "summary.json"
    atomic_write_json(path, json_ready(doc), indent=2)
    return path


def _save(ax: Any, path: Path) -> Path:
    import matplotlib.pyplot as plt

    from bendmap.viz.sweeps import save_figure

    save_figure(ax.figure, path)
    plt.close(ax.figure)
    return path


def write_histograms(folder: Path, rows: Sequence[RobotRow], columns: Sequence[str]
                     ) -> list[Path]:
    """One histogram per column with a finite value (``hist_<column>.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    from bendmap.viz.studies import plot_histogram

    out = []
    for c in columns:
        vals = [r.values.get(c, float("nan")) for r in rows]
        if any(v == v for v in vals):
            out.append(_save(plot_histogram(vals, label=c), folder / f"hist_{c}.png"))
    return out


def write_responses(folder: Path, rows: Sequence[RobotRow], params: Sequence[str],
                    metrics: Sequence[str]) -> list[Path]:
    """A grid of figures per metric: its response to each parameter (``response_<metric>.png``)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from bendmap.viz.studies import plot_response

    out = []
    for m in metrics:
        fig, axes = plt.subplots(1, len(params), figsize=(3.2 * len(params), 3.0), squeeze=False)
        for ax, p in zip(axes[0], params, strict=True):
            plot_response([r.values.get(p, float("nan")) for r in rows],
                          [r.values.get(m, float("nan")) for r in rows],
                          x_label=p, y_label=m, ax=ax)
        fig.tight_layout()
        out.append(_save(axes[0][0], folder / f"response_{m}.png"))
    return out
