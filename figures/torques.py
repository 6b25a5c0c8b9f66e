"""Joint torques over time (the paper's figure 5), with the torque limits drawn where given."""

from __future__ import annotations

from matplotlib.figure import Figure

from figures.render import FigureKind, new_figure
from figures.trajectory import mark_segments
from solver import Limits, Plan

__all__ = ["torques_figure"]

_COLOURS = ("tab:blue", "tab:orange")


def torques_figure(plan: Plan, *, limits: Limits | None = None, title: str | None = None) -> Figure:
    """τ1, τ2 [N m] against time; dashed ±limit lines for each joint when ``limits.torque`` is set."""
    m = plan.samples
    fig = new_figure(FigureKind.TORQUES)
    ax = fig.add_subplot()
    for i, tau in enumerate((m.tau1, m.tau2)):
        ax.plot(
            m.t,
            tau,
            color=_COLOURS[i],
            lw=1.8,
            label=f"τ{i + 1} (peak |τ{i + 1}| = {plan.peak_torque[i]:.3g} N m)",
        )
    if limits is not None and limits.torque is not None:
        for i, lim in enumerate(limits.torque):
            for sign in (1.0, -1.0):
                ax.axhline(
                    sign * lim,
                    color=_COLOURS[i],
                    ls="--",
                    lw=1.0,
                    label=f"limit |τ{i + 1}| = {lim:.3g} N m" if sign > 0 else None,
                    gid=f"limit{i + 1}-{'upper' if sign > 0 else 'lower'}",
                )
    ax.axhline(0.0, color="0.3", lw=0.6)
    mark_segments(ax, plan)
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_xlim(0.0, plan.duration)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("torque [N m]")
    ax.legend(loc="best", fontsize=8)
    ax.set_title(title if title is not None else f"Joint torques over {plan.duration:g} s")
    return fig
