"""What follows a single-step solve that failed or whose optimum the exact certificate refuses: a step
of the exact b4 interval instead, or a refusal that names the limit the best attempt missed."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from scipy.optimize import minimize_scalar

from solver.certificate import Certificate
from solver.joint_limits import limit_margins
from solver.nlp import expired
from solver.nlp_step import ranges_broken
from solver.objectives import criterion
from solver.problem import AttitudeWindow, Limits, Objective
from solver.result import PlanStatus, SolverStats
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem

__all__ = ["BISECTIONS", "INSIDE", "LIMIT_SCAN", "into_exact_interval", "range_miss", "scalar_search"]


#: b4 values of the exact interval scanned for the limits when the plain search's b4 breaks one (the
#: search then runs between the neighbours of the best scanned b4 that keeps them).
LIMIT_SCAN = 41
#: Bisections for the edge of a binding limit between a kept b4 and the search's optimum.
BISECTIONS = 40
#: The limits are kept this much (relative) inside the torque and rate limits, so that the planner's
#: check (which allows 1e-6) passes with room rather than on its tolerance.
INSIDE = 1e-6


def scalar_search(
    problem: SingleStepProblem,
    objective: Objective,
    window: AttitudeWindow | None,
    duration: float,
    limits: Limits,
    stats: SolverStats,
    deadline: float | None = None,
) -> tuple[float, float, Certificate, SolverStats] | None:
    """With θ0_fin fixed the feasible b4 form the exact interval (docs/method.md fact 1): when IPOPT
    gives up on such a problem, a bounded scalar search of the dense cost over that interval (5% inside
    its ends) answers instead: (b4, duration, certificate, statistics); None when θ0_fin is free, there
    is no interval, the search finds no step within the limits or ``deadline`` passes. The cost of
    ``min_time`` is the step's shortest duration under the limits.

    Under limits (torque, rate, joint ranges, keep-out disc) the answer keeps them: when the plain
    search's b4 breaks one, the best of :data:`LIMIT_SCAN` scanned b4 that keep them (else the b4 of
    the least excess, found by a second bounded search, if it keeps them) starts a search between its
    scan neighbours (the whole interval for the least excess), and a bisection between the two finds a
    binding limit's edge when that search's optimum breaks one."""
    theta0_final = problem.goal.theta0
    interval = problem.exact_b4_interval(theta0_final) if window is None else None
    if interval is None or not (math.isfinite(interval.lo) and math.isfinite(interval.hi)):
        return None
    crit = criterion(objective)
    pad = 0.05 * (interval.hi - interval.lo)
    lo, hi = interval.lo + pad, interval.hi - pad
    inside = Limits(
        torque=None if limits.torque is None else _scaled(limits.torque, 1.0 - INSIDE),
        joint_rate=None if limits.joint_rate is None else _scaled(limits.joint_rate, 1.0 - INSIDE),
        q1=limits.q1, q2=limits.q2, keep_out_radius=limits.keep_out_radius,
    )  # fmt: skip
    evaluations = 0

    def step(b4: float) -> Trajectory:
        nonlocal evaluations
        evaluations += 1
        return Trajectory((problem.segment(b4, theta0_final, duration),))

    def cost(b4: float) -> float:
        trajectory = step(b4)
        if objective is Objective.MIN_TIME:
            value = trajectory.shortest_duration(limits.torque, limits.joint_rate)
        else:
            value = crit.dense_cost(trajectory, limits)
        return value if math.isfinite(value) else math.inf

    def excess(b4: float) -> float:
        """The largest excess over the limits (relative for torques and rates, rad or m for the
        ranges; <= 0 within them), inf for a step that breaks the exact certificate."""
        trajectory = step(b4)
        cert = problem.certificate(b4, theta0_final)
        if not cert.satisfied:
            return math.inf
        over = [-math.inf]
        if objective is not Objective.MIN_TIME:  # (min_time keeps the torque and rate limits by its duration)
            peaks = trajectory.peaks()
            for limit, peak in ((inside.torque, peaks[0]), (inside.joint_rate, peaks[1])):
                if limit is not None:
                    over += [peak[j] / limit[j] - 1.0 for j in range(2)]
        if limits.has_ranges:
            margins = limit_margins(problem.system, limits, trajectory, cert)
            over += [-m for m in (margins.q1, margins.q2, margins.keep_out) if m is not None]
        value = max(over)
        return value if math.isfinite(value) else math.inf

    def keeps(b4: float) -> bool:
        return excess(b4) <= 0.0

    def search(a: float, b: float, f: Callable[[float], float] = cost) -> float:
        tol = 1e-9 * max(1.0, interval.hi - interval.lo)
        found = minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": tol, "maxiter": 80})
        return float(found.x)

    limited = limits.has_ranges or (objective is not Objective.MIN_TIME and limits != Limits())
    b4 = search(lo, hi)
    if limited and not keeps(b4):
        found = _kept_start(lo, hi, cost, keeps, deadline)
        if found is None:
            least = search(lo, hi, excess)
            if expired(deadline) or not keeps(least):
                return None
            found = (least, lo, hi)  # then the edge towards the plain optimum, by bisection
        start, a, b = found
        best = b4 if (a, b) == (lo, hi) else search(a, b)
        if not keeps(best):  # the limit's edge, between the kept start and the search's b4
            kept, out = start, best
            for _ in range(BISECTIONS):
                mid = 0.5 * (kept + out)
                kept, out = (mid, out) if keeps(mid) else (kept, mid)
            best = kept
        b4 = best if cost(best) <= cost(start) else start
    value = cost(b4)
    cert = problem.certificate(b4, theta0_final)
    if not (cert.satisfied and math.isfinite(value)) or expired(deadline):
        return None
    final_duration = duration
    if objective is Objective.MIN_TIME:
        final_duration = step(b4).shortest_duration(limits.torque, limits.joint_rate)
    searched = SolverStats(
        "bounded_scalar", f"after IPOPT {stats.status}", evaluations, stats.solve_time, value
    )
    return b4, final_duration, cert, searched


def _scaled(pair: tuple[float, float], factor: float) -> tuple[float, float]:
    return pair[0] * factor, pair[1] * factor


def _kept_start(
    lo: float,
    hi: float,
    cost: Callable[[float], float],
    keeps: Callable[[float], bool],
    deadline: float | None,
) -> tuple[float, float, float] | None:
    """(b4, a, b): the best of LIMIT_SCAN b4 in [lo, hi] that keep the limits and its neighbours on
    that grid; None when none does or ``deadline`` passes."""
    grid = np.linspace(lo, hi, LIMIT_SCAN).tolist()
    kept = []
    for i, b4 in enumerate(grid):
        if expired(deadline):
            return None
        if keeps(b4):
            kept.append((cost(b4), i))
    if not kept:
        return None
    i = min(kept)[1]
    return grid[i], grid[max(i - 1, 0)], grid[min(i + 1, LIMIT_SCAN - 1)]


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
