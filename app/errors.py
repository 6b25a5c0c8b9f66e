"""RFC 9457 problem details: the exception the routes raise, and the handlers that render every error.

Every error answer is ``application/problem+json`` with ``type``, ``title``, ``status``, ``detail`` and
``code``; validation problems add ``errors`` naming each bad field. Nothing a client sends yields a 500;
an unexpected failure is answered with a generic problem that leaks no internals.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from http import HTTPStatus
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import Response
from starlette.exceptions import HTTPException as StarletteHTTPException

from schemas import PROBLEM_MEDIA_TYPE, BoundsDeg, FieldError, ProblemDetail, problem_type
from schemas.configuration import CONFIGURATION_TAGS
from solver import InputError

__all__ = [
    "ApiProblem",
    "field_error",
    "install_handlers",
    "pointer",
    "problem_response",
    "validation_problem",
]

_TITLES = {
    "validation_error": "Invalid request",
    "unreachable_pose": "Unreachable pose",
    "outside_physical_bounds": "Outside the physical bounds",
    "no_single_step_solution": "No single smooth step",
    "restriction_violated": "Restriction |x| <= 1 violated",
    "elbow_sign_change": "Elbow changes sign",
    "singular_endpoint": "Singular endpoint",
    "no_arm_rotation": "No arm rotation",
    "limits_infeasible": "Limits cannot be met",
    "solver_failed": "Solver failed",
    "solver_timeout": "Solver time limit exceeded",
    "payload_too_large": "Request body too large",
    "internal_error": "Internal error",
}

_HTTP_CODES = {
    400: "bad_request",
    404: "not_found",
    405: "method_not_allowed",
    406: "not_acceptable",
    413: "payload_too_large",
    415: "unsupported_media_type",
}


class ApiProblem(Exception):
    """An error answer to send: raised by routes and mapping, rendered by the handler."""

    def __init__(
        self,
        status: int,
        code: str,
        detail: str,
        *,
        errors: Sequence[FieldError] | None = None,
        bounds_deg: BoundsDeg | None = None,
        plan_status: str | None = None,
        max_body_bytes: int | None = None,
        title: str | None = None,
    ) -> None:
        super().__init__(detail)
        self.status = status
        self.code = code
        self.detail = detail
        self.errors = list(errors) if errors is not None else None
        self.bounds_deg = bounds_deg
        self.plan_status = plan_status
        self.max_body_bytes = max_body_bytes
        self.title = title or _TITLES.get(code) or HTTPStatus(status).phrase

    def to_model(self, instance: str | None = None) -> ProblemDetail:
        """The problem details of this error."""
        return ProblemDetail(
            type=problem_type(self.code),
            title=self.title,
            status=self.status,
            detail=self.detail,
            code=self.code,
            instance=instance,
            errors=self.errors,
            plan_status=self.plan_status,
            bounds_deg=self.bounds_deg,
            max_body_bytes=self.max_body_bytes,
        )


def problem_response(problem: ProblemDetail, headers: dict[str, str] | None = None) -> Response:
    """Render ``problem`` as ``application/problem+json`` (absent members left out)."""
    return Response(
        content=problem.model_dump_json(exclude_none=True),
        status_code=problem.status,
        media_type=PROBLEM_MEDIA_TYPE,
        headers=headers,
    )


def pointer(path: Sequence[str | int]) -> str:
    """The RFC 6901 JSON pointer of a field path."""
    if not path:
        return ""
    return "".join("/" + str(p).replace("~", "~0").replace("/", "~1") for p in path)


def dotted(path: Sequence[str | int]) -> str:
    """A field path written as ``a.b[0].c`` (``body`` for the empty path)."""
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else p)
    return out or "body"


def field_error(path: Sequence[str | int], message: str, kind: str) -> FieldError:
    """A :class:`FieldError` for the field at ``path``."""
    return FieldError(field=dotted(path), pointer=pointer(path), message=message, type=kind)


def _clean_loc(loc: Iterable[str | int]) -> list[str | int]:
    """Drop FastAPI's leading ``body`` and the configuration union tags from a pydantic error location."""
    parts = list(loc)
    if parts and parts[0] == "body":
        parts = parts[1:]
    return [p for p in parts if not (isinstance(p, str) and p in CONFIGURATION_TAGS)]


def validation_problem(raw_errors: Sequence[Any]) -> ApiProblem:
    """A 422 ``validation_error`` from pydantic / FastAPI error dictionaries."""
    errors: list[FieldError] = []
    for err in raw_errors:
        kind = str(err.get("type", "value_error"))
        loc = list(err.get("loc", ()))
        if kind == "json_invalid":
            position = loc[1] if len(loc) > 1 else "?"
            reason = (err.get("ctx") or {}).get("error", "invalid JSON")
            errors.append(field_error([], f"malformed JSON at character {position}: {reason}", kind))
            continue
        errors.append(field_error(_clean_loc(loc), str(err.get("msg", "invalid value")), kind))
    names = ", ".join(e.field for e in errors)
    detail = f"the request has {len(errors)} invalid field{'s' if len(errors) != 1 else ''}: {names}"
    return ApiProblem(422, "validation_error", detail, errors=errors)


async def _on_problem(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, ApiProblem)
    return problem_response(exc.to_model(request.url.path))


async def _on_validation(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, RequestValidationError)
    return problem_response(validation_problem(exc.errors()).to_model(request.url.path))


async def _on_input_error(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, InputError)
    path = [exc.field]
    err = field_error(path, exc.rule, exc.code)
    problem = ApiProblem(422, exc.code, f"{exc.field}: {exc.rule}", errors=[err])
    return problem_response(problem.to_model(request.url.path))


#: FastAPI's detail for a body that is not decodable JSON (not UTF-8, nested too deep, ...).
_UNPARSEABLE = "There was an error parsing the body"


async def _on_http(request: Request, exc: Exception) -> Response:
    assert isinstance(exc, StarletteHTTPException)
    status = exc.status_code
    if status == 400 and exc.detail == _UNPARSEABLE:
        err = field_error(
            [], "the body could not be parsed as JSON (UTF-8 text, nested at most ~1000 deep)", "json_invalid"
        )
        problem = ApiProblem(422, "validation_error", "the request has 1 invalid field: body", errors=[err])
        return problem_response(problem.to_model(request.url.path))
    code = _HTTP_CODES.get(status, "http_error")
    try:
        phrase = HTTPStatus(status).phrase
    except ValueError:
        phrase = "HTTP error"
    detail = exc.detail if isinstance(exc.detail, str) else phrase
    model = ProblemDetail(
        type="about:blank", title=phrase, status=status, detail=detail, code=code, instance=request.url.path
    )
    return problem_response(model, headers=dict(exc.headers) if exc.headers else None)


def install_handlers(app: FastAPI) -> None:
    """Register the problem-details handlers on ``app``."""
    app.add_exception_handler(ApiProblem, _on_problem)
    app.add_exception_handler(RequestValidationError, _on_validation)
    app.add_exception_handler(InputError, _on_input_error)
    app.add_exception_handler(StarletteHTTPException, _on_http)
    # Unexpected exceptions are answered by app.middleware.UnexpectedErrorMiddleware: a handler for
    # Exception here would run in Starlette's ServerErrorMiddleware, which re-raises after answering.
