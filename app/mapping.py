"""Between the HTTP schemas and the solver: requests → solver calls, solver results → responses.

Degrees are converted to radians here and nowhere else; so are the solver's field names
(``bodies[0].mass``) to the API's (``system.bodies[0].mass_kg``). Everything here is plain,
synchronous code, run in the solver thread pool by the routes.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Literal

import numpy as np
import numpy.typing as npt

import solver
from app.errors import ApiProblem, field_error
from schemas import (
    B4_LIMIT,
    BodySpec,
    BoundsDeg,
    CertificateOut,
    DerivedConstants,
    FeasibilityRequest,
    FeasibilityResponse,
    LimitsSpec,
    PlanRequest,
    PlanResponse,
    SegmentOut,
    SingleStepOut,
    SolverOut,
    SystemResponse,
    SystemSpec,
    ThreeStepOut,
    TrajectoryOut,
)
from schemas.configuration import (
    EndEffectorConfiguration,
    GoalEndEffectorConfiguration,
    GoalJointConfiguration,
    JointConfiguration,
)

__all__ = [
    "api_field",
    "bounds_deg",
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

MethodName = Literal["single_step", "three_step"]
_METHODS: dict[solver.Method, MethodName] = {
    solver.Method.SINGLE_STEP: "single_step",
    solver.Method.THREE_STEP: "three_step",
}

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
    "torque": ("torque_nm",),
    "joint_rate": ("joint_rate_deg_s",),
}

#: Statuses that, for a forced single step, mean "no single smooth step exists".
_NO_SINGLE_STEP = {
    solver.PlanStatus.NO_SINGLE_STEP_SOLUTION,
    solver.PlanStatus.ELBOW_SIGN_CHANGE,
    solver.PlanStatus.SINGULAR_ENDPOINT,
    solver.PlanStatus.NO_ARM_ROTATION,
    solver.PlanStatus.RESTRICTION_VIOLATED,
}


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


def input_problem(error: solver.InputError, system_prefix: Sequence[str] = ("system",)) -> ApiProblem:
    """A 422 problem for an input the solver refused, naming the API field."""
    path = api_field(error, system_prefix)
    err = field_error(path, error.rule, error.code)
    return ApiProblem(422, error.code, f"{err.field}: {error.rule}", errors=[err])


def to_system(spec: SystemSpec, system_prefix: Sequence[str] = ("system",)) -> solver.System:
    """The solver's :class:`~solver.System` for ``spec`` (its own checks raise a 422 problem)."""
    try:
        bodies = [solver.Body(b.mass_kg, b.inertia_kgm2, b.l_m, b.r_m) for b in spec.bodies]
        return solver.System((bodies[0], bodies[1], bodies[2]))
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


def _deg_pair(lo: float, hi: float) -> list[float]:
    return [math.degrees(lo), math.degrees(hi)]


def bounds_deg(bounds: solver.BaseRotationBounds) -> BoundsDeg:
    """The bounds on Δθ0 in degrees."""
    return BoundsDeg(
        paper=_deg_pair(bounds.paper.lo, bounds.paper.hi), tight=_deg_pair(bounds.tight.lo, bounds.tight.hi)
    )


def _deg_list(values: npt.NDArray[np.float64]) -> list[float]:
    out: list[float] = np.degrees(values).tolist()
    return out


def plan_problem(result: solver.PlanResult, method: solver.Method, objective: solver.Objective) -> ApiProblem:
    """The problem details for a plan result that is not OK (422, or 503 for a solver timeout)."""
    status = result.status
    if status is solver.PlanStatus.SOLVER_TIMEOUT:
        return ApiProblem(
            503, status.value, result.message, plan_status=status.value, bounds_deg=bounds_deg(result.bounds)
        )
    code = status.value
    if (
        method is solver.Method.SINGLE_STEP
        and status in _NO_SINGLE_STEP
        and not (status is solver.PlanStatus.RESTRICTION_VIOLATED and objective is solver.Objective.FIXED_B4)
    ):
        code = solver.PlanStatus.NO_SINGLE_STEP_SOLUTION.value
    return ApiProblem(
        422, code, result.message, plan_status=status.value, bounds_deg=bounds_deg(result.bounds)
    )


def _plan_response(result: solver.PlanResult) -> PlanResponse:
    p = result.plan
    assert p is not None
    m = p.samples
    segments = [
        SegmentOut(
            kind=seg.kind,
            start_s=start,
            duration_s=seg.duration,
            q2_start_deg=math.degrees(seg.q2_start),
            q2_end_deg=math.degrees(seg.q2_end),
            q2_star_deg=math.degrees(seg.q2_start) if seg.kind is solver.SegmentKind.LOCKED_ELBOW else None,
            theta0_end_deg=math.degrees(seg.theta0_end),
        )
        for seg, start in zip(p.trajectory.segments, p.trajectory.starts, strict=True)
    ]
    stats = result.solver
    return PlanResponse(
        status="ok",
        method=_METHODS[p.method],
        duration_s=p.duration,
        theta0_final_deg=math.degrees(p.theta0_final),
        b4=p.b4,
        coefficients=list(p.coefficients),
        segments=segments,
        bounds_deg=bounds_deg(result.bounds),
        certificate=CertificateOut(
            x_min=p.certificate.x_min, x_max=p.certificate.x_max, exact=p.certificate.exact
        ),
        peak_torque_nm=list(p.peak_torque),
        peak_joint_rate_deg_s=[math.degrees(v) for v in p.peak_joint_rate],
        trajectory=TrajectoryOut(
            t_s=m.t.tolist(),
            theta0_deg=_deg_list(m.theta0),
            theta1_deg=_deg_list(m.theta1),
            theta2_deg=_deg_list(m.theta2),
            q1_deg=_deg_list(m.q1),
            q2_deg=_deg_list(m.q2),
            q1_rate_deg_s=_deg_list(m.d_q1),
            q2_rate_deg_s=_deg_list(m.d_q2),
            tau1_nm=m.tau1.tolist(),
            tau2_nm=m.tau2.tolist(),
            x_e_m=m.x_e.tolist(),
            y_e_m=m.y_e.tolist(),
        ),
        solver=SolverOut(
            name=stats.name,
            status=stats.status,
            iterations=int(stats.iterations),
            solve_time_ms=stats.solve_time * 1000.0,
        ),
    )


def to_limits(spec: LimitsSpec) -> solver.Limits:
    """The solver's limits (rates in rad/s) for the request's ``limits``."""
    torque = (spec.torque_nm[0], spec.torque_nm[1]) if spec.torque_nm else None
    rate = (
        (math.radians(spec.joint_rate_deg_s[0]), math.radians(spec.joint_rate_deg_s[1]))
        if spec.joint_rate_deg_s
        else None
    )
    return solver.Limits(torque=torque, joint_rate=rate)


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
        )
    except solver.InputError as error:
        raise input_problem(error) from None


def plan(request: PlanRequest, settings: solver.SolverSettings | None = None) -> PlanResponse:
    """Plan ``request``; a refusal raises :class:`~app.errors.ApiProblem` (422, or 503 on a timeout)."""
    result = solve_plan(request, settings)
    if not result.success:
        raise plan_problem(result, request.method, request.objective)
    return _plan_response(result)


def _unreachable(request: FeasibilityRequest, error: solver.InputError) -> FeasibilityResponse:
    goal = request.goal
    fixed = goal.theta0_window_deg is None and goal.theta0_deg is not None
    path = api_field(error)
    where = field_error(path, error.rule, error.code).field
    return FeasibilityResponse(
        delta_theta0_deg=(goal.theta0_deg - request.start.theta0_deg)
        if fixed and goal.theta0_deg is not None
        else None,
        delta_theta1_deg=None,
        delta_q2_deg=None,
        bounds_deg=None,
        within_bounds=False,
        single_step=SingleStepOut(feasible=False, theta0_final_range_deg=None, b4_range=None),
        three_step=ThreeStepOut(feasible=False),
        verdict="infeasible",
        reason=f"unreachable pose: {where}: {error.rule}",
    )


def _b4_range(interval: solver.Interval | None) -> list[float] | None:
    """The feasible b4 interval that a plan request can ask for (clipped to |b4| <= B4_LIMIT)."""
    if interval is None:
        return None
    lo, hi = max(interval.lo, -B4_LIMIT), min(interval.hi, B4_LIMIT)
    return [lo, hi] if lo <= hi else None


_VERDICTS: dict[solver.Verdict, Literal["single_step", "three_step", "infeasible"]] = {
    solver.Verdict.SINGLE_STEP: "single_step",
    solver.Verdict.THREE_STEP: "three_step",
    solver.Verdict.INFEASIBLE: "infeasible",
}


def feasibility(
    request: FeasibilityRequest, settings: solver.SolverSettings | None = None
) -> FeasibilityResponse:
    """The feasibility report of ``request``; an unreachable pose is an answer (verdict infeasible)."""
    system = to_system(request.system)
    start = to_start(request.start)
    goal, window = to_goal(request.goal)
    try:
        report = solver.feasibility(system, start, goal, goal_attitude=window, settings=settings)
    except solver.InputError as error:
        if error.code == "unreachable_pose":
            return _unreachable(request, error)
        raise input_problem(error) from None
    single = report.single_step
    t_range = single.theta0_final_range
    b_range = single.b4_range
    return FeasibilityResponse(
        delta_theta0_deg=math.degrees(report.delta_theta0) if report.delta_theta0 is not None else None,
        delta_theta1_deg=math.degrees(report.delta_theta1),
        delta_q2_deg=math.degrees(report.delta_q2),
        bounds_deg=bounds_deg(report.bounds),
        within_bounds=report.within_bounds,
        single_step=SingleStepOut(
            feasible=single.feasible,
            theta0_final_range_deg=_deg_pair(t_range.lo, t_range.hi) if t_range is not None else None,
            b4_range=_b4_range(b_range),
        ),
        three_step=ThreeStepOut(feasible=report.three_step_feasible),
        verdict=_VERDICTS[report.verdict],
        reason=report.reason,
    )


def system_response(spec: SystemSpec, system_prefix: Sequence[str] = ()) -> SystemResponse:
    """``spec`` validated by the solver, with its derived constants."""
    system = to_system(spec, system_prefix)
    k = system.coefficients
    bodies = [BodySpec(mass_kg=b.mass, inertia_kgm2=b.inertia, l_m=b.l, r_m=b.r) for b in system.bodies]
    return SystemResponse(
        system=SystemSpec(bodies=bodies),
        derived=DerivedConstants(
            alpha0_kgm2=k.alpha0,
            alpha1_kgm2=k.alpha1,
            alpha2_kgm2=k.alpha2,
            alpha3_kgm2=k.alpha3,
            a_m=k.a,
            b_m=k.b,
            c_m=k.c,
            r_min_m=k.r_min,
            r_max_m=k.r_max,
        ),
    )
