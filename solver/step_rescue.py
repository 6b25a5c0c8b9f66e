"""What follows a single-step solve that failed or whose optimum the exact certificate refuses: a step
of the exact b4 interval instead, or a refusal that names the limit the best attempt missed."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import minimize_scalar

from solver.certificate import Certificate
from solver.nlp_step import ranges_broken
from solver.objectives import criterion
from solver.problem import AttitudeWindow, Limits, Objective
from solver.result import PlanStatus, SolverStats
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem

__all__ = ["BISECTIONS", "LIMIT_SCAN", "into_exact_interval", "range_miss", "scalar_search"]


#: b4 values of the exact interval scanned for the limits before the bounded search (which then runs
#: between the neighbours of the best scanned b4 that keeps them).
LIMIT_SCAN = 41
#: Bisections for the edge of a binding limit between a kept scan point and the search's optimum.
BISECTIONS = 40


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
    is no interval or the search fails. The cost of ``min_time`` is the step's shortest duration under
    the limits. Under limits (torque, rate, joint ranges, keep-out disc) the search keeps to them: it
    runs between the neighbours of the best of :data:`LIMIT_SCAN` scanned b4 that keep every limit (and
    bisects for a binding limit's edge when its optimum breaks one), and answers None when none does
    (the planner then refuses with IPOPT's status)."""
    theta0_final = problem.goal.theta0
    interval = problem.exact_b4_interval(theta0_final) if window is None else None
    if interval is None or not (math.isfinite(interval.lo) and math.isfinite(interval.hi)):
        return None
    crit = criterion(objective)
    pad = 0.05 * (interval.hi - interval.lo)
    lo, hi = interval.lo + pad, interval.hi - pad

    def step(b4: float) -> Trajectory:
        return Trajectory((problem.segment(b4, theta0_final, duration),))

    def cost(b4: float) -> float:
        trajectory = step(b4)
        if objective is Objective.MIN_TIME:
            value = trajectory.shortest_duration(limits.torque, limits.joint_rate)
        else:
            value = crit.dense_cost(trajectory, limits)
        return value if math.isfinite(value) else math.inf

    def keeps(b4: float) -> bool:  # every limit of the request, as the planner's last gate checks them
        trajectory = step(b4)
        if objective is not Objective.MIN_TIME and limits.broken_by(*trajectory.peaks()):
            return False  # (min_time keeps the torque and rate limits by its duration)
        cert = problem.certificate(b4, theta0_final)
        return cert.satisfied and not ranges_broken(problem, limits, trajectory.segments[0], cert)

    limited = limits.has_ranges or (objective is not Objective.MIN_TIME and limits != Limits())
    fallback = None
    if limited:
        grid = np.linspace(lo, hi, LIMIT_SCAN)
        kept = [(cost(b4), i) for i, b4 in enumerate(grid.tolist()) if keeps(b4)]
        if not kept:
            return None
        i = min(kept)[1]
        fallback = float(grid[i])
        lo, hi = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, LIMIT_SCAN - 1)])
    tol = 1e-9 * max(1.0, interval.hi - interval.lo)
    found = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": tol, "maxiter": 80})
    b4, value = float(found.x), float(found.fun)
    if fallback is not None:
        if not keeps(b4):  # the limit's edge, between the kept scan point and the search's b4
            inside, outside = fallback, b4
            for _ in range(BISECTIONS):
                mid = 0.5 * (inside + outside)
                inside, outside = (mid, outside) if keeps(mid) else (inside, mid)
            b4, value = inside, cost(inside)
        if value > cost(fallback):
            b4, value = fallback, cost(fallback)
    cert = problem.certificate(b4, theta0_final)
    if not (cert.satisfied and math.isfinite(value)):
        return None
    final_duration = duration
    if objective is Objective.MIN_TIME:
        final_duration = step(b4).shortest_duration(limits.torque, limits.joint_rate)
    evaluations = int(found.nfev) + (LIMIT_SCAN if limited else 0)  # (bisections not counted)
    searched = SolverStats(
        "bounded_scalar", f"after IPOPT {stats.status}", evaluations, stats.solve_time, value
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
