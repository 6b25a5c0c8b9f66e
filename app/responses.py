"""Solver results → responses: the plan, the feasibility report and the system, in the API's units.

The response models are built with ``model_construct`` from values this module checks itself (every
number finite: a non-finite value is a solver failure, never sent), so that a 201-sample plan is not
validated field by field again on its way out.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Literal

import numpy as np
import numpy.typing as npt

import solver
from app.errors import ApiProblem
from schemas import (
    B4_LIMIT,
    BodySpec,
    BoundsDeg,
    CertificateOut,
    DerivedConstants,
    FeasibilityResponse,
    MarginsOut,
    MultiStepOut,
    PlanResponse,
    RefinementOut,
    SegmentOut,
    SingleStepOut,
    SolverOut,
    SystemResponse,
    SystemSpec,
    ThreeStepOut,
    TrajectoryOut,
)
from solver.segments import Trajectory

__all__ = [
    "b4_range",
    "bounds_deg",
    "feasibility_response",
    "margins_out",
    "plan_response",
    "system_response",
    "unreachable_response",
]

_METHODS: dict[solver.Method, Literal["single_step", "three_step", "multi_step"]] = {
    solver.Method.SINGLE_STEP: "single_step",
    solver.Method.THREE_STEP: "three_step",
    solver.Method.MULTI_STEP: "multi_step",
}
_VERDICTS: dict[solver.Verdict, Literal["single_step", "three_step", "multi_step", "infeasible"]] = {
    solver.Verdict.SINGLE_STEP: "single_step",
    solver.Verdict.THREE_STEP: "three_step",
    solver.Verdict.MULTI_STEP: "multi_step",
    solver.Verdict.INFEASIBLE: "infeasible",
}


def _not_finite(what: str) -> ApiProblem:
    return ApiProblem(422, "solver_failed", f"the solver produced a non-finite {what}; nothing is sent")


def _finite(values: Iterable[float], what: str) -> list[float]:
    out = [float(v) for v in values]
    if not all(math.isfinite(v) for v in out):
        raise _not_finite(what)
    return out


def _deg_pair(lo: float, hi: float) -> list[float]:
    return _finite((math.degrees(lo), math.degrees(hi)), "bound")


def bounds_deg(bounds: solver.BaseRotationBounds) -> BoundsDeg:
    """The bounds on Δθ0 in degrees."""
    return BoundsDeg.model_construct(
        paper=_deg_pair(bounds.paper.lo, bounds.paper.hi), tight=_deg_pair(bounds.tight.lo, bounds.tight.hi)
    )


def _array(values: npt.NDArray[np.float64], what: str, scale: float = 1.0) -> list[float]:
    """``values`` (times ``scale``) as a list of floats, all finite."""
    scaled = values * scale if scale != 1.0 else values
    if not np.isfinite(scaled).all():
        raise _not_finite(what)
    out: list[float] = scaled.tolist()
    return out


_DEG = 180.0 / math.pi


def _trajectory(m: solver.Motion) -> TrajectoryOut:
    return TrajectoryOut.model_construct(
        t_s=_array(m.t, "time"),
        theta0_deg=_array(m.theta0, "θ0", _DEG),
        theta1_deg=_array(m.theta1, "θ1", _DEG),
        theta2_deg=_array(m.theta2, "θ2", _DEG),
        q1_deg=_array(m.q1, "q1", _DEG),
        q2_deg=_array(m.q2, "q2", _DEG),
        q1_rate_deg_s=_array(m.d_q1, "q̇1", _DEG),
        q2_rate_deg_s=_array(m.d_q2, "q̇2", _DEG),
        tau1_nm=_array(m.tau1, "τ1"),
        tau2_nm=_array(m.tau2, "τ2"),
        x_e_m=_array(m.x_e, "x_e"),
        y_e_m=_array(m.y_e, "y_e"),
    )


def _segments(trajectory: Trajectory) -> list[SegmentOut]:
    out = []
    for seg, start in zip(trajectory.segments, trajectory.starts, strict=True):
        start_s, duration, q2_start, q2_end, theta0_end = _finite(
            (
                start,
                seg.duration,
                math.degrees(seg.q2_start),
                math.degrees(seg.q2_end),
                math.degrees(seg.theta0_end),
            ),
            "segment",
        )
        out.append(
            SegmentOut.model_construct(
                kind=seg.kind,
                start_s=start_s,
                duration_s=duration,
                q2_start_deg=q2_start,
                q2_end_deg=q2_end,
                q2_star_deg=q2_start if seg.kind is solver.SegmentKind.LOCKED_ELBOW else None,
                theta0_end_deg=theta0_end,
            )
        )
    return out


def _refinement(outcome: solver.Refinement | None) -> RefinementOut | None:
    """The refinement's outcome (None when no refinement was asked)."""
    if outcome is None:
        return None
    message = "converged: the plan is the refined one" if outcome.converged else outcome.reason
    return RefinementOut.model_construct(converged=outcome.converged, message=message)


def margins_out(margins: solver.LimitMargins) -> MarginsOut:
    """The plan's margins to its ranges (degrees) and to the keep-out circle (metres)."""

    def finite(value: float | None, scale: float) -> float | None:
        return None if value is None else _finite((value * scale,), "margin")[0]

    return MarginsOut.model_construct(
        q1_deg=finite(margins.q1, _DEG),
        q2_deg=finite(margins.q2, _DEG),
        keep_out_m=finite(margins.keep_out, 1.0),
    )


def plan_response(result: solver.PlanResult) -> PlanResponse:
    """The 200 answer of a successful plan."""
    p = result.plan
    assert p is not None
    stats = result.solver
    duration, theta0_final, solve_ms = _finite(
        (p.duration, math.degrees(p.theta0_final), stats.solve_time * 1000.0), "plan value"
    )
    b4 = _finite((p.b4,), "b4")[0] if p.b4 is not None else None
    cert = p.certificate
    x_min, x_max = _finite((cert.x_min, cert.x_max), "certificate")
    return PlanResponse.model_construct(
        status="ok",
        method=_METHODS[p.method],
        duration_s=duration,
        theta0_final_deg=theta0_final,
        b4=b4,
        coefficients=_finite(p.coefficients, "coefficient"),
        segments=_segments(p.trajectory),
        cycles=p.cycles,
        cycle_rotation_deg=_finite((math.degrees(r) for r in p.cycle_rotations), "cycle rotation"),
        bounds_deg=bounds_deg(result.bounds),
        certificate=CertificateOut.model_construct(x_min=x_min, x_max=x_max, exact=bool(cert.exact)),
        peak_torque_nm=_finite(p.peak_torque, "peak torque"),
        peak_joint_rate_deg_s=_finite((math.degrees(v) for v in p.peak_joint_rate), "peak rate"),
        margins=margins_out(p.margins),
        trajectory=_trajectory(p.samples),
        solver=SolverOut.model_construct(
            name=str(stats.name),
            status=str(stats.status),
            iterations=int(stats.iterations),
            solve_time_ms=solve_ms,
        ),
        refinement=_refinement(result.refinement),
    )


def b4_range(interval: solver.Interval | None) -> list[float] | None:
    """The feasible b4 interval that a plan request can ask for (clipped to |b4| <= B4_LIMIT)."""
    if interval is None:
        return None
    lo, hi = max(interval.lo, -B4_LIMIT), min(interval.hi, B4_LIMIT)
    return [lo, hi] if lo <= hi else None


def feasibility_response(report: solver.FeasibilityReport) -> FeasibilityResponse:
    """The 200 answer of a feasibility request."""
    single = report.single_step
    t_range = single.theta0_final_range
    return FeasibilityResponse(
        delta_theta0_deg=math.degrees(report.delta_theta0) if report.delta_theta0 is not None else None,
        delta_theta1_deg=math.degrees(report.delta_theta1),
        delta_q2_deg=math.degrees(report.delta_q2),
        bounds_deg=bounds_deg(report.bounds),
        within_bounds=report.within_bounds,
        single_step=SingleStepOut(
            feasible=single.feasible,
            theta0_final_range_deg=_deg_pair(t_range.lo, t_range.hi) if t_range is not None else None,
            b4_range=b4_range(single.b4_range),
        ),
        three_step=ThreeStepOut(feasible=report.three_step_feasible),
        multi_step=_multi_step_out(report.cycles),
        verdict=_VERDICTS[report.verdict],
        reason=report.reason,
    )


def _multi_step_out(cycles: solver.CycleReport | None) -> MultiStepOut:
    """What cycles can do; nothing is known when they are not allowed or a pose is unreachable."""
    if cycles is None:
        return MultiStepOut(feasible=False, cycles=None, max_rotation_per_cycle_deg=None)
    return MultiStepOut(
        feasible=cycles.feasible,
        cycles=cycles.cycles,
        max_rotation_per_cycle_deg=math.degrees(cycles.per_cycle),
    )


def unreachable_response(delta_theta0_deg: float | None, where: str, rule: str) -> FeasibilityResponse:
    """The 200 answer of a feasibility request with an unreachable pose (verdict infeasible)."""
    return FeasibilityResponse(
        delta_theta0_deg=delta_theta0_deg,
        delta_theta1_deg=None,
        delta_q2_deg=None,
        bounds_deg=None,
        within_bounds=False,
        single_step=SingleStepOut(feasible=False, theta0_final_range_deg=None, b4_range=None),
        three_step=ThreeStepOut(feasible=False),
        multi_step=_multi_step_out(None),
        verdict="infeasible",
        reason=f"unreachable pose: {where}: {rule}",
    )


def system_response(system: solver.System) -> SystemResponse:
    """A validated system with its derived constants."""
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
