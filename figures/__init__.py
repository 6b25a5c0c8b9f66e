"""ffplan's figures: matplotlib (Agg backend) drawings of a solver plan and feasibility report.

- :func:`snapshots_figure`: the robot at evenly spaced instants (the paper's figures 3, 6, 8), with the
  keep-out disc;
- :func:`trajectory_figure`: θ0, θ1, θ2, q1, q2 and their rates (figures 4, 7, 9), with the q1 and q2
  ranges;
- :func:`torques_figure`: τ1, τ2 with the torque limits (figure 5);
- :func:`feasibility_figure`: the (b4, θ0_fin) polygon of single steps and the Δθ0 bounds.

:func:`draw` builds any kind from the same inputs, :func:`render` turns a figure into PNG or SVG bytes,
:func:`draw_bytes` does both under a lock (for use from worker threads).
The solver never imports this package.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from figures.feasibility import SingleStepRegion, feasibility_figure, single_step_region
from figures.geometry import RobotPose, base_corners, base_side, robot_pose
from figures.render import (
    DPI,
    FIGURE_LOCK,
    MEDIA_TYPES,
    FigureKind,
    ImageFormat,
    new_figure,
    pixel_size,
    render,
)
from figures.snapshots import DEFAULT_SNAPSHOTS, snapshots_figure
from figures.torques import torques_figure
from figures.trajectory import trajectory_figure
from solver import FeasibilityReport, Limits, PlanResult, System

__all__ = [
    "DEFAULT_SNAPSHOTS",
    "DPI",
    "FIGURE_LOCK",
    "MEDIA_TYPES",
    "FigureKind",
    "FigureUnavailable",
    "ImageFormat",
    "RobotPose",
    "SingleStepRegion",
    "base_corners",
    "base_side",
    "draw",
    "draw_bytes",
    "feasibility_figure",
    "new_figure",
    "pixel_size",
    "render",
    "robot_pose",
    "save_figures",
    "single_step_region",
    "snapshots_figure",
    "torques_figure",
    "trajectory_figure",
]


class FigureUnavailable(ValueError):
    """The figure cannot be drawn from what was given (e.g. a motion figure of a refused plan)."""


def draw(
    kind: FigureKind,
    *,
    system: System,
    result: PlanResult | None = None,
    report: FeasibilityReport | None = None,
    limits: Limits | None = None,
) -> Figure:
    """The figure of ``kind``: the motion kinds need a successful ``result``; the feasibility map needs
    ``report`` and marks the plan's (b4, θ0_fin) when ``result`` has one."""
    plan = result.plan if result is not None and result.success else None
    if kind is FigureKind.FEASIBILITY:
        if report is None:
            raise FigureUnavailable("the feasibility map needs a feasibility report")
        return feasibility_figure(report, system, plan=plan)
    if plan is None:
        why = f"{result.status.value}: {result.message}" if result is not None else "no plan was given"
        raise FigureUnavailable(f"there is no motion to draw ({why})")
    if kind is FigureKind.SNAPSHOTS:
        return snapshots_figure(plan, system, limits=limits)
    if kind is FigureKind.TRAJECTORY:
        return trajectory_figure(plan, limits=limits)
    return torques_figure(plan, limits=limits)


def draw_bytes(
    kind: FigureKind,
    fmt: ImageFormat,
    *,
    system: System,
    result: PlanResult | None = None,
    report: FeasibilityReport | None = None,
    limits: Limits | None = None,
) -> bytes:
    """:func:`draw` then :func:`render`, holding :data:`FIGURE_LOCK` throughout (safe from any thread)."""
    with FIGURE_LOCK:
        fig = draw(kind, system=system, result=result, report=report, limits=limits)
        return render(fig, fmt)


def save_figures(
    directory: Path,
    *,
    system: System,
    result: PlanResult,
    report: FeasibilityReport | None = None,
    limits: Limits | None = None,
    fmt: ImageFormat = ImageFormat.PNG,
    stem: str = "",
) -> list[Path]:
    """Write every kind that can be drawn to ``directory`` (created if needed) as ``<stem><kind>.<fmt>``;
    returns the paths written, in :class:`FigureKind` order."""
    directory.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    for kind in FigureKind:
        if kind is FigureKind.FEASIBILITY and report is None:
            continue
        if kind is not FigureKind.FEASIBILITY and not result.success:
            continue
        data = draw_bytes(kind, fmt, system=system, result=result, report=report, limits=limits)
        path = directory / f"{stem}{kind.value}.{fmt.value}"
        path.write_bytes(data)
        written.append(path)
    return written
