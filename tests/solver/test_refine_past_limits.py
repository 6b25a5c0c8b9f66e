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


#: QA round 3: a random system and request whose q2 range narrows the tight bounds past its Δθ0, so no
#: three-step plan keeps it (refused before any solve); the refined three-step plan without limits does.
SYSTEM3 = solver.System(
    (
        solver.Body(317.80649793080124, 193.60547573266874, 0.5444295435660478, 0.0),
        solver.Body(52.19729012076836, 1.797292111362534, 0.6367617327479127, 0.7916491319653639),
        solver.Body(23.240323173260506, 4.305434708320972, 0.4025289733419869, 0.6453459482178572),
    )
)
START3 = JointConfig(-0.6713126613360565, 0.6626243775471496, -1.1292211271304076)
GOAL3 = JointConfig(-0.6508645475049941, 0.5553199470068204, -0.6276833876198247)
Q2_3 = (-1.8403530246247166, -0.6987189879069875)


def test_refine_plans_limits_that_narrow_the_bounds_past_the_request() -> None:
    limits = Limits(q2=Q2_3, keep_out_radius=1.4269824538485631)

    def plan(refine: bool) -> solver.PlanResult:
        return solver.plan(
            START3, GOAL3, system=SYSTEM3, duration=12.506421524466624, method=solver.Method.THREE_STEP,
            objective=Objective.MIN_TORQUE_SQUARED, limits=limits, refine=refine,
        )  # fmt: skip

    plain = plan(False)
    assert plain.status is PlanStatus.LIMITS_INFEASIBLE and "narrow the tight bounds" in plain.message
    result = plan(True)
    plan3 = ok_plan(result)
    assert result.refinement is not None and result.refinement.converged
    assert plan3.method is solver.Method.THREE_STEP
    assert [seg.kind for seg in plan3.trajectory.segments] == [solver.SegmentKind.COLLOCATION]
    assert "the refinement started from the plan without limits" in result.message
    m = plan3.trajectory.evaluate(np.linspace(0.0, plan3.duration, 20001))
    q2 = m.theta2 - m.theta1
    assert Q2_3[0] <= float(np.min(q2)) and float(np.max(q2)) <= Q2_3[1]
    (_, b1, b2) = SYSTEM3.bodies
    l1, l2 = b1.l + b1.r, b2.l + b2.r  # the end effector's distance from the base CM (joint 1 is there)
    reach = np.hypot(
        l1 * np.cos(m.theta1) + l2 * np.cos(m.theta2), l1 * np.sin(m.theta1) + l2 * np.sin(m.theta2)
    )
    assert min(l1, float(np.min(reach))) >= 1.4269824538485631
    ends = plan3.trajectory.evaluate(np.array([0.0, plan3.duration]))
    for name, want in (("theta0", (START3.theta0, GOAL3.theta0)), ("theta1", (START3.theta1, GOAL3.theta1)),
                       ("theta2", (START3.theta2, GOAL3.theta2))):  # fmt: skip
        assert np.max(np.abs(getattr(ends, name) - np.asarray(want))) <= 1e-9, name


def test_auto_refines_past_limits_that_narrow_the_bounds_where_cycles_cannot_help() -> None:
    """QA round 3, Table 1: the q2 range narrows the tight bounds past the request; ``auto`` tried the
    cycles (whose final approach would turn θ1 by −189.9° > max_sweep) and refused, while the same
    request with ``method: three_step`` is refined from the plan without limits into one that keeps
    them: ``auto`` now does the same."""
    start = JointConfig(-1.799318360951398, 0.3717837210154724, 3.1171415046202653)
    goal = JointConfig(-0.4868987164357279, -2.942005831612328, -2.3346344253996913)
    q2 = (0.5616947159438929, 2.759938047712802)
    rate = (0.602667151136, 0.612653984256874)
    limits = Limits(joint_rate=rate, q2=q2)
    result = solver.plan(
        start, goal, duration=26.823537748990677, objective=Objective.MIN_TORQUE_SQUARED, limits=limits,
        refine=True,
    )  # fmt: skip
    plan = ok_plan(result)
    assert result.refinement is not None and result.refinement.converged
    assert [seg.kind for seg in plan.trajectory.segments] == [solver.SegmentKind.COLLOCATION]
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    q2_path = m.theta2 - m.theta1
    assert q2[0] <= float(np.min(q2_path)) and float(np.max(q2_path)) <= q2[1]
    assert float(np.max(np.abs(m.d_q1))) <= rate[0] * (1 + 1e-6)
    assert float(np.max(np.abs(m.d_q2))) <= rate[1] * (1 + 1e-6)
    for name, want in (("theta0", goal.theta0), ("theta1", goal.theta1), ("theta2", goal.theta2)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    plain = solver.plan(start, goal, duration=26.823537748990677, objective=Objective.MIN_TORQUE_SQUARED,
                        limits=limits)  # fmt: skip
    assert plain.status is PlanStatus.OUTSIDE_BOUNDS and "cycles cannot help" in plain.message


def test_refine_plans_where_the_solver_gives_up_under_the_limits() -> None:
    """QA round 3, Table 1, ``single_step`` min ∫τ² with θ0_fin in a window and torque, rate and q1
    limits: IPOPT gave up under them (``solver_failed``); the step refined from the plan without
    limits keeps them all."""
    start = JointConfig(1.030051923980431, -2.08584331650629, 0.38471517929450716)
    goal = JointConfig(-0.4306080736214981, 0.14909386589367113, 1.0991460298552738)
    window = solver.AttitudeWindow(-0.7600050385225734, math.inf)
    torque, rate = (0.16715654931929924, 0.17069289310217087), (0.16551537224659407, 0.14308736984372467)
    q1 = (-3.1354965679587234, 0.6233700672870428)
    limits = Limits(torque=torque, joint_rate=rate, q1=q1)

    def plan(refine: bool) -> solver.PlanResult:
        return solver.plan(
            start, goal, duration=49.80679752189786, objective=Objective.MIN_TORQUE_SQUARED, limits=limits,
            method=solver.Method.SINGLE_STEP, goal_attitude=window, refine=refine,
        )  # fmt: skip

    assert plan(False).status is PlanStatus.SOLVER_FAILED
    result = plan(True)
    refined = ok_plan(result)
    assert result.refinement is not None and result.refinement.converged
    assert "as the polynomial plan failed under them: the numerical solver failed" in result.message
    m = refined.trajectory.evaluate(np.linspace(0.0, refined.duration, 20001))
    assert window.lo <= float(m.theta0[-1])
    q1_path = m.theta1 - m.theta0
    assert q1[0] <= float(np.min(q1_path)) and float(np.max(q1_path)) <= q1[1]
    for values, limit in ((m.tau1, torque[0]), (m.tau2, torque[1]), (m.d_q1, rate[0]), (m.d_q2, rate[1])):
        assert float(np.max(np.abs(values))) <= limit * (1 + 1e-6)
    for name, want in (("theta1", goal.theta1), ("theta2", goal.theta2), ("theta0", refined.goal.theta0)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
