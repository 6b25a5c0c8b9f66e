"""The refusal policy, in one place: a solver :class:`~solver.PlanStatus` → HTTP status, problem code
and the request field the refusal is about.

A solve over its limit is 503 ``solver_timeout``; every other refusal of a valid request is 422 with
the planner's status as its code, except that a forced single step (``method: single_step``) that cannot
exist is ``no_single_step_solution`` whatever the planner's finer reason (kept in ``plan_status``).
Where one field causes the refusal it is named in ``errors``: the goal's attitude for
``outside_physical_bounds`` and ``no_single_step_solution`` (when the attitude is fixed or a window),
the limits a ``limits_infeasible`` message names (every given limit when it names none), ``b4`` for a
fixed b4 that violates |x| <= 1.
"""

from __future__ import annotations

import re

import solver
from app.errors import ApiProblem, field_error
from app.responses import bounds_deg
from schemas import FieldError, PlanRequest

__all__ = ["plan_problem"]

FIXED_B4 = solver.Objective.FIXED_B4

#: Statuses that, for a forced single step, mean "no single smooth step exists".
_NO_SINGLE_STEP = {
    solver.PlanStatus.NO_SINGLE_STEP_SOLUTION,
    solver.PlanStatus.ELBOW_SIGN_CHANGE,
    solver.PlanStatus.SINGULAR_ENDPOINT,
    solver.PlanStatus.NO_ARM_ROTATION,
    solver.PlanStatus.RESTRICTION_VIOLATED,
}


#: Codes of refusals caused by the goal's attitude (when it is fixed or a window).
_ATTITUDE_CODES = {solver.PlanStatus.OUTSIDE_BOUNDS.value, solver.PlanStatus.NO_SINGLE_STEP_SOLUTION.value}


def _attitude_fields(request: PlanRequest) -> list[str | int] | None:
    """The goal's attitude field, when the attitude is fixed or a window (None when it is free)."""
    if request.goal.theta0_window_deg is not None:
        return ["goal", "theta0_window_deg"]
    if request.goal.theta0_deg is not None:
        return ["goal", "theta0_deg"]
    return None


#: Each limit of a request, and how the planner's limits_infeasible message names it when it is broken
#: (solver.Limits.broken_by, solver.joint_limits.LimitMargins.broken).
_LIMIT_MARKERS: tuple[tuple[str, re.Pattern[str]], ...] = (
    ("torque_nm", re.compile("τ")),
    ("joint_rate_deg_s", re.compile("q̇")),
    ("q1_deg", re.compile(r"\bq1\b")),
    ("q2_deg", re.compile(r"\bq2\b")),
    ("keep_out_radius_m", re.compile("keep-out")),
)


def _limit_fields(request: PlanRequest, message: str) -> list[list[str | int]]:
    """The given limits a limits_infeasible ``message`` names; every given limit when it names none."""
    generic = solver.PlanStatus.LIMITS_INFEASIBLE.message  # names every kind of limit: not a culprit
    reason = message.removeprefix(generic)
    given = [(name, marker) for name, marker in _LIMIT_MARKERS if getattr(request.limits, name) is not None]
    named = [name for name, marker in given if marker.search(reason)]
    return [["limits", name] for name in (named or [name for name, _ in given])]


def _culprits(code: str, request: PlanRequest, message: str) -> list[FieldError] | None:
    """The request fields a refusal with ``code`` is about (None when no single field is)."""
    paths: list[list[str | int]] = []
    if code in (
        solver.PlanStatus.OUTSIDE_BOUNDS.value,
        solver.PlanStatus.NO_SINGLE_STEP_SOLUTION.value,
    ):
        attitude = _attitude_fields(request)
        if attitude is not None:
            paths.append(attitude)
    elif code == solver.PlanStatus.LIMITS_INFEASIBLE.value:
        paths.extend(_limit_fields(request, message))
    elif code == solver.PlanStatus.RESTRICTION_VIOLATED.value and request.b4 is not None:
        paths.append(["b4"])
    return [field_error(p, message, code) for p in paths] or None


def plan_problem(result: solver.PlanResult, request: PlanRequest) -> ApiProblem:
    """The problem details for a plan result that is not OK (422, or 503 for a solver timeout)."""
    status = result.status
    bounds = bounds_deg(result.bounds)
    if status is solver.PlanStatus.SOLVER_TIMEOUT:
        return ApiProblem(503, status.value, result.message, plan_status=status.value, bounds_deg=bounds)
    code = status.value
    if (
        request.method is solver.Method.SINGLE_STEP
        and status in _NO_SINGLE_STEP
        and not (
            status is solver.PlanStatus.RESTRICTION_VIOLATED
            and request.objective is solver.Objective.FIXED_B4
        )
    ):
        code = solver.PlanStatus.NO_SINGLE_STEP_SOLUTION.value
    return ApiProblem(
        422,
        code,
        result.message,
        errors=_culprits(code, request, result.message),
        plan_status=status.value,
        bounds_deg=bounds,
    )
