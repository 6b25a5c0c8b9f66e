"""``auto`` plans cycles where one smooth step and three steps break the limits (QA round 3 of issue 9;
README: "``auto`` tries one step, then three steps, then cycles").

The request (Table 1, min ∫τ², θ0_fin in a window, q1 and q2 ranges): no single step exists, the three
steps leave the q1 range by 11.5°, and ``auto`` refused although ``method: multi_step`` plans one cycle
that keeps both ranges; with ``refine`` the refinement from the plan without limits failed its momentum
certificate, and ``auto`` refused again. (That certificate failed because θ0_fin ended 1e-8 outside the
window, IPOPT's bound relaxation; since the window is imposed inside, the refinement converges and its
plan keeps both ranges: the refined three-step plan answers then.)
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import AttitudeWindow, JointConfig, Limits, Method, Objective, PlanStatus

START = JointConfig(0.6716127867525259, -2.966213829875291, -3.407315569436361)
GOAL = JointConfig(-1.2666157869706616, -0.930218385912315, -3.0854619526147826)
WINDOW = AttitudeWindow(-1.4717253124720335, -1.1886416422511665)
Q1 = (-3.648449691369273, 0.35152199965951003)
Q2 = (-2.1657968323491064, -0.4020917402008843)


def _plan(method: Method, refine: bool) -> solver.PlanResult:
    return solver.plan(
        START, GOAL, duration=27.51286480946392, objective=Objective.MIN_TORQUE_SQUARED, method=method,
        limits=Limits(q1=Q1, q2=Q2), goal_attitude=WINDOW, refine=refine,
    )  # fmt: skip


def test_no_single_step_exists_and_three_steps_break_the_q1_range() -> None:
    """The premise: no single step keeps the q2 range in the window, and three steps break q1."""
    assert _plan(Method.SINGLE_STEP, False).status is PlanStatus.NO_SINGLE_STEP_SOLUTION
    result = _plan(Method.THREE_STEP, False)
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and "q1 leaves its range" in result.message


@pytest.mark.parametrize("refine", [False, True])
def test_auto_plans_the_cycles_that_keep_the_ranges(refine: bool) -> None:
    result = _plan(Method.AUTO, refine)
    assert result.status is PlanStatus.OK, result.message
    plan = result.plan
    assert plan is not None
    if refine:  # refined from the plan without limits (three steps), which keeps both ranges
        assert result.refinement is not None and result.refinement.converged
        assert [seg.kind for seg in plan.trajectory.segments] == [solver.SegmentKind.COLLOCATION]
    else:
        assert plan.method is Method.MULTI_STEP and plan.cycles >= 1
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    q1, q2 = m.theta1 - m.theta0, m.theta2 - m.theta1
    assert Q1[0] - 1e-9 <= float(np.min(q1)) and float(np.max(q1)) <= Q1[1] + 1e-9
    assert Q2[0] - 1e-9 <= float(np.min(q2)) and float(np.max(q2)) <= Q2[1] + 1e-9
    assert WINDOW.lo <= float(m.theta0[-1]) <= WINDOW.hi
    for name, want in (("theta1", GOAL.theta1), ("theta2", GOAL.theta2), ("theta0", plan.goal.theta0)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    assert plan.duration == pytest.approx(27.51286480946392, rel=1e-12)
