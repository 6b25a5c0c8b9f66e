"""solver.plan_single_step and SingleStepProblem: the paper's examples A, B, C and the refusals."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from solver import (
    Body,
    Configuration,
    EndEffectorConfig,
    InputError,
    JointConfig,
    Method,
    PlanResult,
    PlanStatus,
    SingleStepProblem,
    System,
    plan_single_step,
    plan_three_step,
    resolve_endpoints,
)
from tests.solver.checks import (
    assert_boundary_conditions,
    assert_finite_samples,
    assert_momentum_ivp,
    assert_momentum_zero,
    assert_rates_match_finite_differences,
    ok_plan,
)
from tests.solver.independent import (
    PAPER_CASES,
    TABLE1,
    deg,
    end_effector,
    paper_endpoints,
    quartic_coefficients,
    reference_coefficients,
    x_of_w,
)

SYS = System.table1()
REF = reference_coefficients(TABLE1)


def _tuple(j: JointConfig) -> tuple[float, float, float]:
    return (j.theta0, j.theta1, j.theta2)


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_paper_example_in_joint_form(name: str) -> None:
    """Paper section 4: A with b4 = −15, B with b4 = 10, C with b4 = 0 and θ0_fin = f1(1)·45° (−50.1774°).
    Each plan reaches the goal, starts and stops at rest, and its θ0(t) agrees with solve_ivp of the
    momentum equation to 1e-6 rad along the whole motion; its rates agree with finite differences."""
    case = PAPER_CASES[name]
    start, goal = paper_endpoints(name)
    if name == "C":
        assert math.degrees(goal.theta0) == pytest.approx(-50.1774, abs=1e-4)  # docs/method.md
    result = plan_single_step(SYS, start, goal, b4=case.b4, duration=10.0, samples=201)
    plan = ok_plan(result)
    assert plan.method is Method.SINGLE_STEP
    assert plan.b4 == case.b4
    assert plan.duration == pytest.approx(10.0)
    assert len(plan.samples) == 201
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(goal))
    assert_momentum_ivp(plan, REF)
    assert_momentum_zero(plan, REF)
    assert_rates_match_finite_differences(plan)
    # q2 keeps the elbow's sign (σ = −1 for B) and, for C, stays at 0
    q2 = plan.trajectory.evaluate(np.linspace(0.0, 10.0, 2001)).q2
    if name == "A":
        assert np.all(q2 > 0.0)
    elif name == "B":
        assert np.all(q2 < 0.0)
    else:
        assert np.all(q2 == 0.0)


@pytest.mark.parametrize("name", ["A", "B"])
def test_paper_example_quartic_and_certificate(name: str) -> None:
    """The plan's [b4..b0] equal the quartic (24) solved here from the boundary values of (A.3), and its
    certificate equals the extremes of x(w) (eq. 23) from a dense 1e5-point evaluation of that quartic."""
    case = PAPER_CASES[name]
    start, goal = paper_endpoints(name)
    plan = ok_plan(plan_single_step(SYS, start, goal, b4=case.b4))
    coef = quartic_coefficients(REF, start, goal.theta1, goal.theta2, goal.theta0, case.b4)
    assert np.allclose(plan.coefficients, coef, rtol=1e-9, atol=1e-9)
    w = np.linspace(start.theta1, goal.theta1, 100_001)
    x = x_of_w(REF, coef, w)
    cert = plan.certificate
    assert cert.exact and cert.satisfied
    assert cert.x_max == pytest.approx(float(x.max()), abs=1e-9)
    assert cert.x_min == pytest.approx(float(x.min()), abs=1e-9)
    assert cert.x_max >= float(x.max()) - 1e-13 and cert.x_min <= float(x.min()) + 1e-13
    assert cert.margin == pytest.approx(1.0 - max(abs(x.max()), abs(x.min())), abs=1e-9)
    # and x is cos q2 of the motion
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 1001))
    assert np.allclose(np.cos(m.q2), x_of_w(REF, coef, m.theta1), atol=1e-9)


def _ee(cfg: tuple[float, float, float, int]) -> EndEffectorConfig:
    return EndEffectorConfig(deg(cfg[0]), cfg[1], cfg[2], cfg[3])  # type: ignore[arg-type]


@pytest.mark.parametrize("name", ["A", "B"])
def test_paper_example_in_end_effector_form(name: str) -> None:
    """The paper's rounded coordinates (A: (−50°, 1.26, 1.28) → (0°, 1.28, −0.29); B: (0°, 1.32, 1.31) →
    (0°, 0.16, −0.09), σ = −1) plan with the paper's b4 and reach the goal's end-effector position."""
    case = PAPER_CASES[name]
    start, goal = _ee(case.start_ee), _ee(case.goal_ee)
    plan = ok_plan(plan_single_step(SYS, start, goal, b4=case.b4))
    s, g = resolve_endpoints(SYS, start, goal)
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, REF, _tuple(s), _tuple(g), goal_xy=(goal.x, goal.y))
    m0 = plan.trajectory.evaluate(np.array([0.0]))
    assert (float(m0.x_e[0]), float(m0.y_e[0])) == pytest.approx((start.x, start.y), abs=1e-9)
    assert_momentum_ivp(plan, REF)
    assert_rates_match_finite_differences(plan)
    assert np.all(np.sign(plan.samples.q2) == case.start_ee[3])


def test_paper_example_c_in_end_effector_form() -> None:
    """C in end-effector form: (0°, 1.86, 0) to the same radius at 45° (which rounds to the paper's (1.32,
    1.32)). q2 is near 0 (4.9°), not 0, so the locked path does not apply: θ0_fin = −40° and −50° are reached
    in one step with b4 = 0; the exact extreme f1(1)·45° by no b4 (at the midpoint w, x does not depend on
    b4 and exceeds 1 there), but by the three-step manoeuvre."""
    start = EndEffectorConfig(0.0, 1.86, 0.0, 1)
    xy = (1.86 * math.cos(deg(45.0)), 1.86 * math.sin(deg(45.0)))
    for theta0 in (-40.0, -50.0):
        goal = EndEffectorConfig(deg(theta0), *xy, 1)
        s, g = resolve_endpoints(SYS, start, goal)
        assert 0.05 < s.q2 < 0.1 and g.q2 == pytest.approx(s.q2, abs=1e-12)
        plan = ok_plan(plan_single_step(SYS, start, goal, b4=0.0))
        assert_boundary_conditions(plan, REF, _tuple(s), _tuple(g), goal_xy=xy)
        assert_momentum_ivp(plan, REF)
    extreme = REF.f1(1.0) * deg(45.0)  # Δq2 = 0, so the q2 term vanishes
    far = EndEffectorConfig(extreme, *xy, 1)
    s, g = resolve_endpoints(SYS, start, far)
    mid = 0.5 * (s.theta1 + g.theta1)
    x_mid = [x_of_w(REF, quartic_coefficients(REF, s, g.theta1, g.theta2, extreme, b4), np.array([mid]))[0]
             for b4 in (-7.0, 0.0, 7.0)]  # fmt: skip
    assert x_mid == pytest.approx([x_mid[1]] * 3, abs=1e-12) and x_mid[1] > 1.0
    problem = SingleStepProblem(SYS, s, g)
    assert not any(problem.certificate(float(b4), extreme).satisfied for b4 in np.linspace(-500, 500, 2001))
    assert plan_single_step(SYS, start, far, b4=0.0).status is PlanStatus.RESTRICTION_VIOLATED
    plan3 = ok_plan(plan_three_step(SYS, start, far))
    assert abs(plan3.goal.theta0 - extreme) <= 1e-12
    assert_boundary_conditions(plan3, REF, _tuple(s), _tuple(g), goal_xy=xy)
    assert_momentum_ivp(plan3, REF)


def test_example_c_with_the_papers_rounded_attitude_is_refused() -> None:
    """The paper's −50.18° lies 0.003° beyond the reachable extreme f1(1)·45° = −50.1774° (docs/method.md):
    the request is refused as OUTSIDE_BOUNDS with the extreme in the message; nothing is NaN, no solver
    runs."""
    start, _ = paper_endpoints("C")
    goal = JointConfig(deg(-50.18), deg(45.0), deg(45.0))
    for result in (plan_single_step(SYS, start, goal, b4=0.0), plan_three_step(SYS, start, goal)):
        assert result.status is PlanStatus.OUTSIDE_BOUNDS
        assert result.plan is None and not result.success
        assert "-50.177" in result.message
        assert math.isfinite(result.bounds.tight.lo)
        assert result.bounds.tight.lo == pytest.approx(REF.f1(1.0) * deg(45.0), abs=1e-12)


def test_example_c_at_a_non_extreme_attitude_needs_three_steps() -> None:
    """With q2 = 0 at both ends, only θ0_fin = f1(1)·Δθ1 is reachable in one step (the locked path); any other
    θ0_fin inside the bounds is refused by the single step (never OK, never NaN) and planned in three."""
    start, _ = paper_endpoints("C")
    goal = JointConfig(deg(-30.0), deg(45.0), deg(45.0))
    for b4 in (0.0, 5.0, -5.0):
        result = plan_single_step(SYS, start, goal, b4=b4)
        assert result.status in (PlanStatus.RESTRICTION_VIOLATED, PlanStatus.SINGULAR_ENDPOINT)
        assert result.plan is None
    plan = ok_plan(plan_three_step(SYS, start, goal))
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(goal))
    assert_momentum_ivp(plan, REF)


def test_locked_step_with_nonzero_b4_is_not_ok() -> None:
    """C at its extreme with b4 != 0: the quartic leaves q2 ≡ 0; a singular start cannot be left smoothly."""
    start, goal = paper_endpoints("C")
    result = plan_single_step(SYS, start, goal, b4=3.0)
    assert result.status in (PlanStatus.RESTRICTION_VIOLATED, PlanStatus.SINGULAR_ENDPOINT)


def test_elbow_sign_change_is_refused_and_three_step_joins() -> None:
    """q2: −10° → +30° has opposite signs: one step keeps σ (ELBOW_SIGN_CHANGE); three steps join them."""
    start = JointConfig(0.0, deg(50.0), deg(40.0))
    lo, hi = REF.tight(deg(30.0), deg(-10.0), deg(30.0))
    goal = JointConfig(0.3 * lo + 0.7 * hi, deg(80.0), deg(110.0))
    result = plan_single_step(SYS, start, goal, b4=0.0)
    assert result.status is PlanStatus.ELBOW_SIGN_CHANGE
    assert result.plan is None
    assert result.message.startswith(PlanStatus.ELBOW_SIGN_CHANGE.message)
    plan = ok_plan(plan_three_step(SYS, start, goal))
    assert plan.method is Method.THREE_STEP
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(goal))
    assert_momentum_ivp(plan, REF)
    q2 = plan.trajectory.evaluate(np.linspace(0, plan.duration, 2001)).q2
    assert q2.min() < 0.0 < q2.max()


def test_no_arm_rotation() -> None:
    """θ1 fixed: w = θ1 cannot parametrise a step (NO_ARM_ROTATION); the elbow-only motion turns the base by
    exactly Δθ02 (fact 3), which the three-step planner reaches."""
    start = JointConfig(0.0, deg(20.0), deg(50.0))
    d02 = REF.delta_theta02(deg(30.0), deg(100.0))
    goal = JointConfig(d02, deg(20.0), deg(120.0))
    assert plan_single_step(SYS, start, goal, b4=1.0).status is PlanStatus.NO_ARM_ROTATION
    plan = ok_plan(plan_three_step(SYS, start, goal))
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(goal))
    assert_momentum_ivp(plan, REF)
    off = JointConfig(d02 + 1e-3, deg(20.0), deg(120.0))
    assert plan_single_step(SYS, start, off, b4=1.0).status is PlanStatus.OUTSIDE_BOUNDS


def test_singular_start_is_refused() -> None:
    """q2 = 0 at the start but not held: a single smooth step cannot leave the singular configuration."""
    start = JointConfig(0.0, 0.0, 0.0)
    lo, hi = REF.tight(deg(40.0), 0.0, deg(30.0))
    goal = JointConfig(0.5 * (lo + hi), deg(40.0), deg(70.0))
    b = resolve_endpoints(SYS, start, goal)
    problem = SingleStepProblem(SYS, *b)
    assert problem.singular_start and not problem.singular_end
    for b4 in np.linspace(-30, 30, 13):
        result = plan_single_step(SYS, start, goal, b4=float(b4))
        assert result.status in (PlanStatus.RESTRICTION_VIOLATED, PlanStatus.SINGULAR_ENDPOINT)
    assert ok_plan(plan_three_step(SYS, start, goal)).method is Method.THREE_STEP


def test_restriction_violated_matches_a_dense_check() -> None:
    """Example A with b4 = 100 breaks |x| <= 1 (checked here on 1e5 points of the quartic): refused with
    RESTRICTION_VIOLATED and its certificate, no plan."""
    start, goal = paper_endpoints("A")
    coef = quartic_coefficients(REF, start, goal.theta1, goal.theta2, goal.theta0, 100.0)
    x = x_of_w(REF, coef, np.linspace(start.theta1, goal.theta1, 100_001))
    assert np.max(np.abs(x)) > 1.0
    result = plan_single_step(SYS, start, goal, b4=100.0)
    assert result.status is PlanStatus.RESTRICTION_VIOLATED
    assert result.plan is None
    assert result.certificate is not None and not result.certificate.satisfied
    assert result.certificate.x_max == pytest.approx(float(x.max()), abs=1e-8)
    assert result.certificate.x_min == pytest.approx(float(x.min()), abs=1e-8)


def test_outside_bounds_is_refused_before_anything_is_built() -> None:
    """Example A with Δθ0 = 100° > 86.03° (tight upper bound): OUTSIDE_BOUNDS, no certificate."""
    start, goal = paper_endpoints("A")
    goal = JointConfig(deg(50.0), goal.theta1, goal.theta2)
    result = plan_single_step(SYS, start, goal, b4=-15.0)
    assert result.status is PlanStatus.OUTSIDE_BOUNDS
    assert result.certificate is None and result.plan is None
    assert "upper" in result.message


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"b4": math.nan}, "b4"),
        ({"b4": math.inf}, "b4"),
        ({"b4": "1"}, "b4"),
        ({"b4": 0.0, "duration": 0.0}, "duration"),
        ({"b4": 0.0, "duration": -1.0}, "duration"),
        ({"b4": 0.0, "duration": math.nan}, "duration"),
        ({"b4": 0.0, "duration": math.inf}, "duration"),
        ({"b4": 0.0, "samples": 1}, "samples"),
        ({"b4": 0.0, "samples": 2.5}, "samples"),
        ({"b4": 0.0, "samples": True}, "samples"),
        ({"b4": 0.0, "samples": 10**7}, "samples"),
    ],
)
def test_bad_arguments(kwargs: dict[str, Any], field: str) -> None:
    """Non-finite b4 or duration, duration <= 0, bad sample counts: InputError naming the argument."""
    start, goal = paper_endpoints("A")
    with pytest.raises(InputError) as info:
        plan_single_step(SYS, start, goal, **kwargs)
    assert info.value.field == field
    with pytest.raises(InputError):
        if field != "b4":
            plan_three_step(SYS, start, goal, **{k: v for k, v in kwargs.items() if k != "b4"})
        else:
            raise InputError("b4", None, "three-step has no b4")


def test_unreachable_goal_is_an_input_error() -> None:
    """An end-effector goal outside the annulus: InputError code 'unreachable_pose', field 'goal'."""
    start, _ = paper_endpoints("A")
    planners: list[Callable[[Configuration], PlanResult]] = [
        lambda g: plan_single_step(SYS, start, g, b4=0.0),
        lambda g: plan_three_step(SYS, start, g),
    ]
    for planner in planners:
        with pytest.raises(InputError) as info:
            planner(EndEffectorConfig(0.0, 2.0, 0.5, 1))
        assert info.value.code == "unreachable_pose" and info.value.field == "goal"


def test_x_affine_is_affine() -> None:
    """docs/method.md fact 1: x(w) = A b4 + B θ0_fin + C; checked against the quartic solved here."""
    start, goal = paper_endpoints("B")
    problem = SingleStepProblem(SYS, *resolve_endpoints(SYS, start, goal))
    omega = np.linspace(0.0, goal.theta1 - start.theta1, 50)
    a, b, c = problem.x_affine(omega)
    for b4, th in [(10.0, 0.0), (-3.0, 0.2), (40.0, -0.5)]:
        coef = quartic_coefficients(REF, start, goal.theta1, goal.theta2, th, b4)
        assert np.allclose(a * b4 + b * th + c, x_of_w(REF, coef, start.theta1 + omega), atol=1e-9)


def test_durations_scale_the_same_path() -> None:
    """Paper section 4: the duration does not change the path; samples at the same fraction of T coincide."""
    start, goal = paper_endpoints("A")
    p10 = ok_plan(plan_single_step(SYS, start, goal, b4=-15.0, duration=10.0, samples=101))
    p3 = ok_plan(plan_single_step(SYS, start, goal, b4=-15.0, duration=3.0, samples=101))
    for name in ("theta0", "theta1", "theta2", "x_e", "y_e"):
        assert np.allclose(getattr(p10.samples, name), getattr(p3.samples, name), atol=1e-12)


def test_a_system_with_l2_zero_is_refused() -> None:
    """l2 = 0 (link 2's CM at joint 2) gives α3 = 0 (A.2), so x = (v − α1)/(2 α3) of eq. (23) is
    undefined: System refuses it, naming the field and the rule, before any planner can divide by it."""
    params = ((400.0, 66.67, 1.0, 0.0), (40.0, 3.33, 0.5, 0.5), (30.0, 2.5, 0.0, 0.5))
    assert reference_coefficients(params).alpha3 == 0.0
    with pytest.raises(InputError) as err:
        System(tuple(Body(*p) for p in params))  # type: ignore[arg-type]
    assert err.value.field == "bodies[2].l"
    assert "α3" in err.value.rule


def test_folded_arm_held_at_pi() -> None:
    """Paper section 4 (end of C): the method also covers q2 ≡ 180° (arm folded) with b4 = 0; the only
    reachable θ0_fin is θ0_in + f1(−1) Δθ1. Angles are compared modulo 2π (q2 = ±π is one configuration)."""
    d_theta1 = 0.7
    start = JointConfig(0.1, 0.2, 0.2 + math.pi)
    goal = JointConfig(0.1 + REF.f1(-1.0) * d_theta1, 0.2 + d_theta1, 0.2 + d_theta1 + math.pi)
    plan = ok_plan(plan_single_step(SYS, start, goal, b4=0.0))
    dense = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 2001))
    assert np.allclose(np.cos(dense.q2), -1.0, atol=1e-15)
    assert np.all(np.isfinite(dense.tau2))
    end = plan.trajectory.evaluate(np.array([plan.duration]))
    assert float(end.theta0[0]) == pytest.approx(goal.theta0, abs=1e-12)
    assert float(end.theta1[0]) == pytest.approx(goal.theta1, abs=1e-12)
    assert math.remainder(float(end.theta2[0]) - goal.theta2, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
    xy = (float(end.x_e[0]), float(end.y_e[0]))
    assert xy == pytest.approx(end_effector(REF, goal.theta0, goal.theta1, goal.theta2), abs=1e-12)
    assert_momentum_ivp(plan, REF)
    off = JointConfig(goal.theta0 + 0.05, goal.theta1, goal.theta2)
    assert plan_single_step(SYS, start, off, b4=0.0).status is not PlanStatus.OK


def test_trajectory_evaluation_outside_and_empty() -> None:
    """Instants before 0 or after T hold the end states at rest; an empty array of instants gives an empty
    motion (not an exception)."""
    start, goal = paper_endpoints("A")
    plan = ok_plan(plan_single_step(SYS, start, goal, b4=-15.0))
    m = plan.trajectory.evaluate(np.array([-1.0, plan.duration + 1.0]))
    assert m.theta0 == pytest.approx([start.theta0, goal.theta0], abs=1e-9)
    assert np.all(m.d_theta1 == 0.0)
    empty = plan.trajectory.evaluate(np.array([], dtype=float))
    assert len(empty) == 0
