"""Multi-cycle manoeuvres within joint limits (issue #12 with the any-attitude issue; docs/method.md facts
7 and 8).

With a q2 range or a keep-out disc the rectangle cycles run at the ends of the x band, so each turns the
base by at most (2 α3/α0)(x_hi − x_lo)·S and more cycles are needed; the least count follows from
|E| <= h (2 n S + |Δθ1|) with h and the mid-value f̄ of f1 over the band (the test's own formula below).
A shoulder range q1 is kept by choosing the order, the remainder and, if need be, smaller sweeps.
Every plan passes the suite's independent checks and the test's own dense limit check.
"""

from __future__ import annotations

import math

import pytest
from hypothesis import assume, given, note, settings
from hypothesis import strategies as st

import solver
from solver import JointConfig, Limits, Method, Objective, PlanStatus
from tests.solver.checks import assert_momentum_quadrature, ok_plan
from tests.solver.independent import TABLE1, Ref, SystemParams, deg, make_system, reference_coefficients
from tests.solver.limit_checks import assert_keeps
from tests.solver.test_cycles import START_A, TORQUE, assert_plan_checks, goal_a, reference_least
from tests.solver.test_properties import SETTINGS, valid_systems

REF = reference_coefficients(TABLE1)
#: Table 1's link lengths L1 = l1 + r1 and L2 = l2 + r2 [m].
L1 = TABLE1[1][2] + TABLE1[1][3]
L2 = TABLE1[2][2] + TABLE1[2][3]
Q2_RANGE = (deg(20.0), deg(100.0))
RADIUS = 0.9


def q2_of(j: JointConfig) -> float:
    """θ2 − θ1 in (−π, π]."""
    return math.remainder(j.theta2 - j.theta1, 2.0 * math.pi)


def band_least_for(
    ref: Ref, start: JointConfig, goal: JointConfig, x_lo: float, x_hi: float, sweep: float
) -> int:
    """The least count of cycles with cos q2 in [x_lo, x_hi]: f1 = f̄ − h ĉ over the band, h its half-width;
    the least n with |E| <= h (2 n S + |Δθ1|), E = Δθ0 − Δθ02 − f̄ Δθ1 (fact 7's argument, fact 8's band)."""
    d1 = goal.theta1 - start.theta1
    f_mid = 0.5 * (ref.f1(x_lo) + ref.f1(x_hi))
    h = 0.5 * (ref.f1(x_lo) - ref.f1(x_hi))
    e = goal.theta0 - start.theta0 - ref.delta_theta02(q2_of(start), q2_of(goal)) - f_mid * d1
    beyond = abs(e) - h * abs(d1)
    return 0 if beyond <= 1e-9 * max(1.0, abs(e)) else math.ceil(beyond / (2.0 * h * sweep) - 1e-9)


def band_least(start: JointConfig, goal: JointConfig, x_lo: float, x_hi: float, sweep: float) -> int:
    """:func:`band_least_for` for Table 1."""
    return band_least_for(REF, start, goal, x_lo, x_hi, sweep)


def keep_out_x(radius: float) -> float:
    """The least cos q2 that keeps the end effector ``radius`` from the base CM (law of cosines)."""
    return (radius**2 - L1**2 - L2**2) / (2.0 * L1 * L2)


BANDS = {
    "q2 [20°, 100°]": (Limits(q2=Q2_RANGE), (math.cos(Q2_RANGE[1]), math.cos(Q2_RANGE[0]))),
    "keep-out 0.9 m": (Limits(keep_out_radius=RADIUS), (keep_out_x(RADIUS), 1.0)),
}


@pytest.mark.parametrize("which", list(BANDS))
@pytest.mark.parametrize("theta0_deg", [120.0, 180.0, 300.0, -120.0])
def test_cycles_within_the_band_use_the_least_count_of_the_formula(which: str, theta0_deg: float) -> None:
    """Example A's arm to far attitudes: auto plans cycles whose count is the formula's over the band
    (the q2 range needs more than the unlimited count), each cycle turns the base by at most
    (2 α3/α0)(x_hi − x_lo)·180°, the goal is reached (momentum integrated) and the limits hold at 20001
    instants."""
    limits, band = BANDS[which]
    goal = goal_a(theta0_deg)
    plan = ok_plan(solver.plan(START_A, goal, limits=limits, samples=101))
    assert plan.method is Method.MULTI_STEP
    least = band_least(START_A, goal, *band, math.pi)
    unlimited = reference_least(REF, START_A, goal, math.pi)
    assert plan.cycles == least >= unlimited
    if limits.q2 is not None:
        assert least > unlimited
    per_cycle = 2.0 * REF.alpha3 / REF.alpha0 * (band[1] - band[0]) * math.pi
    assert all(abs(r) <= per_cycle * (1.0 + 1e-9) for r in plan.cycle_rotations)
    assert_plan_checks(plan, REF, START_A, goal)
    e = assert_keeps(plan, TABLE1, q2=limits.q2, radius=limits.keep_out_radius)
    assert band[0] - 1e-12 <= plan.certificate.x_min <= plan.certificate.x_max <= band[1] + 1e-12
    if limits.q2 is not None:  # the rectangles run at the range's ends
        assert e.q2[0] == pytest.approx(Q2_RANGE[0], abs=1e-9) and e.q2[1] == pytest.approx(
            Q2_RANGE[1], abs=1e-9
        )
    else:
        assert e.end_effector == pytest.approx(RADIUS, abs=1e-9)
    assert plan.margins is not None


@pytest.mark.parametrize("objective", [Objective.MIN_TORQUE_SQUARED, Objective.MIN_TIME])
def test_cycles_within_a_q2_range_for_other_objectives(objective: Objective) -> None:
    """The same with ∫τ² and with the shortest time under torque limits (θ0 = 180°)."""
    goal = goal_a(180.0)
    limits = Limits(q2=Q2_RANGE, torque=TORQUE if objective is Objective.MIN_TIME else None)
    plan = ok_plan(solver.plan(START_A, goal, objective=objective, limits=limits, samples=101))
    assert plan.cycles == band_least(START_A, goal, math.cos(Q2_RANGE[1]), math.cos(Q2_RANGE[0]), math.pi)
    assert_plan_checks(plan, REF, START_A, goal)
    assert_keeps(plan, TABLE1, q2=Q2_RANGE)


def test_a_narrow_q2_range_with_a_smaller_sweep_needs_the_formulas_count() -> None:
    """q2 in [40°, 70°] (q2: 50° → 60°) and max_sweep 90°: the formula's count, more than without it."""
    start = JointConfig(deg(-50.0), deg(30.0), deg(80.0))  # q2 = 50°
    goal = JointConfig(deg(60.0), deg(-60.0), deg(0.0))  # q2 = 60°
    rng = (deg(40.0), deg(70.0))
    plan = ok_plan(solver.plan(start, goal, limits=Limits(q2=rng), max_sweep=math.pi / 2, samples=101))
    least = band_least(start, goal, math.cos(rng[1]), math.cos(rng[0]), math.pi / 2)
    assert plan.cycles == least > reference_least(REF, start, goal, math.pi / 2)
    assert_plan_checks(plan, REF, start, goal)
    assert_keeps(plan, TABLE1, q2=rng)


def test_multi_step_forced_within_a_q2_range() -> None:
    """method multi_step with a q2 range, the goal inside the limit-aware bounds: no cycle, three steps."""
    goal = goal_a(10.0)
    plan = ok_plan(solver.plan(START_A, goal, method=Method.MULTI_STEP, limits=Limits(q2=Q2_RANGE)))
    assert plan.cycles == 0
    assert_plan_checks(plan, REF, START_A, goal)
    assert_keeps(plan, TABLE1, q2=Q2_RANGE)


@pytest.mark.parametrize(
    ("theta0_deg", "q1_deg", "more"),
    [(120.0, (-185.0, 82.0), True), (-120.0, (55.0, 200.0), True), (120.0, (-200.0, 85.0), False)],
)
def test_cycles_keep_a_q1_range(theta0_deg: float, q1_deg: tuple[float, float], more: bool) -> None:
    """The unlimited plan's q1 = θ1 − θ0 leaves the range; with the range the planner keeps it (the order,
    the remainder and, where ``more``, smaller sweeps and so more cycles than the least), checked at
    20001 instants, and still reaches the goal."""
    goal = goal_a(theta0_deg)
    q1 = (deg(q1_deg[0]), deg(q1_deg[1]))
    free = ok_plan(solver.plan(START_A, goal, samples=101))
    e_free = assert_keeps(free, TABLE1)
    assert e_free.q1[0] < q1[0] - 1e-3 or e_free.q1[1] > q1[1] + 1e-3  # the control breaks it
    plan = ok_plan(solver.plan(START_A, goal, limits=Limits(q1=q1), samples=101))
    assert plan.method is Method.MULTI_STEP
    assert_plan_checks(plan, REF, START_A, goal)
    assert_keeps(plan, TABLE1, q1=q1)
    assert plan.margins is not None and plan.margins.q1 is not None and plan.margins.q1 >= -1e-9
    assert (plan.cycles > free.cycles) is more


def test_a_q1_range_no_cycle_keeps_is_refused_naming_q1() -> None:
    """Goal θ0 = −140°: the goal's q1 is the start's 80°, but the cycles must turn the base by about −90°
    while θ1 comes back, so q1 drifts far from 80°; with q1 in [70°, 90°] no order, remainder or sweep
    keeps it, and the answer is limits_infeasible naming q1 and by how much the best attempt missed."""
    goal = goal_a(-140.0)
    assert abs((goal.theta1 - goal.theta0) - (START_A.theta1 - START_A.theta0)) <= 1e-12
    result = solver.plan(START_A, goal, limits=Limits(q1=(deg(70.0), deg(90.0))))
    assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None
    assert "q1 leaves its range [70°, 90°] by" in result.message


def test_orientation_with_a_q2_range_cycles_within_it() -> None:
    """attitude orientation with a q2 range: the cheapest equivalent attitude is planned within the range."""
    goal = goal_a(200.0)
    result = solver.plan(START_A, goal, limits=Limits(q2=Q2_RANGE), attitude=solver.Attitude.ORIENTATION)
    plan = ok_plan(result)
    assert math.remainder(plan.goal.theta0 - goal.theta0, 2.0 * math.pi) == pytest.approx(0.0, abs=1e-9)
    assert_keeps(plan, TABLE1, q2=Q2_RANGE)


# --------------------------------------------------------------------------------------------------
# Seeded random systems, ranges and targets


@settings(SETTINGS, max_examples=30)
@given(
    valid_systems(min_l2=0.1),
    st.sampled_from([1.0, -1.0]),
    st.lists(st.floats(0.05, math.pi - 0.05), min_size=4, max_size=4, unique=True),
    st.floats(-2.0, 2.0),
    st.sampled_from([1.0, -1.0]),
    st.one_of(st.sampled_from([0.0, 1.0, 2.0]), st.floats(0.0, 4.0)),
    st.floats(0.5, math.pi),
    st.one_of(st.none(), st.floats(0.0, 0.999)),
)
def test_random_cycles_within_random_limits_keep_them_with_the_formulas_count(
    params: SystemParams,
    sigma: float,
    angles: list[float],
    d1: float,
    side: float,
    beyond: float,
    sweep: float,
    keep_out: float | None,
) -> None:
    """Random systems, a random q2 range on a random branch holding both endpoints' q2, sometimes a
    keep-out radius (a fraction of what the endpoints and the elbow allow), targets ``beyond`` largest
    cycle rotations past a limit-aware tight bound: every plan uses the formula's count over the band,
    reaches its goal (momentum by quadrature) and keeps the range and the disc at 20001 instants."""
    ref = reference_coefficients(params)
    system = make_system(params)
    lo, q2_in, q2_fin, hi = sorted(angles)
    q2_range = (lo, hi) if sigma > 0 else (-hi, -lo)
    d1 = max(-sweep, min(sweep, d1))
    start = JointConfig(0.3, 0.2, 0.2 + sigma * q2_in)
    (_, _, l1, r1), (_, _, l2, r2) = params[1], params[2]
    big1, big2 = l1 + r1, l2 + r2
    x_lo, x_hi = math.cos(hi), math.cos(lo)
    radius = None
    if keep_out is not None:  # below the elbow's L1 and the end effector's distance at both endpoints
        reach = math.sqrt(big1**2 + big2**2 + 2.0 * big1 * big2 * min(math.cos(q2_in), math.cos(q2_fin)))
        radius = keep_out * min(big1, reach)
        x_lo = max(x_lo, (radius**2 - big1**2 - big2**2) / (2.0 * big1 * big2))
    h = 0.5 * (ref.f1(x_lo) - ref.f1(x_hi))
    assume(h * sweep > 1e-3)  # at most a few thousand cycles' worth of rotation per radian
    f_mid = 0.5 * (ref.f1(x_lo) + ref.f1(x_hi))
    middle = ref.delta_theta02(sigma * q2_in, sigma * q2_fin) + f_mid * d1
    d0 = middle + side * (h * abs(d1) + beyond * 2.0 * h * sweep)
    goal = JointConfig(0.3 + d0, 0.2 + d1, 0.2 + d1 + sigma * q2_fin)
    least = band_least_for(ref, start, goal, x_lo, x_hi, sweep)
    assume(least <= 100)
    limits = Limits(q2=q2_range, keep_out_radius=radius)
    result = solver.plan(
        start, goal, system=system, method=Method.MULTI_STEP, max_sweep=sweep, limits=limits, samples=51
    )
    plan = ok_plan(result)
    note(f"cycles {plan.cycles}, least {least}, band [{x_lo}, {x_hi}]")
    assert plan.cycles == least
    scale = max(1.0, (ref.alpha1 + ref.alpha2 + 2 * ref.alpha3) / ref.alpha0, abs(goal.theta0))
    assert abs(plan.goal.theta0 - goal.theta0) <= 1e-9 * scale
    assert_momentum_quadrature(plan, ref, tol=1e-6 + 1e-9 * scale)
    assert_keeps(plan, params, q2=q2_range, radius=radius)
