"""solver.plan_three_step: reaching every Δθ0 in the tight bounds, including their ends
(docs/method.md fact 4)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver import (
    JointConfig,
    Method,
    PlanStatus,
    SingleStepProblem,
    System,
    base_rotation_bounds,
    plan_single_step,
    plan_three_step,
    resolve_endpoints,
)
from solver.segments import SegmentKind
from tests.solver.checks import (
    assert_boundary_conditions,
    assert_finite_samples,
    assert_momentum_ivp,
    assert_momentum_zero,
    assert_rates_match_finite_differences,
    ok_plan,
)
from tests.solver.independent import TABLE1, b4_interval_on_grid, deg, paper_endpoints, reference_coefficients

SYS = System.table1()
REF = reference_coefficients(TABLE1)
START_A, GOAL_A = paper_endpoints("A")
#: Example A's tight bounds on Δθ0, from fact 4 written out in the test's reference.
TIGHT_A = REF.tight(GOAL_A.theta1 - START_A.theta1, deg(30.0), deg(90.0))


def _goal_a(theta0: float) -> JointConfig:
    return JointConfig(theta0, GOAL_A.theta1, GOAL_A.theta2)


def _tuple(j: JointConfig) -> tuple[float, float, float]:
    return (j.theta0, j.theta1, j.theta2)


def test_example_a_tight_bounds() -> None:
    """The tight bounds of example A are (13.647°, 86.026°), inside the paper's (8.9°, 91.8°)."""
    assert math.degrees(TIGHT_A[0]) == pytest.approx(13.647, abs=1e-3)
    assert math.degrees(TIGHT_A[1]) == pytest.approx(86.026, abs=1e-3)


def test_a_base_rotation_no_single_step_reaches_is_reached_in_three() -> None:
    """Example A's endpoints with θ0_fin = −30° (Δθ0 = 20°, inside the tight bounds): a scan of b4 over
    [−5000, 5000] finds no step with a satisfied certificate (and on a 4001-point w grid the b4 intervals
    that keep |x| <= 1 have an empty intersection, which proves no b4 exists); three steps reach it
    exactly."""
    theta0_fin = deg(-30.0)
    assert TIGHT_A[0] < theta0_fin - START_A.theta0 < TIGHT_A[1]
    s, g = resolve_endpoints(SYS, START_A, _goal_a(theta0_fin))
    problem = SingleStepProblem(SYS, s, g)
    scan = np.concatenate([np.linspace(-5000.0, 5000.0, 10001), np.linspace(-100.0, 100.0, 4001)])
    assert not any(problem.certificate(float(b4), theta0_fin).satisfied for b4 in scan)
    lo, hi = b4_interval_on_grid(REF, START_A, GOAL_A.theta1, GOAL_A.theta2, theta0_fin)
    assert lo > hi
    for b4 in (-15.0, 0.0, 30.0):
        assert (
            plan_single_step(SYS, START_A, _goal_a(theta0_fin), b4=b4).status
            is PlanStatus.RESTRICTION_VIOLATED
        )
    plan = ok_plan(plan_three_step(SYS, START_A, _goal_a(theta0_fin)))
    assert plan.method is Method.THREE_STEP
    assert abs(plan.goal.theta0 - theta0_fin) <= 1e-12
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, REF, _tuple(START_A), _tuple(_goal_a(theta0_fin)))
    assert_momentum_ivp(plan, REF)
    assert_momentum_zero(plan, REF)
    assert_rates_match_finite_differences(plan)


def test_a_single_step_does_reach_a_middle_attitude() -> None:
    """Contrast: for θ0_fin = 0 (the paper's request) the b4 interval on the grid is non-empty, holds −15."""
    lo, hi = b4_interval_on_grid(REF, START_A, GOAL_A.theta1, GOAL_A.theta2, 0.0)
    assert lo < -15.0 < hi


@pytest.mark.parametrize("end", ["lo", "hi"])
def test_the_tight_bounds_are_attained(end: str) -> None:
    """Planning at tight.lo and tight.hi exactly gives a plan whose final θ0 is that extreme; the middle step
    holds q2 at π (lower end) or 0 (upper end, Δθ1 < 0), the paper's fully folded / stretched arm."""
    d = TIGHT_A[0] if end == "lo" else TIGHT_A[1]
    goal = _goal_a(START_A.theta0 + d)
    result = plan_three_step(SYS, START_A, goal)
    plan = ok_plan(result)
    assert result.bounds.tight.lo == pytest.approx(TIGHT_A[0], abs=1e-12)
    assert result.bounds.tight.hi == pytest.approx(TIGHT_A[1], abs=1e-12)
    final = plan.trajectory.evaluate(np.array([plan.duration]))
    assert abs(float(final.theta0[0]) - goal.theta0) <= 1e-12
    assert abs(plan.goal.theta0 - goal.theta0) <= 1e-12
    assert_boundary_conditions(plan, REF, _tuple(START_A), _tuple(goal))
    assert_momentum_ivp(plan, REF)
    kinds = [seg.kind for seg in plan.trajectory.segments]
    assert kinds == [SegmentKind.ELBOW, SegmentKind.LOCKED_ELBOW, SegmentKind.ELBOW]
    t_mid = plan.trajectory.starts[1] + 0.5 * plan.trajectory.segments[1].duration
    q2_mid = float(plan.trajectory.evaluate(np.array([t_mid])).q2[0])
    # acos near ±1 turns a rounding error of c* into ~1e-8 rad of q2*; the base rotation is exact regardless
    assert abs(q2_mid) == pytest.approx(math.pi if end == "lo" else 0.0, abs=1e-7)


@pytest.mark.parametrize("end", ["lo", "hi"])
def test_just_beyond_the_tight_bounds_is_refused(end: str) -> None:
    """1e-6 rad beyond an extreme: OUTSIDE_BOUNDS, no plan."""
    d = TIGHT_A[0] - 1e-6 if end == "lo" else TIGHT_A[1] + 1e-6
    result = plan_three_step(SYS, START_A, _goal_a(START_A.theta0 + d))
    assert result.status is PlanStatus.OUTSIDE_BOUNDS and result.plan is None


@pytest.mark.parametrize("name", ["A", "B", "C"])
@pytest.mark.parametrize("fraction", [0.0, 0.1, 0.5, 0.93, 1.0])
def test_every_fraction_of_the_bounds_is_reached(name: str, fraction: float) -> None:
    """For the paper's three endpoint pairs, θ0_fin anywhere in the tight bounds is reached exactly; the
    plan's θ0(t) is checked against solve_ivp of the momentum equation; its steps are rest-to-rest."""
    start, goal = paper_endpoints(name)
    lo, hi = REF.tight(goal.theta1 - start.theta1, start.q2, goal.q2)
    target = JointConfig(start.theta0 + lo + fraction * (hi - lo), goal.theta1, goal.theta2)
    plan = ok_plan(plan_three_step(SYS, start, target, duration=12.0, samples=101))
    assert plan.duration == pytest.approx(12.0, abs=1e-9)
    assert abs(plan.goal.theta0 - target.theta0) <= 1e-9
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(target))
    assert_momentum_ivp(plan, REF, n=101)
    boundaries = np.array(plan.trajectory.starts[1:])
    if boundaries.size:
        m = plan.trajectory.evaluate(boundaries)
        assert np.all(np.abs(m.d_theta1) <= 1e-9) and np.all(np.abs(m.d_q2) <= 1e-9)


def test_three_step_certificate_is_the_cos_range() -> None:
    """The three-step certificate is the exact range of cos q2 over the manoeuvre (no inverse transform)."""
    goal = _goal_a(START_A.theta0 + 0.5 * (TIGHT_A[0] + TIGHT_A[1]))
    plan = ok_plan(plan_three_step(SYS, START_A, goal))
    c = np.cos(plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 100_001)).q2)
    assert plan.certificate.satisfied
    assert plan.certificate.x_min == pytest.approx(float(c.min()), abs=1e-8)
    assert plan.certificate.x_max == pytest.approx(float(c.max()), abs=1e-8)


def test_elbow_sign_change_across_pi() -> None:
    """Example B's start (q2 = −10°) to a goal with q2 = +170°: three steps reach it; q2 never wraps."""
    start = JointConfig(0.0, deg(50.0), deg(40.0))
    q2_fin = deg(170.0)
    lo, hi = REF.tight(deg(30.0), deg(-10.0), q2_fin)
    goal = JointConfig(0.5 * (lo + hi), deg(80.0), deg(80.0) + q2_fin)
    s, g = resolve_endpoints(SYS, start, goal)
    b = base_rotation_bounds(SYS, s, g)
    assert (b.tight.lo, b.tight.hi) == pytest.approx((lo, hi), abs=1e-12)
    assert plan_single_step(SYS, start, goal, b4=0.0).status is PlanStatus.ELBOW_SIGN_CHANGE
    plan = ok_plan(plan_three_step(SYS, start, goal))
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(goal))
    assert_momentum_ivp(plan, REF)
    q2 = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 5001)).q2
    assert np.all(np.abs(q2) <= math.pi + 1e-12)


def test_start_equal_to_goal_holds_still() -> None:
    """Nothing to do: the three-step planner returns a motionless plan at the start; a single step cannot
    (θ1 does not move)."""
    start = JointConfig(0.3, 0.4, 1.1)
    plan = ok_plan(plan_three_step(SYS, start, start, duration=5.0))
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 101))
    assert np.allclose(m.theta0, 0.3, atol=1e-12) and np.allclose(m.q2, 0.7, atol=1e-12)
    assert np.all(m.tau1 == 0.0) and np.all(m.tau2 == 0.0)
    assert plan_single_step(SYS, start, start, b4=0.0).status is PlanStatus.NO_ARM_ROTATION
