"""``refine`` where the polynomial plan breaks the limits: the collocation imposes the limits itself, so
``solver.plan`` refines from the plan without limits and keeps the refined plan when it passes the dense
limit check (QA round 2 of issue 9: such requests were refused before the refinement was tried).

The request: a random request of that QA run (Table 1, 30 s, min ∫τ²) with a q1 range the stop-and-go
polynomial plan leaves by 12.59°; its refined plan without limits keeps q1 within [−66.2°, −8.1°] and
peaks at 0.618 N m, so a lower q1 bound of −50° or a torque limit of 0.5 N m binds in the collocation.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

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
    assert "the refinement started from the plan without limits" in result.message
    assert "as the polynomial plan breaks them: q1 leaves its range" in result.message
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
    assert "refine: the refinement from the plan without limits gave no plan within them" in result.message
    assert result.refinement is not None and not result.refinement.converged
    assert result.refinement.reason
    # the note gives the reason without the generic lead, which names every kind of limit (the HTTP
    # refusal's culprit fields are read from the message)
    assert result.message.count(PlanStatus.LIMITS_INFEASIBLE.message) == 1


@pytest.mark.parametrize(
    ("limits", "binding"),
    [
        (Limits(q1=(math.radians(-50.0), Q1[1])), "q1"),
        (Limits(torque=(0.5, 0.5)), "torque"),
    ],
)
def test_the_collocation_imposes_a_binding_limit(limits: Limits, binding: str) -> None:
    """Limits that the refined plan without limits breaks (q1 down to −66.2°, 0.618 N m): the refined
    plan keeps them, at the limit, on 20001 instants."""
    plan = ok_plan(_plan(True, limits))
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    if binding == "q1":
        assert limits.q1 is not None
        q1 = m.theta1 - m.theta0
        assert limits.q1[0] <= float(np.min(q1)) <= limits.q1[0] + math.radians(0.1)  # held at its bound
        assert float(np.max(q1)) <= limits.q1[1]
    else:
        top = max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
        assert 0.49 <= top <= 0.5 * (1.0 + 1e-6)
    assert_momentum_ivp(plan, REF, n=801, tol=1e-5)


def test_a_single_step_refined_under_a_torque_limit_its_polynomial_plan_breaks() -> None:
    """Example A (10 s, min ∫τ²): the paper family's single step peaks at 4.47 N m, its refinement at
    3.61 N m; under |τ| <= 3.4 N m both break the limit, and the collocation keeps it."""
    start, goal = CASES["A"]
    limits = Limits(torque=(3.4, 3.4))
    plain = solver.plan(start, goal, objective=Objective.MIN_TORQUE_SQUARED, limits=limits)
    assert plain.status is PlanStatus.LIMITS_INFEASIBLE
    result = solver.plan(start, goal, objective=Objective.MIN_TORQUE_SQUARED, limits=limits, refine=True)
    plan = ok_plan(result)
    assert plan.method is solver.Method.SINGLE_STEP
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert 3.39 <= float(np.max(np.abs(m.tau1))) <= 3.4 * (1.0 + 1e-6)
    assert float(np.max(np.abs(m.tau2))) <= 3.4 * (1.0 + 1e-6)


@pytest.mark.parametrize("budget_s", [0.001, 0.005, 0.01, 0.02])
def test_a_deadline_during_the_refinement_answers_solver_timeout(budget_s: float) -> None:
    """The request's deadline passing at any stage (the polynomial plan, the plan without limits, the
    collocation) answers SOLVER_TIMEOUT, never a bare refusal (review of 41184f4)."""
    limits = Limits(q1=Q1)
    settings = solver.SolverSettings(deadline=time.monotonic() + budget_s)
    result = solver.plan(START, GOAL, objective=Objective.MIN_TORQUE_SQUARED, duration=30.0, limits=limits,
                         refine=True, settings=settings)  # fmt: skip
    assert result.status is PlanStatus.SOLVER_TIMEOUT, result.message
