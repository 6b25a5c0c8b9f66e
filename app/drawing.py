"""From a plan request to its figures: the request mapped to a solver call, the result drawn.

The same road as ``POST /v1/plan`` (the request model, :mod:`app.convert`'s converters and
:mod:`app.refusals`' problem details), except that the solver's own :class:`~solver.PlanResult` and
:class:`~solver.FeasibilityReport` are kept, because the figures are drawn from them. Used by
``POST /v1/plan/figure`` and by the CLI's ``--figures``.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import solver
from app import convert
from app.pool import check_deadline, past_deadline
from app.refusals import plan_problem
from figures import FigureKind, ImageFormat, draw_bytes, save_figures
from schemas import PlanRequest

__all__ = ["FIGURE_SAMPLES", "Solved", "figure_bytes", "solve", "write_figures"]

#: Most trajectory samples a figure is drawn from: more than a figure's pixels can show, and a bound on
#: the drawing's work whatever ``samples`` the request asks for.
FIGURE_SAMPLES = 2001

#: How long drawing each kind took last [s] (a first guess until then): a drawing cannot be stopped
#: half-way, so one that would end past the request's deadline is not started.
_DRAW_S: dict[FigureKind, float] = dict.fromkeys(FigureKind, 0.2)


def _draw_within_deadline(kind: FigureKind, settings: solver.SolverSettings | None) -> None:
    """Refuse (503) to draw ``kind`` when the time left is shorter than drawing it last took."""
    check_deadline(settings, "drawing")
    deadline = settings.deadline if settings is not None else None
    if deadline is not None and deadline - time.monotonic() < _DRAW_S[kind]:
        raise past_deadline(f"drawing: a {kind.value} figure takes about {_DRAW_S[kind]:.2g} s")


def _draw(kind: FigureKind, fmt: ImageFormat, settings: solver.SolverSettings | None, **inputs: Any) -> bytes:
    """``draw_bytes`` when it can end before the deadline; remembers how long it took."""
    _draw_within_deadline(kind, settings)
    started = time.monotonic()
    data = draw_bytes(kind, fmt, **inputs)
    _DRAW_S[kind] = time.monotonic() - started
    return data


@dataclass(frozen=True)
class Solved:
    """A plan request in the solver's terms, with its result and (on demand) its feasibility report."""

    system: solver.System
    start: solver.Configuration
    goal: solver.Configuration
    window: solver.AttitudeWindow | None
    limits: solver.Limits
    result: solver.PlanResult

    def report(self, settings: solver.SolverSettings | None = None) -> solver.FeasibilityReport:
        """The feasibility report of the request's endpoints with its ranges applied (422 problem for an
        unreachable pose)."""
        try:
            return solver.feasibility(
                self.system, self.start, self.goal, self.window, settings, limits=self.limits
            )
        except solver.InputError as error:
            raise convert.input_problem(error) from None


def solve(request: PlanRequest, settings: solver.SolverSettings | None = None) -> Solved:
    """Plan ``request``; input the solver refuses raises the same 422 problem as ``/v1/plan``.

    A refused plan is returned (``result.success`` False), not raised: the feasibility map of a
    refused request can still be drawn.
    """
    result = convert.solve_plan(request, settings)
    system = convert.to_system(request.system)
    start = convert.to_start(request.start)
    goal, window = convert.to_goal(request.goal)
    limits = convert.to_limits(request.limits)
    return Solved(system, start, goal, window, limits, result)


def figure_bytes(
    request: PlanRequest,
    kind: FigureKind,
    fmt: ImageFormat,
    settings: solver.SolverSettings | None = None,
) -> bytes:
    """The figure ``kind`` of ``request`` as PNG or SVG bytes.

        The motion kinds of a refused plan raise the problem ``/v1/plan`` would answer; the feasibility
        map is drawn for refused plans too (without a chosen point). The plan is sampled at most
        :data:`FIGURE_SAMPLES` times; the request's deadline (``settings.deadline``) is checked between
        the stages (solve → report → draw): past it, or when drawing would end past it (drawing this kind
    took longer last time than the time left), the 503 problem is raised and nothing more is done.
    """
    if request.samples > FIGURE_SAMPLES:
        request = request.model_copy(update={"samples": FIGURE_SAMPLES})
    solved = solve(request, settings)
    result = solved.result
    if kind is FigureKind.FEASIBILITY:
        check_deadline(settings, "the feasibility map")
        report = solved.report(settings)
        return _draw(kind, fmt, settings, system=solved.system, result=result, report=report)
    if not result.success:
        raise plan_problem(result, request)
    return _draw(kind, fmt, settings, system=solved.system, result=result, limits=solved.limits)


def write_figures(
    solved: Solved,
    directory: Path,
    fmt: ImageFormat = ImageFormat.PNG,
    settings: solver.SolverSettings | None = None,
) -> list[Path]:
    """Every figure of ``solved`` that can be drawn, written to ``directory``; the paths written."""
    return save_figures(
        directory,
        system=solved.system,
        result=solved.result,
        report=solved.report(settings),
        limits=solved.limits,
        fmt=fmt,
    )
