"""Joint ranges and the keep-out disc in the paper's single step, the bounds and feasibility (issue #12;
docs/method.md fact 8): Table 1 examples A and B with q2 ranges, keep-out cases, refusals that name the
limit and by how much, each checked by the test's own code (tests/solver/limit_checks.py,
tests/solver/independent.py), through ``solver.plan`` and ``solver.feasibility``."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import InputError, JointConfig, Limits, Method, Objective, PlanStatus, Verdict
from tests.solver.checks import assert_momentum_quadrature, ok_plan
from tests.solver.independent import TABLE1, Ref, make_system, reference_coefficients
from tests.solver.limit_checks import assert_keeps, band_of, feasible_b4s

r, d = math.radians, math.degrees
REF = reference_coefficients(TABLE1)
SYSTEM = make_system(TABLE1)
#: Table 1, example A in joint form (docs/method.md, the paper's cases): q2 30° → 90°, Δθ0 = 50°.
START_A = JointConfig(r(-50.0), r(30.0), r(60.0))
GOAL_A = JointConfig(0.0, r(-60.0), r(30.0))
Q2_A = (r(20.0), r(100.0))
#: Example B (elbow −1): q2 −10° → −170°.
START_B = JointConfig(0.0, r(50.0), r(40.0))
GOAL_B = JointConfig(0.0, r(80.0), r(-90.0))
#: A step whose unlimited plan folds the elbow past 120° (x < −0.5) while its ends do not (q2 50° → 60°).
START_K = JointConfig(0.0, r(-30.0), r(20.0))


def goal_k(theta0_deg: float) -> JointConfig:
    """The keep-out case's goal with base attitude ``theta0_deg``."""
    return JointConfig(r(theta0_deg), r(50.0), r(110.0))


def tight_with_band(
    ref: Ref, start: JointConfig, goal: JointConfig, band: tuple[float, float]
) -> tuple[float, float]:
    """docs/method.md fact 8: [min, max of f1(x_hi) Δθ1 and f1(x_lo) Δθ1] + Δθ02 (from the α's of A.2)."""
    d1 = goal.theta1 - start.theta1
    e = (ref.f1(band[1]) * d1, ref.f1(band[0]) * d1)
    d02 = ref.delta_theta02(start.theta2 - start.theta1, goal.theta2 - goal.theta1)
    return min(e) + d02, max(e) + d02


def reaches_goal(plan: solver.Plan, goal: JointConfig) -> None:
    """The plan ends at the goal (θ0 included) and its θ0 follows the integrated momentum equation."""
    end = plan.trajectory.evaluate(np.array([plan.duration]))
    for name, want in (("theta0", goal.theta0), ("theta1", goal.theta1), ("theta2", goal.theta2)):
        assert abs(float(getattr(end, name)[0]) - want) <= 1e-9, name
    assert_momentum_quadrature(plan, REF, tol=1e-6)


def test_example_a_q2_range_narrows_the_bounds_and_the_plan_keeps_it() -> None:
    """q2 ∈ [20°, 100°]: the bounds are fact 8's; the plan (three steps: no single step keeps the range,
    see below) keeps q2 within it densely and reaches the goal."""
    limits = Limits(q2=Q2_A)
    band = band_of(TABLE1, Q2_A, None)
    report = solver.feasibility(SYSTEM, START_A, GOAL_A, limits=limits)
    lo, hi = tight_with_band(REF, START_A, GOAL_A, band)
    assert report.bounds.tight.lo == pytest.approx(lo, abs=1e-12)
    assert report.bounds.tight.hi == pytest.approx(hi, abs=1e-12)
    assert report.bounds.paper.lo <= lo + 1e-12 and hi <= report.bounds.paper.hi + 1e-12
    plain = solver.feasibility(SYSTEM, START_A, GOAL_A)
    assert plain.bounds.tight.lo < lo and hi < plain.bounds.tight.hi  # the range narrows both ends
    assert report.within_bounds and report.verdict is Verdict.THREE_STEP
    assert "the q2 range [20°, 100°]" in report.reason
    plan = ok_plan(solver.plan(START_A, GOAL_A, limits=limits))
    q_margin = assert_keeps(plan, TABLE1, Q2_A, None).q2_margin(Q2_A)
    assert plan.margins is not None and plan.margins.q2 == pytest.approx(q_margin, abs=1e-6)
    reaches_goal(plan, GOAL_A)


def test_example_a_single_step_refusal_is_the_range_and_says_by_how_much() -> None:
    """No single step keeps [20°, 100°] (a brute-force b4 search finds none, and finds some without the
    range); the refusal names the range and the best step's miss: over the unlimited steps, the least
    largest q2, minus 100° (from the brute-force grid)."""
    result = solver.plan(START_A, GOAL_A, limits=Limits(q2=Q2_A), method=Method.SINGLE_STEP)
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None
    assert feasible_b4s(REF, START_A, GOAL_A, band_of(TABLE1, Q2_A, None)).size == 0
    b4s = feasible_b4s(REF, START_A, GOAL_A, (-1.0, 1.0), n_b4=20001)
    assert b4s.size > 0
    best = solver.SingleStepProblem(SYSTEM, START_A, GOAL_A)
    worst_q2 = [math.acos(max(-1.0, best.certificate(float(b), 0.0).x_min)) for b in b4s]
    miss = d(min(worst_q2)) - 100.0
    assert miss > 0.0
    text = result.message.split("q2 leaves its range [20°, 100°] by ")[1]
    assert float(text.split("°")[0]) == pytest.approx(miss, abs=1e-3)


@pytest.mark.parametrize("q2_lo_deg", [20.0, 30.0])
def test_example_a_exact_b4_interval_with_a_wider_range_matches_the_brute_force(q2_lo_deg: float) -> None:
    """q2 ∈ [20°, 105°] or [30°, 105°] (the start on the range's end): one step exists; the exact b4
    interval (tangency to cos 105°, and the start's slope) agrees with the brute-force grid's ends, and
    the paper's mode inside it keeps the range; just outside it the step is refused as
    limits_infeasible."""
    q2 = (r(q2_lo_deg), r(105.0))
    limits = Limits(q2=q2)
    report = solver.feasibility(SYSTEM, START_A, GOAL_A, limits=limits)
    assert report.verdict is Verdict.SINGLE_STEP and f"q2 range [{q2_lo_deg:.0f}°, 105°]" in report.reason
    exact = report.single_step.b4_range
    assert exact is not None
    grid = feasible_b4s(REF, START_A, GOAL_A, band_of(TABLE1, q2, None), n_w=20001)
    scale = exact.hi - exact.lo
    assert grid[0] == pytest.approx(exact.lo, abs=1e-5 * scale)
    assert grid[-1] == pytest.approx(exact.hi, abs=1e-5 * scale)
    for b4 in (0.5 * (exact.lo + exact.hi), exact.lo + 1e-6 * scale, exact.hi - 1e-6 * scale):
        result = solver.plan(
            START_A, GOAL_A, limits=limits, objective=Objective.FIXED_B4, b4=b4, method=Method.SINGLE_STEP
        )
        plan = ok_plan(result)
        assert_keeps(plan, TABLE1, q2, None)
        reaches_goal(plan, GOAL_A)
    for b4 in (exact.lo - 1e-4 * scale, exact.hi + 1e-4 * scale):
        result = solver.plan(
            START_A, GOAL_A, limits=limits, objective=Objective.FIXED_B4, b4=b4, method=Method.SINGLE_STEP
        )
        assert result.status is PlanStatus.LIMITS_INFEASIBLE
        assert f"q2 leaves its range [{q2_lo_deg:.0f}°, 105°]" in result.message
    unlimited = solver.feasibility(SYSTEM, START_A, GOAL_A).single_step.b4_range
    assert unlimited is not None
    for b4 in (unlimited.lo - 1.0, unlimited.hi + 1.0):  # |x| > 1 stays the restriction, as without ranges
        result = solver.plan(
            START_A, GOAL_A, limits=limits, objective=Objective.FIXED_B4, b4=b4, method=Method.SINGLE_STEP
        )
        assert result.status is PlanStatus.RESTRICTION_VIOLATED


def test_example_a_range_that_excludes_the_start_is_an_input_error() -> None:
    """q2 ∈ [40°, 100°] does not contain the start's q2 = 30°: refused before anything is solved."""
    for call in (
        lambda: solver.plan(START_A, GOAL_A, limits=Limits(q2=(r(40.0), r(100.0)))),
        lambda: solver.feasibility(SYSTEM, START_A, GOAL_A, limits=Limits(q2=(r(40.0), r(100.0)))),
    ):
        with pytest.raises(InputError) as err:
            call()
        assert err.value.field == "limits.q2" and "30°" in str(err.value)


def test_example_a_prefilter_refuses_what_only_the_range_puts_out_of_reach() -> None:
    """Δθ0 = 45° lies within the unlimited tight bounds but below those with q2 ∈ [30°, 90°]: refused
    before any solve as limits_infeasible, naming the range and the miss (fact 8's bound, from the α's)."""
    goal = JointConfig(r(-5.0), GOAL_A.theta1, GOAL_A.theta2)
    q2 = (r(30.0), r(90.0))
    lo, _ = tight_with_band(REF, START_A, goal, band_of(TABLE1, q2, None))
    assert 45.0 < d(lo)
    result = solver.plan(START_A, goal, limits=Limits(q2=q2), allow_cycles=False)
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None
    assert "the q2 range [30°, 90°]" in result.message
    assert f"lies {d(lo) - 45.0:.6g}° beyond the lower tight bound" in result.message
    assert ok_plan(solver.plan(START_A, goal, allow_cycles=False))  # without the range: reachable
    report = solver.feasibility(SYSTEM, START_A, goal, limits=Limits(q2=q2), allow_cycles=False)
    assert report.verdict is Verdict.INFEASIBLE and not report.within_bounds
    assert report.single_step.status is PlanStatus.LIMITS_INFEASIBLE


def test_example_b_negative_range() -> None:
    """Example B (elbow −1) with q2 ∈ [−170°, −10°], its endpoints: the plan keeps it; a range on the
    other branch is an input error."""
    q2 = (r(-170.0), r(-10.0))
    report = solver.feasibility(SYSTEM, START_B, GOAL_B, limits=Limits(q2=q2))
    lo, hi = tight_with_band(REF, START_B, GOAL_B, band_of(TABLE1, q2, None))
    assert (report.bounds.tight.lo, report.bounds.tight.hi) == pytest.approx((lo, hi), abs=1e-12)
    plan = ok_plan(solver.plan(START_B, GOAL_B, limits=Limits(q2=q2)))
    assert_keeps(plan, TABLE1, q2, None)
    reaches_goal(plan, GOAL_B)
    with pytest.raises(InputError) as err:
        solver.plan(START_B, GOAL_B, limits=Limits(q2=(r(10.0), r(170.0))))
    assert err.value.field == "limits.q2"


def test_keep_out_just_below_the_unlimited_plans_closest_approach() -> None:
    """The unlimited plan folds the elbow to x < −0.5; a radius a little below its closest approach
    keeps the same kind of plan, and the plan keeps out (dense own geometry)."""
    goal = goal_k(-50.0)
    free = ok_plan(solver.plan(START_K, goal, allow_cycles=False))
    closest = assert_keeps(free, TABLE1, None, 0.0).clearance(0.0)
    assert free.certificate.x_min < -0.5 and closest < 1.0
    radius = closest - 0.01
    plan = ok_plan(solver.plan(START_K, goal, limits=Limits(keep_out_radius=radius), allow_cycles=False))
    clearance = assert_keeps(plan, TABLE1, None, radius).clearance(radius)
    assert plan.margins is not None and plan.margins.keep_out == pytest.approx(clearance, abs=1e-6)
    reaches_goal(plan, goal)


def test_keep_out_that_binds_is_kept() -> None:
    """A radius of 0.95 m (x >= −0.549) cuts the unlimited plan (x down to −0.82): the plan keeps out;
    the unlimited optimum's b4 in the paper's mode is refused, naming the radius and how far inside it
    the end effector comes (own dense geometry)."""
    goal = goal_k(-50.0)
    limits = Limits(keep_out_radius=0.95)
    plan = ok_plan(solver.plan(START_K, goal, limits=limits, allow_cycles=False))
    assert_keeps(plan, TABLE1, None, 0.95)
    reaches_goal(plan, goal)
    free = ok_plan(solver.plan(START_K, goal, method=Method.SINGLE_STEP))
    assert free.b4 is not None
    clearance = assert_keeps(free, TABLE1, None, 0.0).clearance(0.0)
    result = solver.plan(
        START_K, goal, limits=limits, objective=Objective.FIXED_B4, b4=free.b4, method=Method.SINGLE_STEP
    )
    assert result.status is PlanStatus.LIMITS_INFEASIBLE
    text = result.message.split("the arm comes ")[1]
    assert float(text.split(" m")[0]) == pytest.approx(0.95 - clearance, abs=1e-6)
    assert "inside the keep-out radius 0.95 m" in text


def test_keep_out_beyond_what_any_monotonic_plan_keeps_is_limits_infeasible() -> None:
    """θ0_fin = −40° needs cos q2 down to c* = −0.61 (fact 4); with 0.9 m (x >= −0.595) the limited tight
    bounds exclude it: refused before solving, naming the radius and the miss; feasibility agrees."""
    goal = goal_k(-40.0)
    band = band_of(TABLE1, None, 0.9)
    _, hi = tight_with_band(REF, START_K, goal, band)
    miss = d(goal.theta0 - START_K.theta0 - hi)
    assert miss > 0.0
    result = solver.plan(START_K, goal, limits=Limits(keep_out_radius=0.9), allow_cycles=False)
    assert result.status is PlanStatus.LIMITS_INFEASIBLE
    assert "the keep-out radius 0.9 m" in result.message and f"lies {miss:.6g}° beyond" in result.message
    report = solver.feasibility(SYSTEM, START_K, goal, limits=Limits(keep_out_radius=0.9), allow_cycles=False)
    assert report.verdict is Verdict.INFEASIBLE and "keep-out radius 0.9 m" in report.reason
    assert feasible_b4s(REF, START_K, goal, band).size == 0
    with pytest.raises(InputError) as err:  # beyond L1 = 1 m the elbow itself is inside
        solver.plan(START_K, goal, limits=Limits(keep_out_radius=1.2))
    assert err.value.field == "limits.keep_out_radius"


def test_full_band_certificate_is_todays() -> None:
    """Without ranges the certificate, the exact b4 interval and the LP are today's, bit for bit: the
    problem built with an empty Limits equals the one built without."""
    plain = solver.SingleStepProblem(SYSTEM, START_A, GOAL_A)
    empty = solver.SingleStepProblem(SYSTEM, START_A, GOAL_A, limits=Limits())
    for b4 in (-10.0, -3.0, 0.0, 2.0):
        assert plain.certificate(b4, 0.0) == empty.certificate(b4, 0.0)
    assert plain.exact_b4_interval(0.0) == empty.exact_b4_interval(0.0)
    assert plain.tangency_b4s(0.0) == empty.tangency_b4s(0.0)


def test_window_refusal_names_the_range_and_the_best_miss_over_the_window() -> None:
    """θ0_fin free in [−10°, 0°] with q2 ∈ [20°, 100°]: no single step (brute force at 11 θ0_fin);
    feasibility says the range is why, and its miss is the least over the window's unlimited steps of
    their largest q2, minus 100° (the brute-force grids)."""
    window = solver.AttitudeWindow(r(-10.0), 0.0)
    band = band_of(TABLE1, Q2_A, None)
    problem = solver.SingleStepProblem(SYSTEM, START_A, GOAL_A)
    least = math.inf
    for theta in np.linspace(window.lo, window.hi, 11):
        goal = JointConfig(float(theta), GOAL_A.theta1, GOAL_A.theta2)
        assert feasible_b4s(REF, START_A, goal, band).size == 0
        for b4 in feasible_b4s(REF, START_A, goal, (-1.0, 1.0), n_b4=2001):
            x_min = problem.certificate(float(b4), float(theta)).x_min
            least = min(least, d(math.acos(max(-1.0, x_min))) - 100.0)
    report = solver.feasibility(SYSTEM, START_A, GOAL_A, window, limits=Limits(q2=Q2_A))
    assert report.single_step.status is PlanStatus.LIMITS_INFEASIBLE
    text = report.single_step.detail.split("q2 leaves its range [20°, 100°] by ")[1]
    assert 0.0 < float(text.split("°")[0]) <= least + 1e-3
    assert float(text.split("°")[0]) == pytest.approx(least, abs=2e-2)


@pytest.mark.parametrize(
    ("start", "goal", "limits", "params_band"),
    [
        (START_A, GOAL_A, Limits(q2=(r(20.0), r(105.0))), ((r(20.0), r(105.0)), None)),
        (START_K, goal_k(-50.0), Limits(keep_out_radius=0.95), (None, 0.95)),
    ],
)
def test_theta0_reach_with_the_band_against_the_brute_force(
    start: JointConfig,
    goal: JointConfig,
    limits: Limits,
    params_band: tuple[tuple[float, float] | None, float | None],
) -> None:
    """The θ0_fin reach with the band (the LP's with its rows, margin 1e-3, or the exact range): a
    brute-force b4 search finds steps within the band just inside its ends (by 0.1% of its width) and
    none 0.2° beyond them."""
    report = solver.feasibility(SYSTEM, start, goal, solver.AttitudeWindow.free(), limits=limits)
    reach = report.single_step.theta0_final_range
    assert report.single_step.feasible and reach is not None
    band = band_of(TABLE1, *params_band)
    plain = solver.feasibility(
        SYSTEM, start, goal, solver.AttitudeWindow.free()
    ).single_step.theta0_final_range
    assert plain is not None and reach.width < plain.width  # the band narrows the reach
    for theta, feasible in (
        (reach.lo + 1e-3 * reach.width, True),
        (reach.hi - 1e-3 * reach.width, True),
        (reach.lo - r(0.2), False),
        (reach.hi + r(0.2), False),
    ):
        found = feasible_b4s(REF, start, JointConfig(theta, goal.theta1, goal.theta2), band)
        assert (found.size > 0) is feasible, d(theta)
