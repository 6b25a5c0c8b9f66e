"""RFC 9457 problem details: the body of every error answer (``application/problem+json``)."""

from __future__ import annotations

from pydantic import Field

from schemas._base import ResponseModel
from schemas.plan import BoundsDeg

__all__ = ["PROBLEM_MEDIA_TYPE", "FieldError", "ProblemDetail", "problem_type"]

#: The media type of problem details (RFC 9457).
PROBLEM_MEDIA_TYPE = "application/problem+json"


def problem_type(code: str) -> str:
    """The problem type URI for a machine-readable ``code``."""
    return f"urn:ffplan:problem:{code}"


class FieldError(ResponseModel):
    """One invalid field of a request."""

    field: str = Field(
        description='The field, as a path: "system.bodies[0].mass_kg"; "body" for the whole body.'
    )
    pointer: str = Field(
        description='The same field as a JSON pointer (RFC 6901): "/system/bodies/0/mass_kg".'
    )
    message: str = Field(description="What is wrong with it.")
    type: str = Field(description='A machine-readable kind of error, e.g. "missing", "greater_than".')


class ProblemDetail(ResponseModel):
    """An error answer (RFC 9457). ``code`` is the machine-readable reason."""

    type: str = Field(description='URI of the problem type: "urn:ffplan:problem:<code>", or "about:blank".')
    title: str = Field(description="Short summary of the problem type.")
    status: int = Field(description="The HTTP status code.")
    detail: str = Field(description="Explanation of this occurrence of the problem.")
    code: str = Field(
        description="Machine-readable reason: validation_error, unreachable_pose, outside_physical_bounds, "
        "no_single_step_solution, limits_infeasible, solver_failed, solver_timeout, payload_too_large, "
        "internal_error, not_found, method_not_allowed, ..."
    )
    instance: str | None = Field(default=None, description="The request path that caused the problem.")
    errors: list[FieldError] | None = Field(
        default=None, description="For validation problems: each invalid field, named."
    )
    plan_status: str | None = Field(
        default=None,
        description="For refused plans: the planner's status (e.g. elbow_sign_change when no single step "
        "exists because q2 changes sign).",
    )
    bounds_deg: BoundsDeg | None = Field(
        default=None, description="For refused plans: the bounds on Δθ0 [deg] that were checked."
    )
    max_body_bytes: int | None = Field(
        default=None, description="For payload_too_large: the largest accepted request body [bytes]."
    )
