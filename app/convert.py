"""Requests → solver calls: the API's schemas in the solver's terms (radians, SI), and back for errors.

Degrees are converted to radians here and nowhere else; the solver's field names (``bodies[0].mass``)
are mapped back to the API's (``system.bodies[0].mass_kg``) when the solver refuses an input.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence

import solver
from app.errors import ApiProblem, field_error
from schemas import TABLE1, LimitsSpec, PlanRequest, RangeLimitsSpec, SystemSpec
from schemas.configuration import (
    EndEffectorConfiguration,
    GoalEndEffectorConfiguration,
    GoalJointConfiguration,
    JointConfiguration,
)

__all__ = [
    "LIMITS_RULE",
    "api_field",
    "input_problem",
    "solve_plan",
    "to_goal",
    "to_limits",
    "to_start",
    "to_system",
]

#: Solver field names → API field names (units in the names). Tuples expand into several path parts.
_RENAMES: dict[str, tuple[str | int, ...]] = {
    "mass": ("mass_kg",),
    "inertia": ("inertia_kgm2",),
    "l": ("l_m",),
    "r": ("r_m",),
    "theta0": ("theta0_deg",),
    "theta1": ("theta1_deg",),
    "theta2": ("theta2_deg",),
    "x": ("end_effector_m", 0),
    "y": ("end_effector_m", 1),
    "end_effector": ("end_effector_m",),
    "theta0_window": ("theta0_window_deg",),
    "lo": (0,),
    "hi": (1,),
    "duration": ("duration_s",),
    "max_sweep": ("max_sweep_deg",),
    "torque": ("torque_nm",),
    "joint_rate": ("joint_rate_deg_s",),
    "q1": ("q1_deg",),
    "q2": ("q2_deg",),
    "keep_out_radius": ("keep_out_radius_m",),
}

#: The error type of the range and keep-out rules JSON Schema cannot express (lo < hi, one elbow
#: branch, the endpoints inside every range and outside the disc, the elbow outside the disc): every
#: rule of these fields the schema can state is checked before the solver sees them.
LIMITS_RULE = "limits_rule"
_LIMIT_FIELDS = re.compile(r"^limits\.(q1|q2|keep_out_radius)(\[[01]\])?$")

#: Solver fields whose value is in radians while the API's is in degrees (the value named in a 422).
_RADIAN_FIELDS = re.compile(r"^limits\.q[12](\[[01]\])?$")


def api_field(error: solver.InputError, system_prefix: Sequence[str] = ("system",)) -> list[str | int]:
    """The API path of the field a solver :class:`~solver.InputError` names.

    ``bodies[...]`` lives under ``system_prefix``; an unreachable ``start``/``goal`` is its
    ``end_effector_m``.
    """
    parts: list[str | int] = []
    for name, index in re.findall(r"([A-Za-z_][A-Za-z0-9_]*)|\[(\d+)\]", error.field):
        if index:
            parts.append(int(index))
        else:
            parts.extend(_RENAMES.get(name, (name,)) if parts else (name,))
    if parts[:1] == ["bodies"]:
        parts = [*system_prefix, *parts]
    if error.code == "unreachable_pose" and parts in (["start"], ["goal"]):
        parts.append("end_effector_m")
    return parts


def api_value(error: solver.InputError) -> str | None:
    """The refused value of a joint range or the keep-out radius in the API's unit, written as in a
    request (None for the other fields, whose rules say their values)."""
    value = error.value
    if error.field == "limits.keep_out_radius" and isinstance(value, int | float):
        return f"{value:.6g}"
    if not _RADIAN_FIELDS.match(error.field):
        return None
    if isinstance(value, tuple | list):
        return "[" + ", ".join(f"{math.degrees(v):.6g}" for v in value) + "]"
    return f"{math.degrees(value):.6g}"


def input_problem(error: solver.InputError, system_prefix: Sequence[str] = ("system",)) -> ApiProblem:
    """A 422 problem for an input the solver refused, naming the API field (and, for the joint ranges
    and the keep-out radius, the value in the field's unit)."""
    path = api_field(error, system_prefix)
    value = api_value(error)
    message = f"value {value}: {error.rule}" if value is not None else error.rule
    kind = LIMITS_RULE if _LIMIT_FIELDS.match(error.field) else error.code
    err = field_error(path, message, kind)
    detail = f"{err.field} = {value}: {error.rule}" if value is not None else f"{err.field}: {error.rule}"
    return ApiProblem(422, error.code, detail, errors=[err])


def _build_system(spec: SystemSpec) -> solver.System:
    bodies = [solver.Body(b.mass_kg, b.inertia_kgm2, b.l_m, b.r_m) for b in spec.bodies]
    return solver.System((bodies[0], bodies[1], bodies[2]))


#: The solver's system for the requests' default ``TABLE1`` (which pydantic shares rather than copies;
#: the system is frozen): built once rather than per request.
_TABLE1_SYSTEM = _build_system(TABLE1)


def to_system(spec: SystemSpec, system_prefix: Sequence[str] = ("system",)) -> solver.System:
    """The solver's :class:`~solver.System` for ``spec`` (its own checks raise a 422 problem)."""
    if spec is TABLE1:
        return _TABLE1_SYSTEM
    try:
        return _build_system(spec)
    except solver.InputError as error:
        raise input_problem(error, system_prefix) from None


def to_start(config: JointConfiguration | EndEffectorConfiguration) -> solver.Configuration:
    """A start configuration in the solver's terms (radians)."""
    r = math.radians
    if isinstance(config, EndEffectorConfiguration):
        x, y = config.end_effector_m
        return solver.EndEffectorConfig(r(config.theta0_deg), x, y, config.elbow.sign)
    return solver.JointConfig(r(config.theta0_deg), r(config.theta1_deg), r(config.theta2_deg))


def to_goal(
    config: GoalJointConfiguration | GoalEndEffectorConfiguration,
) -> tuple[solver.Configuration, solver.AttitudeWindow | None]:
    """A goal configuration and its attitude window (None: θ0_fin fixed; free: unbounded)."""
    r = math.radians
    window: solver.AttitudeWindow | None = None
    if config.theta0_window_deg is not None:
        lo, hi = config.theta0_window_deg
        window = solver.AttitudeWindow(r(lo), r(hi))
    elif config.theta0_deg is None:
        window = solver.AttitudeWindow.free()
    theta0 = r(config.theta0_deg) if config.theta0_deg is not None else 0.0
    if isinstance(config, GoalEndEffectorConfiguration):
        x, y = config.end_effector_m
        return solver.EndEffectorConfig(theta0, x, y, config.elbow.sign), window
    return solver.JointConfig(theta0, r(config.theta1_deg), r(config.theta2_deg)), window


def _radians(pair: list[float] | None) -> tuple[float, float] | None:
    return (math.radians(pair[0]), math.radians(pair[1])) if pair is not None else None


def to_limits(spec: LimitsSpec | RangeLimitsSpec) -> solver.Limits:
    """The solver's limits (rates in rad/s, ranges in rad) for the request's ``limits``; a range the
    solver refuses (lo >= hi, across both elbow branches) raises :class:`~solver.InputError`."""
    torque = None
    rate = None
    if isinstance(spec, LimitsSpec):
        torque = (spec.torque_nm[0], spec.torque_nm[1]) if spec.torque_nm else None
        rate = _radians(spec.joint_rate_deg_s)
    return solver.Limits(
        torque=torque,
        joint_rate=rate,
        q1=_radians(spec.q1_deg),
        q2=_radians(spec.q2_deg),
        keep_out_radius=spec.keep_out_radius_m,
    )


def solve_plan(request: PlanRequest, settings: solver.SolverSettings | None = None) -> solver.PlanResult:
    """The solver's result for ``request`` (refusals included); input the solver refuses raises the
    422 :class:`~app.errors.ApiProblem` naming the API field."""
    system = to_system(request.system)
    start = to_start(request.start)
    goal, window = to_goal(request.goal)
    try:
        return solver.plan(
            start,
            goal,
            system=system,
            duration=request.duration_s,
            objective=request.objective,
            b4=request.b4,
            method=request.method,
            limits=to_limits(request.limits),
            goal_attitude=window,
            samples=request.samples,
            settings=settings,
            u_degree=request.u_degree,
            w_extra=request.w_extra,
            refine=request.refine,
            allow_cycles=request.allow_cycles,
            max_sweep=math.radians(request.max_sweep_deg),
            attitude=solver.Attitude(request.attitude),
        )
    except solver.InputError as error:
        raise input_problem(error) from None
