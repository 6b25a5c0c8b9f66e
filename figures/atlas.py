"""The figure of an atlas: a heat map over the start region of one quantity, with the workspace drawn.

Each cell is one start point of the grid (end-effector position x, y, or link angles θ1, θ2); its
colour is the chosen column aggregated over the cases from that start (every goal and attitude target):
by default the largest reachable θ0_fin range of a feasibility atlas, and the smallest peak torque of a
plan atlas (the best plan). For an end-effector grid the reachable annulus R_min <= r <= R_max is drawn.
Cells without a value (no case, or a case without that value, say no single step) are left blank.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
import numpy.typing as npt
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from figures.render import DPI, FIGURE_LOCK
from solver import System, forward_kinematics

__all__ = ["AGGREGATES", "AtlasFigureError", "atlas_figure", "default_quantity", "start_grid"]

FloatArray = npt.NDArray[np.float64]
Aggregate = Literal["min", "max", "mean"]

#: How the cases of one start point are combined into one cell.
AGGREGATES: tuple[Aggregate, ...] = ("min", "max", "mean")

#: Default aggregation per quantity (others: the mean).
_DEFAULT_AGG: dict[str, Aggregate] = {"theta0_fin_width_deg": "max", "peak_torque_nm": "min"}

_SIZE = (7.2, 6.0)


class AtlasFigureError(ValueError):
    """The atlas cannot be drawn as asked (an unknown or non-numeric column)."""


def default_quantity(columns: list[str]) -> str:
    """The quantity drawn unless another is asked for: the θ0_fin range width, or the peak torque."""
    return "peak_torque_nm" if "peak_torque_nm" in columns else "theta0_fin_width_deg"


def _aggregate(keys: FloatArray, values: FloatArray, how: Aggregate) -> tuple[FloatArray, FloatArray]:
    """Unique rows of ``keys`` (N, 2) and the ``how`` of the finite ``values`` of each (NaN if none)."""
    unique, inverse = np.unique(keys, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    out = np.full(unique.shape[0], math.nan)
    finite = np.isfinite(values)
    groups, idx = inverse[finite], values[finite]
    if how == "mean":
        sums = np.bincount(groups, weights=idx, minlength=unique.shape[0])
        counts = np.bincount(groups, minlength=unique.shape[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            out = np.where(counts > 0, sums / np.maximum(counts, 1), math.nan)
    else:
        fill = math.inf if how == "min" else -math.inf
        acc = np.full(unique.shape[0], fill)
        (np.minimum if how == "min" else np.maximum).at(acc, groups, idx)
        out = np.where(np.isfinite(acc), acc, math.nan)
    return unique, out


def start_grid(frame: Any, system: System) -> tuple[str, str, FloatArray]:
    """The start-point coordinates of an atlas frame: the axis labels and an (N, 2) array.

    Joint-form starts only give (θ1, θ2) [deg]; otherwise the end effector (x, y) [m], computed by
    :func:`solver.forward_kinematics` for the joint-form rows of a mixed list."""
    x = np.asarray(frame["start_x_m"], dtype=float)
    y = np.asarray(frame["start_y_m"], dtype=float)
    joint = ~np.isfinite(x)
    t1 = np.asarray(frame["start_theta1_deg"], dtype=float)
    t2 = np.asarray(frame["start_theta2_deg"], dtype=float)
    if joint.all():
        return "θ1 [deg]", "θ2 [deg]", np.column_stack((t1, t2))
    if joint.any():
        t0 = np.radians(np.asarray(frame["start_theta0_deg"], dtype=float)[joint])
        fx, fy = forward_kinematics(system, t0, np.radians(t1[joint]), np.radians(t2[joint]))
        x, y = x.copy(), y.copy()
        x[joint], y[joint] = fx, fy
    return "x_E [m]", "y_E [m]", np.column_stack((x, y))


def _edges(centres: FloatArray) -> FloatArray:
    if centres.size == 1:
        return np.array([centres[0] - 0.5, centres[0] + 0.5])
    mid = 0.5 * (centres[1:] + centres[:-1])
    return np.concatenate(([2 * centres[0] - mid[0]], mid, [2 * centres[-1] - mid[-1]]))


def atlas_figure(
    frame: Any,
    system: System,
    quantity: str | None = None,
    agg: Aggregate | None = None,
    title: str | None = None,
) -> Figure:
    """The heat map of ``quantity`` (a numeric column of ``frame``, an atlas from :func:`atlas.load`)
    over the start region, each cell the ``agg`` of its cases; the annulus drawn for end-effector grids."""
    columns = list(frame.columns)
    quantity = quantity or default_quantity(columns)
    if quantity not in columns:
        numeric = [c for c in columns if frame[c].dtype.kind in "fiub" and c != "case"]
        raise AtlasFigureError(f"quantity {quantity!r} is not a column; choose one of {', '.join(numeric)}")
    if frame[quantity].dtype.kind not in "fiub":
        raise AtlasFigureError(f"quantity {quantity!r} is not numeric")
    how: Aggregate = agg or _DEFAULT_AGG.get(quantity, "mean")
    xlabel, ylabel, keys = start_grid(frame, system)
    points, values = _aggregate(keys, np.asarray(frame[quantity], dtype=float), how)
    xs, ys = np.unique(points[:, 0]), np.unique(points[:, 1])
    grid = np.full((ys.size, xs.size), math.nan)
    grid[np.searchsorted(ys, points[:, 1]), np.searchsorted(xs, points[:, 0])] = values
    with FIGURE_LOCK:
        fig = Figure(figsize=_SIZE, dpi=DPI, layout="constrained")
        FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(grid), cmap="viridis")
        fig.colorbar(mesh, ax=ax, label=f"{quantity} ({how} over {len(frame) // max(len(points), 1)} cases)")
        if xlabel.startswith("x"):
            k = system.coefficients
            phi = np.linspace(0.0, 2.0 * math.pi, 361)
            for radius, name in ((k.r_max, "R_max"), (k.r_min, "R_min")):
                ax.plot(radius * np.cos(phi), radius * np.sin(phi), color="0.3", lw=1.0, label=name)
                ax.annotate(f"{name} = {radius:.3g} m", (radius / math.sqrt(2), radius / math.sqrt(2)),
                            fontsize=8, color="0.3")  # fmt: skip
            ax.set_aspect("equal")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(title or f"Atlas: {quantity} over the start region")
    return fig
