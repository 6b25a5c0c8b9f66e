"""Configuration variables and their rates over time (the paper's figures 4, 7 and 9)."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from figures.render import FigureKind, new_figure
from solver import Limits, Plan

__all__ = ["draw_ranges", "mark_segments", "trajectory_figure"]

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


def draw_ranges(ax: Axes, limits: Limits) -> None:
    """The q1 and q2 ranges of ``limits`` as shaded bands (gids ``q1-range``, ``q2-range``), in the
    colours of q1 and q2. The axis grows to show a range's ends when they are near the data (within half
    its span), so that a wide range does not flatten the curves."""
    lo_data, hi_data = ax.get_ylim()
    span = hi_data - lo_data
    lo_view, hi_view = lo_data, hi_data
    for name, rng, colour in (("q1", limits.q1, _SERIES[3][2]), ("q2", limits.q2, _SERIES[4][2])):
        if rng is None:
            continue
        lo, hi = float(np.degrees(rng[0])), float(np.degrees(rng[1]))
        ax.axhspan(
            lo, hi, color=colour, alpha=0.1, lw=0, zorder=0, label=f"{name} range", gid=f"{name}-range"
        )
        lo_view = min(lo_view, max(lo, lo_data - 0.5 * span))
        hi_view = max(hi_view, min(hi, hi_data + 0.5 * span))
    ax.set_ylim(lo_view, hi_view)


def trajectory_figure(plan: Plan, *, limits: Limits | None = None, title: str | None = None) -> Figure:
    """θ0, θ1, θ2, q1, q2 [deg] (top) and their rates [deg/s] (bottom) against time; the q1 and q2
    ranges of ``limits``, when given, as bands behind the angles."""
    m = plan.samples
    fig = new_figure(FigureKind.TRAJECTORY)
    top, bottom = fig.subplots(2, 1, sharex=True)
    for attr, label, colour, ls in _SERIES:
        top.plot(m.t, np.degrees(getattr(m, attr)), color=colour, ls=ls, lw=1.6, label=label)
        rate = getattr(m, "d_" + attr)
        bottom.plot(
            m.t, np.degrees(rate), color=colour, ls=ls, lw=1.6, label="d" + label.split(" ")[0] + "/dt"
        )
    if limits is not None and (limits.q1 is not None or limits.q2 is not None):
        draw_ranges(top, limits)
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
