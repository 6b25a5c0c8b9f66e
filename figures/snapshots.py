"""Snapshots of the robot at evenly spaced instants (the paper's figures 3, 6 and 8).

The base is a square at its attitude, the links are bars, the end effector is a dot and the system CM
(fixed, at the origin) a cross; later snapshots are darker. Every snapshot's artists carry a ``gid``
(``base-<i>``, ``link1-<i>``, ``link2-<i>``, ``ee-<i>``, and ``keep-out-<i>`` for the keep-out disc
about the base's centre of mass when the limits give one) so that tests and SVG consumers can find them.
"""

from __future__ import annotations

import math

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon

from figures.geometry import base_corners, base_side, robot_pose
from figures.render import FigureKind, new_figure
from solver import Limits, Plan, System

__all__ = ["DEFAULT_SNAPSHOTS", "snapshot_shades", "snapshot_times", "snapshots_figure"]

#: Number of snapshots drawn by default.
DEFAULT_SNAPSHOTS = 6

_LIGHTEST = 0.78  # grey level of the first snapshot (0 = black)
_LINK_WIDTH = 7.0  # points


def snapshot_times(duration: float, count: int) -> np.ndarray:
    """``count`` evenly spaced instants from 0 to ``duration`` [s], both ends included."""
    if count < 2:
        raise ValueError("at least two snapshots (start and goal) are drawn")
    return np.linspace(0.0, duration, count)


def snapshot_shades(count: int) -> list[tuple[float, float, float]]:
    """Grey RGB colours from light (first snapshot) to black (last)."""
    levels = np.linspace(_LIGHTEST, 0.0, count)
    return [(float(g), float(g), float(g)) for g in levels]


def snapshots_figure(
    plan: Plan,
    system: System,
    *,
    count: int = DEFAULT_SNAPSHOTS,
    title: str | None = None,
    limits: Limits | None = None,
) -> Figure:
    """The robot at ``count`` evenly spaced instants of ``plan`` (``system`` gives the geometry); a
    multi-step plan is drawn at its step boundaries instead (the robot at rest between its steps).
    ``limits.keep_out_radius``, when given, is drawn as a dashed disc about each snapshot's base CM."""
    per_step = plan.cycles > 0 or len(plan.trajectory.segments) > 3
    times = snapshot_times(plan.duration, count)
    if per_step:
        times = np.array([*plan.trajectory.starts, plan.duration])
        count = times.size
    motion = plan.trajectory.evaluate(times)
    pose = robot_pose(system, motion.theta0, motion.theta1, motion.theta2)
    side = base_side(system)
    shades = snapshot_shades(count)
    radius = limits.keep_out_radius if limits is not None else None

    fig = new_figure(FigureKind.SNAPSHOTS)
    ax = fig.add_subplot()
    # The end effector's path over the whole motion, thin, beneath the snapshots.
    path = plan.samples
    ax.plot(path.x_e, path.y_e, ls=":", lw=1.2, color="tab:blue", zorder=1, label="end-effector path")
    for i in range(count):
        colour = shades[i]
        z = 2 + 3 * i
        corners = base_corners(pose.base[i], float(pose.theta0[i]), side)
        ax.add_patch(
            Polygon(
                corners,
                closed=True,
                facecolor=(*colour, 0.07),
                edgecolor=colour,
                lw=1.6,
                zorder=z,
                gid=f"base-{i}",
            )
        )
        if radius is not None:
            ax.add_patch(
                Circle(
                    (float(pose.base[i][0]), float(pose.base[i][1])),
                    radius,
                    facecolor=(0.84, 0.15, 0.16, 0.025),
                    edgecolor=colour,
                    ls="--",
                    lw=1.0,
                    zorder=z,
                    gid=f"keep-out-{i}",
                )
            )
        # A tick from the base centre along its own x axis shows the attitude at a glance.
        tip = pose.base[i] + 0.5 * side * np.array([math.cos(pose.theta0[i]), math.sin(pose.theta0[i])])
        ax.plot(*np.stack([pose.base[i], tip]).T, color=colour, lw=1.0, zorder=z)
        for name, a, b in (
            ("link1", pose.shoulder[i], pose.elbow[i]),
            ("link2", pose.elbow[i], pose.end_effector[i]),
        ):
            ax.add_line(
                Line2D(
                    [a[0], b[0]],
                    [a[1], b[1]],
                    color=colour,
                    lw=_LINK_WIDTH,
                    solid_capstyle="round",
                    alpha=0.9,
                    zorder=z + 1,
                    gid=f"{name}-{i}",
                )
            )
        ax.plot(*pose.elbow[i], marker="o", ms=4, color="white", mec=colour, zorder=z + 2)
        ax.plot(
            *pose.end_effector[i],
            marker="o",
            ms=7,
            color="tab:orange",
            mec=colour,
            zorder=z + 2,
            gid=f"ee-{i}",
        )
    ax.plot(0.0, 0.0, marker="P", ms=11, color="tab:red", mec="black", zorder=100, label="system CM (origin)")

    reach = max(0.75 * side, radius or 0.0)
    points = np.concatenate(
        [pose.end_effector, pose.elbow, pose.base + reach, pose.base - reach, np.zeros((1, 2))]
    )
    span = float(np.max(np.abs(points))) * 1.08
    ax.set_xlim(-span, span)
    ax.set_ylim(-span, span)
    ax.set_aspect("equal")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.plot([], [], color=shades[0], lw=_LINK_WIDTH, label="t = 0 s (light)")
    ax.plot([], [], color=shades[-1], lw=_LINK_WIDTH, label=f"t = {plan.duration:g} s (dark)")
    ax.plot([], [], ls="none", marker="o", ms=7, color="tab:orange", label="end effector")
    if radius is not None:
        ax.plot([], [], color="0.4", ls="--", lw=1.0, label=f"keep-out disc, {radius:g} m")
    ax.legend(loc="lower left", fontsize=8, framealpha=0.85)
    d = math.degrees
    if title is None:
        title = f"{count} snapshots over {plan.duration:g} s: "
        if per_step:
            title = f"{count - 1} steps, {plan.cycles} cycle(s) over {plan.duration:g} s: "
        title += f"θ0 {d(plan.start.theta0):.1f}° → {d(plan.goal.theta0):.1f}°"
    ax.set_title(title)
    return fig
