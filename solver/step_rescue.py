"""What follows a single-step solve that failed or whose optimum the exact certificate refuses: a step
of the exact b4 interval instead, or a refusal that names the limit the best attempt missed."""

from __future__ import annotations

import math

from scipy.optimize import minimize_scalar

from solver.certificate import Certificate
from solver.nlp_step import ranges_broken
from solver.objectives import criterion
from solver.problem import AttitudeWindow, Limits, Objective
from solver.result import PlanStatus, SolverStats
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem

__all__ = ["into_exact_interval", "range_miss", "scalar_search"]


def scalar_search(
    problem: SingleStepProblem,
    objective: Objective,
    window: AttitudeWindow | None,
    duration: float,
    limits: Limits,
    stats: SolverStats,
) -> tuple[float, float, Certificate, SolverStats] | None:
    """With θ0_fin fixed the feasible b4 form the exact interval (docs/method.md fact 1): when IPOPT
    gives up on such a problem, a bounded scalar search of the dense cost over that interval (5% inside
    its ends) answers instead: (b4, duration, certificate, statistics); None when θ0_fin is free, there
    is no interval or the search fails."""
    theta0_final = problem.goal.theta0
    interval = problem.exact_b4_interval(theta0_final) if window is None else None
    if interval is None or not (math.isfinite(interval.lo) and math.isfinite(interval.hi)):
        return None
    crit = criterion(objective)
    pad = 0.05 * (interval.hi - interval.lo)

    def cost(b4: float) -> float:
        step = Trajectory((problem.segment(b4, theta0_final, duration),))
        value = crit.dense_cost(step, limits)
        return value if math.isfinite(value) else math.inf

    tol = 1e-9 * max(1.0, interval.hi - interval.lo)
    found = minimize_scalar(
        cost,
        bounds=(interval.lo + pad, interval.hi - pad),
        method="bounded",
        options={"xatol": tol, "maxiter": 80},
    )
    b4 = float(found.x)
    cert = problem.certificate(b4, theta0_final)
    if not (cert.satisfied and math.isfinite(float(found.fun))):
        return None
    final_duration = duration
    if objective is Objective.MIN_TIME:
        step = Trajectory((problem.segment(b4, theta0_final, duration),))
        final_duration = step.shortest_duration(limits.torque, limits.joint_rate)
    searched = SolverStats(
        "bounded_scalar", f"after IPOPT {stats.status}", int(found.nfev), stats.solve_time, float(found.fun)
    )
    return b4, final_duration, cert, searched


def into_exact_interval(
    problem: SingleStepProblem, b4: float, theta0_final: float, cert: Certificate
) -> tuple[float, Certificate]:
    """``b4`` moved into the exact b4 interval at ``theta0_final``, 5% of its width inside its ends (at an
    end x touches the band with zero slope: a kink in q2, unbounded torques), with the new step's
    certificate; unchanged when there is no such interval or it does not help."""
    interval = problem.exact_b4_interval(theta0_final)
    if interval is None or not (math.isfinite(interval.lo) and math.isfinite(interval.hi)):
        return b4, cert
    pad = 0.05 * (interval.hi - interval.lo)
    moved = min(max(b4, interval.lo + pad), interval.hi - pad)
    moved_cert = problem.certificate(moved, theta0_final)
    return (moved, moved_cert) if moved_cert.satisfied else (b4, cert)


def range_miss(
    problem: SingleStepProblem,
    limits: Limits,
    tries: list[tuple[float, float]],
    status: PlanStatus,
    detail: str,
) -> tuple[PlanStatus, str]:
    """A failed solve under joint ranges: the first flyable step of ``tries`` ((b4, θ0_fin): the last
    point, then the start point); when it breaks a range, LIMITS_INFEASIBLE naming the limit and by
    how much that attempt missed it; otherwise the status and detail unchanged."""
    if status is PlanStatus.SOLVER_TIMEOUT or not limits.has_ranges:
        return status, detail
    for b4, theta0_final in tries:
        cert = problem.certificate(b4, theta0_final) if math.isfinite(b4 + theta0_final) else None
        if cert is None or not cert.satisfied:
            continue
        broken = ranges_broken(problem, limits, problem.segment(b4, theta0_final, 1.0), cert)
        if not broken:
            return status, detail
        return PlanStatus.LIMITS_INFEASIBLE, f"the best attempt ({detail}): {broken}"
    return status, detail
