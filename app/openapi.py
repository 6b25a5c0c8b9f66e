"""The OpenAPI document: FastAPI's, with error answers typed ``application/problem+json``."""

from __future__ import annotations

from typing import Any

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from schemas import PROBLEM_MEDIA_TYPE, ProblemDetail

__all__ = ["install_openapi", "problem_responses"]

_DESCRIPTIONS = {
    413: "Request body over the size limit (code payload_too_large).",
    422: "Invalid request (code validation_error, naming each field in errors) or a request the planner "
    "refuses (unreachable_pose, outside_physical_bounds with bounds_deg, no_single_step_solution, ...).",
    500: "Unexpected failure of the service (code internal_error); never caused by the request's content.",
    503: "The solve exceeded its time limit (code solver_timeout).",
}


def problem_responses(*statuses: int) -> dict[int | str, dict[str, Any]]:
    """The ``responses`` entry documenting problem-details answers with the given statuses."""
    return {s: {"model": ProblemDetail, "description": _DESCRIPTIONS[s]} for s in statuses}


def _problem_content(schema: dict[str, Any]) -> None:
    for item in schema.get("paths", {}).values():
        for operation in item.values():
            for status, response in operation.get("responses", {}).items():
                content = response.get("content", {})
                if status[:1] in "45" and "application/json" in content:
                    content[PROBLEM_MEDIA_TYPE] = content.pop("application/json")


def install_openapi(app: FastAPI) -> None:
    """Replace ``app.openapi`` by a cached builder of the adjusted document."""

    def openapi() -> dict[str, Any]:
        """FastAPI's document with problem-details media types, built once."""
        if app.openapi_schema is None:
            schema = get_openapi(
                title=app.title,
                version=app.version,
                summary=app.summary,
                description=app.description,
                routes=app.routes,
                tags=app.openapi_tags,
            )
            _problem_content(schema)
            app.openapi_schema = schema
        return app.openapi_schema

    app.openapi = openapi  # type: ignore[method-assign]
