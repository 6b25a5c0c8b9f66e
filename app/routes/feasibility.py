"""POST /v1/feasibility."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Request
from fastapi.responses import Response

from app import mapping
from app.deps import solve_context
from app.openapi import problem_responses
from app.routes._examples import as_examples
from schemas import FeasibilityRequest, FeasibilityResponse
from schemas.examples import FEASIBILITY_EXAMPLES
from solver import SolverSettings

__all__ = ["router"]

router = APIRouter(prefix="/v1", tags=["feasibility"])


def _feasibility_json(request: FeasibilityRequest, settings: SolverSettings) -> Response:
    return Response(mapping.feasibility(request, settings).model_dump_json(), media_type="application/json")


@router.post(
    "/feasibility",
    operation_id="feasibility",
    summary="Can a request be flown, and how?",
    response_model=FeasibilityResponse,
    responses=problem_responses(413, 422, 500, 503),
)
async def feasibility(
    request: Annotated[FeasibilityRequest, Body(openapi_examples=as_examples(FEASIBILITY_EXAMPLES))],
    http: Request,
) -> Response:
    """The bounds on the base rotation, what one smooth step can reach, and a verdict.

    An unreachable pose is an answer (``verdict: infeasible`` with a ``reason``), not an error. The
    linear programs run in a worker thread.
    """
    pool, settings = solve_context(http)
    return await pool.run(_feasibility_json, request, settings)
