"""The three-step manoeuvre within joint limits (issue #12; docs/method.md facts 4 and 8).

With a q2 range or a keep-out disc, cos q2* lies in the x band, so the reachable Δθ0 are the tight bounds
with f1 over the band: [f1(x_hi), f1(x_lo)]·Δθ1 + Δθ02. The references here are written from fact 8 with
the test's own coefficients (tests/solver/independent.py); every plan is checked densely by the test's
own code (tests/solver/limit_checks.py) and its θ0 against an integration of the momentum equation.
"""

from __future__ import annotations

import math

import pytest

import solver
from solver import AttitudeWindow, JointConfig, Limits, Method, Objective, PlanStatus, System
from solver.segments import SegmentKind
from tests.solver.checks import assert_boundary_conditions, assert_momentum_ivp, ok_plan
from tests.solver.independent import TABLE1, deg, paper_endpoints, reference_coefficients
from tests.solver.limit_checks import assert_keeps

SYS = System.table1()
REF = reference_coefficients(TABLE1)
START_A, GOAL_A = paper_endpoints("A")
START_B, GOAL_B = paper_endpoints("B")
#: Table 1's link lengths L1 = l1 + r1 and L2 = l2 + r2 [m].
L1 = TABLE1[1][2] + TABLE1[1][3]
L2 = TABLE1[2][2] + TABLE1[2][3]


def q2_of(j: JointConfig) -> float:
    """θ2 − θ1 in (−π, π]."""
    return math.remainder(j.theta2 - j.theta1, 2.0 * math.pi)


def band_tight(start: JointConfig, goal: JointConfig, x_lo: float, x_hi: float) -> tuple[float, float]:
    """Fact 8's tight bounds on Δθ0 with x = cos q2 in [x_lo, x_hi] (the test's own formula)."""
    d1 = goal.theta1 - start.theta1
    e1, e2 = REF.f1(x_hi) * d1, REF.f1(x_lo) * d1
    d02 = REF.delta_theta02(q2_of(start), q2_of(goal))
    return min(e1, e2) + d02, max(e1, e2) + d02


def with_theta0(goal: JointConfig, theta0: float) -> JointConfig:
    return JointConfig(theta0, goal.theta1, goal.theta2)


def _tuple(j: JointConfig) -> tuple[float, float, float]:
    return (j.theta0, j.theta1, j.theta2)


def keep_out_x(radius: float) -> float:
    """The least cos q2 that keeps the end effector ``radius`` from the base CM (law of cosines)."""
    return (radius**2 - L1**2 - L2**2) / (2.0 * L1 * L2)


#: (name, start, goal, limits, x band from the test's own cosines).
CASES = [
    ("A q2 [20°, 100°]", START_A, GOAL_A, Limits(q2=(deg(20.0), deg(100.0))),
     (math.cos(deg(100.0)), math.cos(deg(20.0)))),
    ("B q2 [−172°, −8°]", START_B, GOAL_B, Limits(q2=(deg(-172.0), deg(-8.0))),
     (math.cos(deg(-172.0)), math.cos(deg(-8.0)))),
    ("A keep-out 0.9 m", START_A, GOAL_A, Limits(keep_out_radius=0.9), (keep_out_x(0.9), 1.0)),
]  # fmt: skip


@pytest.mark.parametrize(("name", "start", "goal", "limits", "band"), CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("end", [0, 1])
def test_three_step_attains_the_limit_aware_tight_bounds(
    name: str,
    start: JointConfig,
    goal: JointConfig,
    limits: Limits,
    band: tuple[float, float],
    end: int,
) -> None:
    """Each end of the limit-aware tight bounds is reached to 1e-9 rad, θ0 agrees with the integrated
    momentum equation, and the motion stays in the range / out of the disc at 20001 instants; the end
    of the bounds is where the band's end is touched (q2 or the end effector's distance on the limit)."""
    bounds = band_tight(start, goal, *band)
    full = band_tight(start, goal, -1.0, 1.0)
    assert full[0] < bounds[0] - 1e-4 or bounds[1] < full[1] - 1e-4  # the band binds
    target = start.theta0 + bounds[end]
    result = solver.plan(start, with_theta0(goal, target), method=Method.THREE_STEP, limits=limits)
    plan = ok_plan(result)
    assert plan.method is Method.THREE_STEP
    assert abs(plan.goal.theta0 - target) <= 1e-9
    assert_boundary_conditions(plan, REF, _tuple(start), _tuple(with_theta0(goal, target)), ee_tol=1e-7)
    assert_momentum_ivp(plan, REF, n=801, tol=1e-6)
    e = assert_keeps(plan, TABLE1, q2=limits.q2, radius=limits.keep_out_radius)
    assert band[0] - 1e-12 <= plan.certificate.x_min <= plan.certificate.x_max <= band[1] + 1e-12
    if abs(bounds[end] - full[end]) > 1e-6:  # an end the band sets: the plan touches the limit
        if limits.q2 is not None:  # the held q2* is one end of the range
            assert min(e.q2[0] - limits.q2[0], limits.q2[1] - e.q2[1]) <= 1e-6
        else:
            assert limits.keep_out_radius is not None
            assert e.end_effector - limits.keep_out_radius <= 1e-6
    assert plan.margins is not None


@pytest.mark.parametrize(("name", "start", "goal", "limits", "band"), CASES, ids=[c[0] for c in CASES])
@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75])
def test_three_step_reaches_inside_the_limit_aware_bounds(
    name: str,
    start: JointConfig,
    goal: JointConfig,
    limits: Limits,
    band: tuple[float, float],
    fraction: float,
) -> None:
    """Attitudes inside the limit-aware bounds are reached (min_torque_squared) within the limits."""
    lo, hi = band_tight(start, goal, *band)
    target = start.theta0 + lo + fraction * (hi - lo)
    plan = ok_plan(
        solver.plan(
            start,
            with_theta0(goal, target),
            method=Method.THREE_STEP,
            objective=Objective.MIN_TORQUE_SQUARED,
            limits=limits,
        )
    )
    assert abs(plan.goal.theta0 - target) <= 1e-9
    assert_momentum_ivp(plan, REF, n=401, tol=1e-6)
    assert_keeps(plan, TABLE1, q2=limits.q2, radius=limits.keep_out_radius)


def test_without_limits_the_extreme_leaves_the_range() -> None:
    """The control: the same endpoints without limits reach the unlimited lower bound only by folding the
    elbow to 180°, which breaks [20°, 100°]; with the range, that attitude is refused, not planned."""
    full = band_tight(START_A, GOAL_A, -1.0, 1.0)
    goal = with_theta0(GOAL_A, START_A.theta0 + full[0])
    plan = ok_plan(solver.plan(START_A, goal, method=Method.THREE_STEP))
    e = assert_keeps(plan, TABLE1)
    assert e.q2[1] > deg(179.0)
    limited = solver.plan(START_A, goal, method=Method.THREE_STEP, limits=Limits(q2=(deg(20.0), deg(100.0))))
    assert not limited.success and limited.plan is None
    assert limited.status in (PlanStatus.OUTSIDE_BOUNDS, PlanStatus.LIMITS_INFEASIBLE)


def test_keep_out_alone_lets_the_elbow_change_sign_through_zero() -> None:
    """With a keep-out disc and no q2 range, an elbow that changes sign (q2: 60° → −60°) passes through
    q2 = 0 (the arm stretched), never through 180°: every attitude of the limit-aware bounds is reached
    out of the disc."""
    start = JointConfig(0.0, deg(30.0), deg(90.0))
    goal = JointConfig(0.0, deg(-30.0), deg(-90.0))
    radius = 0.9
    lo, hi = band_tight(start, goal, keep_out_x(radius), 1.0)
    for target in (lo, 0.5 * (lo + hi), hi):
        g = with_theta0(goal, start.theta0 + target)
        plan = ok_plan(solver.plan(start, g, method=Method.THREE_STEP, limits=Limits(keep_out_radius=radius)))
        assert abs(plan.goal.theta0 - g.theta0) <= 1e-9
        assert_momentum_ivp(plan, REF, n=401, tol=1e-6)
        e = assert_keeps(plan, TABLE1, radius=radius)
        assert e.q2[0] < 0.0 < e.q2[1]  # the sign did change
        assert max(abs(e.q2[0]), abs(e.q2[1])) < math.acos(keep_out_x(radius)) + 1e-9


#: Example A at the middle of its tight bounds: the cheaper q2* = +90° sweeps q1 over about
#: [−59.8°, 94.3°], the other sign (−90°) over about [−108.6°, 80°] (exact step extents, see the test).
MID_A = with_theta0(GOAL_A, START_A.theta0 + 0.5 * sum(band_tight(START_A, GOAL_A, -1.0, 1.0)))


def test_a_q1_range_picks_the_elbow_sign_that_keeps_it() -> None:
    """Without limits the plan holds q2* = +90° and q1 reaches 94°; with q1 in [−120°, 85°] the planner
    uses its freedom (the sign of q2*) and holds −90°, which keeps q1 (checked at 20001 instants)."""
    free = ok_plan(solver.plan(START_A, MID_A, method=Method.THREE_STEP))
    e_free = assert_keeps(free, TABLE1)
    assert e_free.q1[1] > deg(90.0) and e_free.q2[0] >= 0.0
    q1 = (deg(-120.0), deg(85.0))
    plan = ok_plan(solver.plan(START_A, MID_A, method=Method.THREE_STEP, limits=Limits(q1=q1)))
    assert abs(plan.goal.theta0 - MID_A.theta0) <= 1e-9
    assert_momentum_ivp(plan, REF, n=401, tol=1e-6)
    e = assert_keeps(plan, TABLE1, q1=q1)
    assert e.q2[0] == pytest.approx(deg(-90.0), abs=1e-9)
    assert plan.margins is not None and plan.margins.q1 is not None and plan.margins.q1 >= 0.0


def test_a_q1_range_both_signs_break_the_split_keeps_it() -> None:
    """q1 in [−100°, 85°]: q2* = +90° breaks it above by about 9.3°, −90° below by about 8.6°; the split
    variant (θ1 turned partly with q2 ≡ 0 and partly with q2 ≡ 180°, the same mean of f1) keeps it: the
    plan holds two locked-elbow sweeps, reaches the goal and stays in range at 20001 instants."""
    q1 = (deg(-100.0), deg(85.0))
    result = solver.plan(START_A, MID_A, method=Method.THREE_STEP, limits=Limits(q1=q1))
    plan = ok_plan(result)
    locked = [s for s in plan.trajectory.segments if s.kind is SegmentKind.LOCKED_ELBOW]
    assert len(locked) == 2
    assert abs(plan.goal.theta0 - MID_A.theta0) <= 1e-9
    assert_boundary_conditions(plan, REF, _tuple(START_A), _tuple(MID_A), ee_tol=1e-7)
    assert_momentum_ivp(plan, REF, n=801, tol=1e-6)
    assert_keeps(plan, TABLE1, q1=q1)


def test_a_q1_range_nothing_keeps_is_refused_naming_q1() -> None:
    """Near the upper end of example A's tight bounds (95% of the way) with q1 in [goal's q1 − 5°, 85°]:
    neither sign of q2* nor any split keeps it, so the answer is limits_infeasible naming q1."""
    lo, hi = band_tight(START_A, GOAL_A, -1.0, 1.0)
    goal = with_theta0(GOAL_A, START_A.theta0 + lo + 0.95 * (hi - lo))
    q1 = (goal.theta1 - goal.theta0 - deg(5.0), deg(85.0))
    result = solver.plan(START_A, goal, method=Method.THREE_STEP, limits=Limits(q1=q1))
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None
    assert "q1 leaves its range" in result.message


def test_a_window_chooses_an_attitude_that_keeps_q1() -> None:
    """θ0_fin free in a window across example A's tight bounds and q1 capped at 85°: the cheapest attitude
    (about −0.16°) sweeps q1 to 94°; the chosen one's manoeuvre keeps q1 at every one of 20001 instants."""
    lo, hi = band_tight(START_A, GOAL_A, -1.0, 1.0)
    window = AttitudeWindow(START_A.theta0 + lo + 0.3 * (hi - lo), START_A.theta0 + lo + 0.7 * (hi - lo))
    q1 = (deg(-120.0), deg(85.0))
    free = ok_plan(solver.plan(START_A, GOAL_A, method=Method.THREE_STEP, goal_attitude=window))
    assert assert_keeps(free, TABLE1).q1[1] > q1[1] + deg(5.0)  # the control: the cheapest breaks it
    plan = ok_plan(
        solver.plan(START_A, GOAL_A, method=Method.THREE_STEP, goal_attitude=window, limits=Limits(q1=q1))
    )
    assert window.lo - 1e-9 <= plan.goal.theta0 <= window.hi + 1e-9
    assert_momentum_ivp(plan, REF, n=401, tol=1e-6)
    assert_keeps(plan, TABLE1, q1=q1)


@pytest.mark.parametrize("end", [0, 1])
def test_auto_at_the_ends_of_the_limit_aware_bounds_keeps_the_range(end: int) -> None:
    """method auto at an end of example A's limit-aware bounds (q2 in [20°, 100°]): no single step
    reaches an end of the tight bounds, so the three-step manoeuvre is planned, within the range."""
    limits, band = CASES[0][3], CASES[0][4]
    target = START_A.theta0 + band_tight(START_A, GOAL_A, *band)[end]
    plan = ok_plan(solver.plan(START_A, with_theta0(GOAL_A, target), limits=limits))
    assert plan.method is Method.THREE_STEP
    assert abs(plan.goal.theta0 - target) <= 1e-9
    assert_momentum_ivp(plan, REF, n=401, tol=1e-6)
    assert_keeps(plan, TABLE1, q2=limits.q2)
