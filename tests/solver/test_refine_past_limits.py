"""``refine`` where the polynomial plan breaks the limits: the collocation imposes the limits itself, so
``solver.plan`` refines from the plan without limits and keeps the refined plan when it passes the dense
limit check (QA round 2 of issue 9: such requests were refused before the refinement was tried).

The request: a random request of that QA run (Table 1, 30 s, min ∫τ²) with a q1 range the stop-and-go
polynomial plan leaves by 12.59°; its refined plan without limits keeps q1 within [−66.2°, −8.1°].
"""

from __future__ import annotations

import math

import numpy as np

import solver
from solver import JointConfig, Limits, Objective, PlanStatus
from tests.paper_cases import CASES
from tests.solver.checks import assert_momentum_ivp, ok_plan
from tests.solver.independent import TABLE1, reference_coefficients

REF = reference_coefficients(TABLE1)
START = JointConfig(1.8911616113693697, 1.651570116429486, -0.5484613980143198)
GOAL = JointConfig(1.6421278733960967, 1.5015631164689154, -0.09139992516428275)
Q1 = (-4.1678107853247655, 0.2647926194818712)


def _plan(refine: bool, limits: Limits) -> solver.PlanResult:
    return solver.plan(
        START, GOAL, objective=Objective.MIN_TORQUE_SQUARED, duration=30.0, limits=limits, refine=refine
    )


def test_refine_plans_a_q1_range_that_the_polynomial_plan_breaks() -> None:
    limits = Limits(q1=Q1)
    plain = _plan(False, limits)
    assert plain.status is PlanStatus.LIMITS_INFEASIBLE and "q1 leaves its range" in plain.message
    result = _plan(True, limits)
    plan = ok_plan(result)
    assert result.refinement is not None and result.refinement.converged
    assert [seg.kind for seg in plan.trajectory.segments] == [solver.SegmentKind.COLLOCATION]
    assert "refined from the plan without limits: the polynomial plan breaks them" in result.message
    assert "q1 leaves its range" in result.message  # what the polynomial plan broke
    # q1 = θ1 − θ0 on 20001 instants, from the trajectory's own angles
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    q1 = m.theta1 - m.theta0
    assert Q1[0] <= float(np.min(q1)) and float(np.max(q1)) <= Q1[1]
    assert math.degrees(float(np.max(q1))) < math.degrees(Q1[1]) - 10.0  # well inside: −8.1° < 15.2°
    ends = plan.trajectory.evaluate(np.array([0.0, plan.duration]))
    for name, want in (("theta0", (START.theta0, GOAL.theta0)), ("theta1", (START.theta1, GOAL.theta1)),
                       ("theta2", (START.theta2, GOAL.theta2))):  # fmt: skip
        assert np.max(np.abs(getattr(ends, name) - np.asarray(want))) <= 1e-9, name
    for name in ("d_theta0", "d_theta1", "d_theta2"):  # rest to rest
        assert np.max(np.abs(getattr(ends, name))) <= 1e-9, name
    assert_momentum_ivp(plan, REF, n=801, tol=1e-5)


def test_a_refinement_that_cannot_meet_the_limits_leaves_the_refusal() -> None:
    start, goal = CASES["A"]
    limits = Limits(torque=(0.01, 0.01))  # example A needs about 0.6 N m in 10 s
    result = solver.plan(start, goal, objective=Objective.MIN_TORQUE_SQUARED, limits=limits, refine=True)
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None
    assert "the collocation from the plan without limits did not meet them either" in result.message
    assert result.refinement is not None and not result.refinement.converged
    assert result.refinement.reason and result.refinement.reason in result.message
