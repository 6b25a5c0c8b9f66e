"""POST /v1/plan."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Request
from fastapi.responses import Response

from app import mapping
from app.deps import solve_context
from app.openapi import problem_responses
from app.routes._examples import as_examples
from schemas import PlanRequest, PlanResponse
from schemas.examples import PLAN_EXAMPLES
from solver import SolverSettings

__all__ = ["router"]

router = APIRouter(prefix="/v1", tags=["plan"])


def _plan_json(request: PlanRequest, settings: SolverSettings) -> Response:
    return Response(mapping.plan(request, settings).model_dump_json(), media_type="application/json")


@router.post(
    "/plan",
    operation_id="plan",
    summary="Plan a manoeuvre",
    response_model=PlanResponse,
    responses=problem_responses(413, 422, 500, 503),
)
async def plan(
    request: Annotated[PlanRequest, Body(openapi_examples=as_examples(PLAN_EXAMPLES))],
    http: Request,
) -> Response:
    """Plan a smooth manoeuvre of the arm that brings base and arm from ``start`` to ``goal``.

    200 carries the plan; a request the planner refuses is a 422 problem whose ``code`` says why
    (``unreachable_pose``, ``outside_physical_bounds`` with ``bounds_deg``, ``no_single_step_solution``
    when ``method`` is ``single_step``, ``limits_infeasible``, ...); a solve over its time limit is a 503
    ``solver_timeout``. The solve runs in a worker thread.
    """
    pool, settings = solve_context(http)
    return await pool.run(_plan_json, request, settings)
