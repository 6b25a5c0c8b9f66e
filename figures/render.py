"""The figure kinds, their sizes, and rendering a figure to PNG or SVG bytes with the Agg backend.

Figures are built with the object-oriented API (``matplotlib.figure.Figure``) on an explicit Agg canvas,
never with pyplot: no global figure state is kept, nothing opens a window, and importing this package
leaves the process's default backend (a notebook's, say) alone.
"""

from __future__ import annotations

import io
import threading
from enum import Enum

import matplotlib
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = [
    "DPI",
    "FIGURE_LOCK",
    "MEDIA_TYPES",
    "FigureKind",
    "ImageFormat",
    "new_figure",
    "pixel_size",
    "render",
]

#: Dots per inch of every PNG (SVG sizes are the same in points × 4/3).
DPI = 100


class FigureKind(Enum):
    """The figures ffplan draws (the paper's figures 3–9, and the feasibility map)."""

    SNAPSHOTS = "snapshots"
    TRAJECTORY = "trajectory"
    TORQUES = "torques"
    FEASIBILITY = "feasibility"


class ImageFormat(Enum):
    """Image formats a figure renders to."""

    PNG = "png"
    SVG = "svg"


#: The media type of each format.
MEDIA_TYPES: dict[ImageFormat, str] = {ImageFormat.PNG: "image/png", ImageFormat.SVG: "image/svg+xml"}

#: Size of each kind [inches]; the PNG is this times :data:`DPI` pixels.
_SIZES: dict[FigureKind, tuple[float, float]] = {
    FigureKind.SNAPSHOTS: (6.4, 6.0),
    FigureKind.TRAJECTORY: (8.0, 6.4),
    FigureKind.TORQUES: (8.0, 4.4),
    FigureKind.FEASIBILITY: (7.2, 5.6),
}

#: Held while a figure is built or rendered: matplotlib's font and text caches are shared between
#: threads, and one figure at a time keeps them consistent (re-entrant, so drawing may render).
FIGURE_LOCK = threading.RLock()


def pixel_size(kind: FigureKind) -> tuple[int, int]:
    """(width, height) [px] of the PNG of ``kind``."""
    w, h = _SIZES[kind]
    return round(w * DPI), round(h * DPI)


def new_figure(kind: FigureKind) -> Figure:
    """An empty figure of the size of ``kind``, attached to an Agg canvas."""
    fig = Figure(figsize=_SIZES[kind], dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def render(fig: Figure, fmt: ImageFormat) -> bytes:
    """The figure as PNG or SVG bytes, at exactly its own size (no tight cropping), free of timestamps."""
    buf = io.BytesIO()
    metadata: dict[str, str | None] = {"Software": None} if fmt is ImageFormat.PNG else {"Date": None}
    with FIGURE_LOCK, matplotlib.rc_context({"svg.hashsalt": "ffplan", "svg.fonttype": "path"}):
        fig.savefig(buf, format=fmt.value, dpi=DPI, metadata=metadata)
    return buf.getvalue()
