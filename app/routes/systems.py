"""GET /v1/systems/default and POST /v1/systems/derived."""

from __future__ import annotations

from typing import Annotated

from fastapi import APIRouter, Body

from app import mapping
from app.openapi import problem_responses
from app.routes._examples import as_examples
from schemas import TABLE1, SystemResponse, SystemSpec
from schemas.examples import SYSTEM_EXAMPLES

__all__ = ["router"]

router = APIRouter(prefix="/v1/systems", tags=["systems"])

_DEFAULT = mapping.system_response(TABLE1)


@router.get(
    "/default",
    operation_id="default_system",
    summary="The default system",
    response_model=SystemResponse,
    responses=problem_responses(500),
)
async def default_system() -> SystemResponse:
    """The paper's Table 1 system with its derived α0..α3, a, b, c, R_min and R_max."""
    return _DEFAULT


@router.post(
    "/derived",
    operation_id="derived_system",
    summary="Derived constants of a system",
    response_model=SystemResponse,
    responses=problem_responses(413, 422, 500),
)
async def derived_system(
    system: Annotated[SystemSpec, Body(openapi_examples=as_examples(SYSTEM_EXAMPLES))],
) -> SystemResponse:
    """The posted system, validated, with its derived α0..α3, a, b, c, R_min and R_max."""
    return mapping.system_response(system)
