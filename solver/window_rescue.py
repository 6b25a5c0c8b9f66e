"""What follows a single-step solve with θ0_fin free in a window that IPOPT gave up on: the same request
with θ0_fin fixed at a few attitudes of the window (each with the exact b4 interval, its box and its own
rescue, :func:`solver.step_rescue.scalar_search`), the best of those that plan.

A request of QA round 3 of issue 9 (a tiny θ1 travel, so b4 near −6e5): IPOPT gave up on the window's
NLP (``Search_Direction_Becomes_Too_Small``) although a step to an attitude of the window kept every
limit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

from solver.bounds import Interval
from solver.certificate import Certificate
from solver.kinematics import JointConfig
from solver.nlp import expired
from solver.nlp_step import ranges_broken
from solver.objectives import criterion
from solver.problem import Limits, Objective
from solver.result import PlanStatus
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem

if TYPE_CHECKING:
    from solver.optimise import OptimiseOutcome

__all__ = ["ATTITUDES", "at_fixed_attitudes", "step_keeps"]

#: Attitudes of the window tried, evenly inside it (midpoints of as many equal parts).
ATTITUDES = 7

#: ``solve(problem, b4_range)``: the fixed-attitude optimisation of ``problem`` (its goal's θ0 fixed)
#: started at the middle of its exact b4 interval ``b4_range``.
FixedSolve = Callable[[SingleStepProblem, Interval], "OptimiseOutcome"]


def at_fixed_attitudes(
    problem: SingleStepProblem,
    lo: float,
    hi: float,
    solve: FixedSolve,
    *,
    objective: Objective,
    limits: Limits,
    duration: float,
    deadline: float | None,
) -> OptimiseOutcome | None:
    """The best fixed-attitude outcome (by ``objective``'s dense cost; ``min_time``: the duration) over
    :data:`ATTITUDES` attitudes evenly inside [``lo``, ``hi``] (the window within the reachable
    θ0_fin range) whose plans keep the limits; None when the range is not finite or none does. The best of
    these attitudes: a step that may be flown, not the window's optimum."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi < lo:
        return None
    crit = criterion(objective)
    best: tuple[float, OptimiseOutcome] | None = None
    goal = problem.goal
    for i in range(ATTITUDES):
        if expired(deadline):
            break
        theta = lo + (hi - lo) * (i + 0.5) / ATTITUDES
        fixed = SingleStepProblem(
            problem.system, problem.start, JointConfig(theta, goal.theta1, goal.theta2), problem.band, limits
        )
        interval = fixed.exact_b4_interval(theta)
        if interval is None or not (math.isfinite(interval.lo) and math.isfinite(interval.hi)):
            continue
        outcome = solve(fixed, interval)
        if outcome.status is not PlanStatus.OK:
            continue
        cert = outcome.certificate
        if cert is None or not step_keeps(
            fixed, limits, outcome.b4, outcome.theta0_final, outcome.duration, cert
        ):
            continue  # the planner's last gate would refuse it
        step = Trajectory((fixed.segment(outcome.b4, outcome.theta0_final, outcome.duration),))
        cost = outcome.duration if objective is Objective.MIN_TIME else crit.dense_cost(step, limits)
        if best is None or cost < best[0]:
            best = (cost, outcome)
    return None if best is None else best[1]


def step_keeps(
    problem: SingleStepProblem,
    limits: Limits,
    b4: float,
    theta0_final: float,
    duration: float,
    cert: Certificate,
) -> bool:
    """True when the step (b4, θ0_fin) of ``problem`` flown in ``duration`` [s] keeps the torque and rate
    ``limits`` (its peaks) and the joint ranges and the disc (``cert``; q1 densely), as the planner's
    last gate (:func:`solver.plan_limits.enforce_limits`) checks them."""
    segment = problem.segment(b4, theta0_final, duration)
    if limits.broken_by(*Trajectory((segment,)).peaks()):
        return False
    return not ranges_broken(problem, limits, segment, cert)
