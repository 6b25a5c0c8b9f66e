"""The feasibility map: the (b4, θ0_fin) region of single steps, the chosen point and the Δθ0 bounds.

For each w, x(w) = A b4 + B θ0_fin + C is affine (docs/method.md fact 1), so on a w grid the single steps
with |x(w)| <= 1 form a convex polygon. For each θ0_fin on a fine sweep, the feasible b4 form an
interval (the intersection of one slab per grid point); the polygon is drawn from those intervals. The
tight bounds and the paper's bounds on Δθ0 are drawn as horizontal lines at θ0_in + bound.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from matplotlib.figure import Figure

from figures.render import FigureKind, new_figure
from solver import FeasibilityReport, Plan, SingleStepProblem, System

__all__ = ["SingleStepRegion", "feasibility_figure", "single_step_region"]

FloatArray = npt.NDArray[np.float64]

#: Interior w points on which |x| <= 1 is imposed, and θ0_fin values swept.
W_GRID = 401
THETA_GRID = 801


@dataclass(frozen=True)
class SingleStepRegion:
    """The polygon of single steps as b4 intervals over θ0_fin [rad]; rows where ``b4_lo <= b4_hi``.

    ``locked`` is set for the degenerate step (q2 held at 0 or π): the region is then one point.
    """

    theta0_final: FloatArray
    b4_lo: FloatArray
    b4_hi: FloatArray
    locked: tuple[float, float] | None = None

    @property
    def empty(self) -> bool:
        """True when no single step exists."""
        return self.locked is None and self.theta0_final.size == 0


def single_step_region(system: System, report: FeasibilityReport) -> SingleStepRegion:
    """The (b4, θ0_fin) polygon for the report's endpoints, swept over the tight bounds."""
    nothing = np.zeros(0)
    problem = SingleStepProblem(system, report.start, report.goal)
    if not problem.structure().ok:
        return SingleStepRegion(nothing, nothing, nothing)
    if problem.degenerate:
        return SingleStepRegion(nothing, nothing, nothing, locked=(0.0, problem.locked_theta0_final))
    omega = problem.h * np.arange(1, W_GRID + 1) / (W_GRID + 1)
    a, b, c = problem.x_affine(omega)
    theta0_in = report.start.theta0
    tight = report.bounds.tight
    pad = 0.02 * max(tight.width, 1e-3)
    thetas = np.linspace(theta0_in + tight.lo - pad, theta0_in + tight.hi + pad, THETA_GRID)
    rest = b[None, :] * thetas[:, None] + c[None, :]  # (K, J)
    upper = 1.0 - rest
    lower = -1.0 - rest
    tiny = 1e-12 * max(float(np.max(np.abs(a))), 1.0)
    big = np.abs(a) > tiny
    with np.errstate(divide="ignore", invalid="ignore"):
        p = np.where(big, upper / np.where(big, a, 1.0), np.inf)
        q = np.where(big, lower / np.where(big, a, 1.0), -np.inf)
    lo = np.max(np.where(a > 0, q, np.where(big, p, -np.inf)), axis=1)
    hi = np.min(np.where(a > 0, p, np.where(big, q, np.inf)), axis=1)
    # Grid points where x does not depend on b4 constrain θ0_fin alone.
    flat_ok = np.all(np.where(big[None, :], True, (lower <= 0.0) & (upper >= 0.0)), axis=1)
    keep = (lo <= hi) & flat_ok & np.isfinite(lo) & np.isfinite(hi)
    return SingleStepRegion(thetas[keep], lo[keep], hi[keep])


def feasibility_figure(
    report: FeasibilityReport, system: System, *, plan: Plan | None = None, title: str | None = None
) -> Figure:
    """The single-step region, the chosen (b4, θ0_fin) of ``plan``, the goal's θ0 and the bounds."""
    d = math.degrees
    region = single_step_region(system, report)
    fig = new_figure(FigureKind.FEASIBILITY)
    ax = fig.add_subplot()
    theta0_in = report.start.theta0
    if region.locked is not None:
        ax.plot(
            region.locked[0],
            d(region.locked[1]),
            ls="none",
            marker="s",
            ms=9,
            color="tab:blue",
            label="single steps (q2 held: one point)",
            gid="region",
        )
        b4_span = (-1.0, 1.0)
    elif not region.empty:
        ax.fill_betweenx(
            np.degrees(region.theta0_final),
            region.b4_lo,
            region.b4_hi,
            color="tab:blue",
            alpha=0.3,
            lw=0.0,
            label="single steps with |x(w)| ≤ 1",
            gid="region",
        )
        b4_span = (float(np.min(region.b4_lo)), float(np.max(region.b4_hi)))
    else:
        ax.text(0.5, 0.5, "no single step joins these endpoints", transform=ax.transAxes, ha="center")
        b4_span = (-1.0, 1.0)
    width = max(b4_span[1] - b4_span[0], 1e-6)
    x_lo, x_hi = b4_span[0] - 0.08 * width, b4_span[1] + 0.08 * width
    if plan is not None and plan.b4 is not None:
        x_lo, x_hi = min(x_lo, plan.b4 - 0.05 * width), max(x_hi, plan.b4 + 0.05 * width)

    bounds = report.bounds
    ax.axhspan(
        d(theta0_in + bounds.tight.lo), d(theta0_in + bounds.tight.hi), color="tab:green", alpha=0.08, lw=0.0
    )
    for value, style, label in (
        (bounds.tight.lo, "-", f"tight bounds: Δθ0 ∈ [{d(bounds.tight.lo):.1f}°, {d(bounds.tight.hi):.1f}°]"),
        (bounds.tight.hi, "-", None),
        (
            bounds.paper.lo,
            "--",
            f"paper bounds: Δθ0 ∈ [{d(bounds.paper.lo):.1f}°, {d(bounds.paper.hi):.1f}°]",
        ),
        (bounds.paper.hi, "--", None),
    ):
        colour = "tab:green" if style == "-" else "tab:gray"
        ax.axhline(d(theta0_in + value), color=colour, ls=style, lw=1.3, label=label)
    if report.window is None:
        ax.axhline(
            d(report.goal.theta0),
            color="tab:purple",
            ls=":",
            lw=1.3,
            label=f"goal θ0 = {d(report.goal.theta0):.1f}°",
        )
    if plan is not None and plan.b4 is not None:
        ax.plot(
            plan.b4,
            d(plan.theta0_final),
            ls="none",
            marker="*",
            ms=15,
            color="tab:red",
            mec="black",
            label=f"chosen: b4 = {plan.b4:.4g}, θ0_fin = {d(plan.theta0_final):.2f}°",
            gid="chosen",
        )
    ax.set_xlim(x_lo, x_hi)
    ys = [theta0_in + v for v in (bounds.tight.lo, bounds.tight.hi, bounds.paper.lo, bounds.paper.hi)]
    y_pad = 0.08 * (max(ys) - min(ys) + 1e-6)
    ax.set_ylim(d(min(ys) - y_pad), d(max(ys) + y_pad))
    ax.set_xlabel("b4 (leading coefficient of u(w))")
    ax.set_ylabel("θ0_fin [deg]")
    ax.grid(True, lw=0.4, alpha=0.5)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    ax.set_title(title if title is not None else f"Feasibility map: {report.verdict.value.replace('_', ' ')}")
    return fig
