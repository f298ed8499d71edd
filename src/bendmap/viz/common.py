"""What every figure shares: the T_l and unit colours, axis labels, new axes, panel letters, and
rendering to PNG / SVG / PDF bytes or files (:func:`figure_bytes`, :func:`save_figure`).

Figures are created with :class:`matplotlib.figure.Figure` directly (no pyplot state), so any
backend, including Agg, works.
"""

from __future__ import annotations

import io
import os
from collections.abc import Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from bendmap.errors import DataError
from bendmap.fileio import atomic_write_bytes, atomic_write_text
from bendmap.viz.palette import UNIT_COLOURS

__all__ = [
    "FIGURE_FORMATS",
    "figure_format_of",
    "TL_CMAP",
    "TL_RANGE_G",
    "TL_COLOURS",
    "UNIT_COLOURS",
    "UNIT_MARKERS",
    "THETA_LABEL",
    "TS_LABEL",
    "colour_for_tl",
    "tl_label",
    "new_axes",
    "new_axes_row",
    "letter_panels",
    "figure_bytes",
    "save_figure",
]

#: File types :func:`figure_bytes` and :func:`save_figure` write.
FIGURE_FORMATS = ("png", "svg", "pdf")
#: The colormap of T_l levels: perceptually ordered and colour-blind safe.
TL_CMAP = "viridis"
#: T_l [gf] mapped to the ends of the used part of :data:`TL_CMAP` (the paper's 100..1000 g).
TL_RANGE_G = (100.0, 1000.0)
_CMAP_SPAN = (0.0, 0.88)  # the yellowest end of viridis is hard to see on white


def colour_for_tl(tl_g: float) -> tuple[float, float, float, float]:
    """The colour of a T_l level [gf]: :data:`TL_CMAP` sampled by T_l, so the order of the
    colours is the order of the tensions (levels outside :data:`TL_RANGE_G` get the end
    colours)."""
    lo, hi = TL_RANGE_G
    u = float(np.clip((float(tl_g) - lo) / (hi - lo), 0.0, 1.0))
    r, g, b, a = colormaps[TL_CMAP](_CMAP_SPAN[0] + u * (_CMAP_SPAN[1] - _CMAP_SPAN[0]))
    return (float(r), float(g), float(b), float(a))


#: Colour of each of the paper's calibrated T_l levels [gf] (from :func:`colour_for_tl`).
TL_COLOURS: dict[float, tuple[float, float, float, float]] = {
    tl: colour_for_tl(tl) for tl in (100.0, 200.0, 300.0, 500.0, 700.0, 900.0, 1000.0)}
#: Marker of each unit in the loop figures, so units differ in shape as well as colour.
UNIT_MARKERS: dict[str, str] = {"unit": "o", "distal": "o", "middle": "s", "proximal": "^"}
THETA_LABEL = "bending angle θ [deg]"
TS_LABEL = "pulled tendon tension $T_s$ [gf]"


def tl_label(tl_g: float) -> str:
    """Legend text of a T_l level, in the axes' unit: ``$T_l$ = 500 gf``."""
    return f"$T_l$ = {float(tl_g):g} gf"


def new_axes(ax: Axes | None = None, *, size: tuple[float, float] = (6.4, 4.8)) -> Axes:
    """``ax`` itself, or the axes of a new figure (no pyplot state)."""
    if ax is not None:
        return ax
    fig = Figure(figsize=size, layout="constrained")
    return fig.add_subplot()


def new_axes_row(n: int, axes: Sequence[Axes] | np.ndarray | None = None, *,
                 panel_size: tuple[float, float] = (5.0, 4.2), sharey: bool = False) -> np.ndarray:
    """``axes`` checked to hold ``n`` panels, or a new figure with a row of ``n`` panels."""
    if axes is not None:
        out = np.asarray(axes, dtype=object).ravel()
        if len(out) < n:
            raise DataError(f"need {n} axes for this figure, got {len(out)}")
        return out[:n]
    fig = Figure(figsize=(panel_size[0] * n, panel_size[1]), layout="constrained")
    return np.asarray(fig.subplots(1, n, squeeze=False, sharey=sharey), dtype=object).ravel()


def letter_panels(axes: Sequence[Axes] | np.ndarray) -> np.ndarray:
    """Prefix each panel's title with its letter, ``(a) ``, ``(b) ``, ... (left to right).
    Returns the axes."""
    out = np.asarray(axes, dtype=object).ravel()
    if len(out) > 1:
        for i, a in enumerate(out):
            a.set_title(f"({chr(ord('a') + i)}) {a.get_title()}")
    return out


def figure_format_of(path: str | os.PathLike[str]) -> str:
    """The figure format of a file name from its suffix (``png``, ``svg`` or ``pdf``); any
    other suffix raises a one-line :class:`~bendmap.errors.DataError` naming the file."""
    name = os.fspath(path)
    suffix = name.rsplit(".", 1)[-1].lower() if "." in name else ""
    if suffix not in FIGURE_FORMATS:
        raise DataError(f"{name}: unknown figure file type {suffix!r}; "
                        f"valid: {', '.join('.' + f for f in FIGURE_FORMATS)}")
    return suffix


def figure_bytes(fig: Figure, fmt: str = "png", *, dpi: int = 110) -> bytes:
    """The rendered figure as PNG, SVG or PDF bytes (:data:`FIGURE_FORMATS`)."""
    if fmt not in FIGURE_FORMATS:
        raise DataError(f"unknown figure format {fmt!r}; valid: {', '.join(FIGURE_FORMATS)}")
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi)
    return buf.getvalue()


def save_figure(fig: Figure, path: str | os.PathLike[str], *, dpi: int = 110) -> None:
    """Write a figure to ``path`` (``.png``, ``.svg`` or ``.pdf``, from the suffix),
    atomically."""
    suffix = figure_format_of(path)
    data = figure_bytes(fig, suffix, dpi=dpi)
    if suffix == "svg":
        atomic_write_text(path, data.decode("utf-8"))
    else:
        atomic_write_bytes(path, data)
