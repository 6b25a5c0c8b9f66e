"""The flows between the HTTP schemas and the solver: convert the request (:mod:`app.convert`), solve,
then build the answer (:mod:`app.responses`) or the refusal (:mod:`app.refusals`).

Everything here is plain, synchronous code, run in the solver thread pool by the routes and called
directly by the CLI.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import solver
from app.convert import api_field, input_problem, solve_plan, to_goal, to_limits, to_start, to_system
from app.errors import field_error
from app.pool import check_deadline
from app.refusals import plan_problem
from app.responses import feasibility_response, plan_response, unreachable_response
from app.responses import system_response as _system_response
from schemas import (
    FeasibilityRequest,
    FeasibilityResponse,
    PlanRequest,
    PlanResponse,
    SystemResponse,
    SystemSpec,
)

__all__ = [
    "feasibility",
    "plan",
    "plan_problem",
    "solve_plan",
    "system_response",
    "to_goal",
    "to_limits",
    "to_start",
    "to_system",
]


def plan(request: PlanRequest, settings: solver.SolverSettings | None = None) -> PlanResponse:
    """Plan ``request``; a refusal raises :class:`~app.errors.ApiProblem` (422, or 503 on a timeout)."""
    result = solve_plan(request, settings)
    if not result.success:
        raise plan_problem(result, request)
    check_deadline(settings, "building the answer")
    return plan_response(result)


def feasibility(
    request: FeasibilityRequest, settings: solver.SolverSettings | None = None
) -> FeasibilityResponse:
    """The feasibility report of ``request``; an unreachable pose is an answer (verdict infeasible)."""
    system = to_system(request.system)
    start = to_start(request.start)
    goal, window = to_goal(request.goal)
    try:
        report = solver.feasibility(
            system,
            start,
            goal,
            goal_attitude=window,
            settings=settings,
            allow_cycles=request.allow_cycles,
            max_sweep=math.radians(request.max_sweep_deg),
            attitude=solver.Attitude(request.attitude),
            limits=to_limits(request.limits),
        )
    except solver.InputError as error:
        if error.code != "unreachable_pose":
            raise input_problem(error) from None
        g = request.goal
        fixed = g.theta0_window_deg is None and g.theta0_deg is not None
        delta = g.theta0_deg - request.start.theta0_deg if fixed and g.theta0_deg is not None else None
        where = field_error(api_field(error), error.rule, error.code).field
        return unreachable_response(delta, where, error.rule)
    return feasibility_response(report)


def system_response(spec: SystemSpec, system_prefix: Sequence[str] = ()) -> SystemResponse:
    """``spec`` validated by the solver, with its derived constants."""
    return _system_response(to_system(spec, system_prefix))
