"""POST /v1/plan/figure: a figure of the plan (snapshots, trajectory, torques or the feasibility map)."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body, Query, Request
from fastapi.responses import Response

from app import drawing
from app.deps import solve_context
from app.openapi import problem_responses
from app.routes._examples import as_examples
from figures import MEDIA_TYPES, FigureKind, ImageFormat
from schemas import PlanRequest
from schemas.examples import PLAN_EXAMPLES
from solver import SolverSettings

__all__ = ["router"]

router = APIRouter(prefix="/v1", tags=["figures"])

_IMAGE_CONTENT = {
    "content": {
        MEDIA_TYPES[ImageFormat.PNG]: {"schema": {"type": "string", "format": "binary"}},
        MEDIA_TYPES[ImageFormat.SVG]: {"schema": {"type": "string"}},
    },
    "description": "The figure, as image/png or image/svg+xml (the format parameter).",
}


def _figure(request: PlanRequest, kind: FigureKind, fmt: ImageFormat, settings: SolverSettings) -> Response:
    data = drawing.figure_bytes(request, kind, fmt, settings)
    return Response(
        content=data,
        media_type=MEDIA_TYPES[fmt],
        headers={"Content-Disposition": f'inline; filename="{kind.value}.{fmt.value}"'},
    )


@router.post(
    "/plan/figure",
    operation_id="plan_figure",
    summary="Draw a figure of a plan",
    response_class=Response,
    responses={200: _IMAGE_CONTENT, **problem_responses(413, 422, 500, 503)},
)
async def plan_figure(
    request: Annotated[PlanRequest, Body(openapi_examples=as_examples(PLAN_EXAMPLES))],
    http: Request,
    kind: Annotated[
        FigureKind,
        Query(
            description="snapshots: the robot at evenly spaced instants; trajectory: θ0, θ1, θ2, q1, q2 and "
            "their rates; torques: τ1, τ2 with the torque limits; feasibility: the (b4, θ0_fin) region of "
            "single steps with the chosen point and the bounds on Δθ0."
        ),
    ] = FigureKind.SNAPSHOTS,
    fmt: Annotated[ImageFormat, Query(alias="format", description="png or svg.")] = ImageFormat.PNG,
) -> Response:
    """Plan the request (the same body as ``POST /v1/plan``) and draw one figure of it.

    A refused plan is the same 422 problem as ``/v1/plan`` gives, except for ``kind=feasibility``,
    which draws the map of a refused request too. The figure is drawn from at most 2001 samples of the
    plan; the request's time limit bounds solve and drawing together (503 ``solver_timeout``).
    """
    pool, settings = solve_context(http)
    return await pool.run(_figure, request, kind, fmt, settings)
