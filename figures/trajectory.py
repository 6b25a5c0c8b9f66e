"""Configuration variables and their rates over time (the paper's figures 4, 7 and 9)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from figures.render import FigureKind, new_figure
from solver import Plan

__all__ = ["mark_segments", "trajectory_figure"]

# (attribute, label, colour, line style) for each angle; the rates use the same look.
_SERIES = (
    ("theta0", "θ0 (base)", "tab:red", "-"),
    ("theta1", "θ1", "tab:blue", "-"),
    ("theta2", "θ2", "tab:green", "-"),
    ("q1", "q1", "tab:purple", "--"),
    ("q2", "q2", "tab:orange", "--"),
)


def mark_segments(ax: Axes, plan: Plan) -> None:
    """Dotted vertical lines where the steps of a multi-step plan meet."""
    for t in plan.trajectory.starts[1:]:
        ax.axvline(t, color="0.5", ls=":", lw=1.0)


def trajectory_figure(plan: Plan, *, title: str | None = None) -> Figure:
    """θ0, θ1, θ2, q1, q2 [deg] (top) and their rates [deg/s] (bottom) against time."""
    m = plan.samples
    fig = new_figure(FigureKind.TRAJECTORY)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for attr, label, colour, ls in _SERIES:
        top.plot(m.t, np.degrees(getattr(m, attr)), color=colour, ls=ls, lw=1.6, label=label)
        rate = getattr(m, "d_" + attr)
        bottom.plot(
            m.t, np.degrees(rate), color=colour, ls=ls, lw=1.6, label="d" + label.split(" ")[0] + "/dt"
        )
    for ax in (top, bottom):
        mark_segments(ax, plan)
        ax.grid(True, lw=0.4, alpha=0.5)
        ax.legend(loc="center left", bbox_to_anchor=(1.0, 0.5), fontsize=8)
    top.set_ylabel("angle [deg]")
    bottom.set_ylabel("rate [deg/s]")
    bottom.set_xlabel("t [s]")
    bottom.set_xlim(0.0, plan.duration)
    top.set_title(
        title if title is not None else f"Configuration variables ({plan.method.value.replace('_', ' ')})"
    )
    return fig
