"""Multi-cycle manoeuvres (solver.plan with cycles): the least count, the checks on every plan, min_time
against a scan, attitudes as orientations and the switch that restores the refusal.

The least count is computed here from the reference coefficients (tests/solver/independent.py) and the
bound of solver/cycle_bounds.py's docstring: with E = Δθ0 − Δθ02 + (α1 + α2)/α0·Δθ1, h = 2 α3/α0 and the
sweep cap S, n cycles reach |E| <= h (2 n S + |Δθ1|) and no more (docs/method.md fact 7).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import example, given, note, settings
from hypothesis import strategies as st

import solver
from solver import Attitude, JointConfig, Limits, Method, Objective, Plan, PlanStatus, System
from solver.segments import ElbowSegment, LockedElbowSegment, Segment, Trajectory
from tests.solver.checks import (
    assert_boundary_conditions,
    assert_finite_samples,
    assert_momentum_ivp,
    assert_momentum_quadrature,
    assert_momentum_zero,
    ok_plan,
)
from tests.solver.independent import (
    TABLE1,
    Ref,
    SystemParams,
    deg,
    end_effector,
    generalized_forces_fd,
    make_system,
    reference_coefficients,
)
from tests.solver.test_properties import SETTINGS, valid_systems

REF = reference_coefficients(TABLE1)
#: Example A (docs/method.md): start (−50°, 30°, 60°), the arm to (−60°, 30°).
START_A = JointConfig(deg(-50.0), deg(30.0), deg(60.0))
TORQUE = (5.0, 2.0)


def goal_a(theta0_deg: float) -> JointConfig:
    """Example A's goal arm with base attitude ``theta0_deg``."""
    return JointConfig(deg(theta0_deg), deg(-60.0), deg(30.0))


def _q2(j: JointConfig) -> float:
    return math.remainder(j.theta2 - j.theta1, 2 * math.pi)


def reference_least(ref: Ref, start: JointConfig, goal: JointConfig, sweep: float) -> int:
    """The least number of cycles from the bound |E| <= h (2 n S + |Δθ1|) (module docstring)."""
    d1 = goal.theta1 - start.theta1
    e = (
        goal.theta0
        - start.theta0
        - ref.delta_theta02(_q2(start), _q2(goal))
        + (ref.alpha1 + ref.alpha2) / (ref.alpha0) * d1
    )
    h = 2 * ref.alpha3 / ref.alpha0
    beyond = abs(e) - h * abs(d1)
    return 0 if beyond <= 1e-9 else math.ceil(beyond / (2 * h * sweep) - 1e-9)


def _tuple(j: JointConfig) -> tuple[float, float, float]:
    return (j.theta0, j.theta1, j.theta2)


def assert_continuous(plan: Plan) -> None:
    """Each step starts where the previous one ended (angles within 1e-12 rad), at rest."""
    traj = plan.trajectory
    for t in traj.starts[1:]:
        before, after = traj.evaluate(np.array([t - 1e-13 * max(1.0, t)])), traj.evaluate(np.array([t]))
        for name in ("theta0", "theta1", "theta2", "q2"):
            assert abs(float(getattr(before, name)[0] - getattr(after, name)[0])) <= 1e-9, (name, t)
        assert abs(float(after.d_theta1[0])) <= 1e-9 and abs(float(after.d_q2[0])) <= 1e-9


def assert_plan_checks(plan: Plan, ref: Ref, start: JointConfig, goal: JointConfig) -> None:
    """The suite's independent checks on the whole manoeuvre: boundary conditions and rest, end effector
    from eq. (4), θ0(t) against solve_ivp of the momentum equation (1e-6 rad), torques against the
    finite-difference Euler–Lagrange equations, the certificate, and θ1 never beyond the sweep cap."""
    assert_finite_samples(plan)
    assert_continuous(plan)
    assert_boundary_conditions(plan, ref, _tuple(start), _tuple(goal), ee_tol=1e-7)
    assert abs(plan.goal.theta0 - goal.theta0) <= 1e-7
    assert_momentum_zero(plan, ref)
    assert_momentum_ivp(plan, ref, n=801, tol=1e-6)
    traj = plan.trajectory
    for t0, seg in zip(traj.starts, traj.segments, strict=True):  # per step: its own time scale
        t = t0 + np.linspace(1e-3, 1.0 - 1e-3, 101) * seg.duration
        q = generalized_forces_fd(ref, traj, t, dt=1e-5 * seg.duration)
        m = traj.evaluate(t)
        scale = max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
        assert scale > 0.0
        assert np.max(np.abs(q[0] + m.tau1)) <= 1e-6 * scale
        assert np.max(np.abs(q[1] - (m.tau1 - m.tau2))) <= 1e-6 * scale
        assert np.max(np.abs(q[2] - m.tau2)) <= 1e-6 * scale
    assert plan.certificate.satisfied
    c2 = np.cos(plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 4001)).q2)
    assert plan.certificate.x_min <= c2.min() + 1e-12 and c2.max() <= plan.certificate.x_max + 1e-12


@pytest.mark.parametrize("theta0_deg", [120.0, 180.0, 300.0, -120.0, -300.0])
@pytest.mark.parametrize(
    "objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED, Objective.MIN_TIME]
)
def test_auto_plans_far_attitudes_with_the_least_cycles(theta0_deg: float, objective: Objective) -> None:
    """Table 1, the arm as in example A, goal θ0 beyond the tight bounds: auto plans a multi-step
    manoeuvre with the least count of cycles (reference bound, S = 180°) that passes every check."""
    goal = goal_a(theta0_deg)
    limits = Limits(torque=TORQUE) if objective is Objective.MIN_TIME else None
    result = solver.plan(START_A, goal, objective=objective, limits=limits, samples=101)
    plan = ok_plan(result)
    assert plan.method is Method.MULTI_STEP
    least = reference_least(REF, START_A, goal, math.pi)
    assert least >= 1
    assert plan.cycles == least
    assert_plan_checks(plan, REF, START_A, goal)
    per_cycle = 4 * REF.alpha3 / REF.alpha0 * math.pi
    assert all(abs(r) <= per_cycle * (1 + 1e-9) for r in plan.cycle_rotations)
    sweeps = [abs(getattr(s, "delta_theta1", 0.0)) for s in plan.trajectory.segments]
    assert max(sweeps) <= math.pi * (1 + 1e-12)
    if objective is Objective.MIN_TIME:
        assert max(plan.peak_torque[0] / TORQUE[0], plan.peak_torque[1] / TORQUE[1]) == pytest.approx(
            1, abs=1e-3
        )
    else:
        assert plan.duration == pytest.approx(10.0, rel=1e-12)


def test_a_ninety_degree_cycle_turns_the_base_by_72_degrees() -> None:
    """The issue's figure: q_a = 0, q_b = π, a 90° sweep turns the base by (4 α3/α0)·90° ≈ 72.4°. With
    max_sweep 90°, a goal 300° away needs 3 cycles; all but the last turn by exactly that."""
    goal = goal_a(250.0)
    plan = ok_plan(solver.plan(START_A, goal, max_sweep=math.pi / 2, samples=51))
    assert plan.cycles == reference_least(REF, START_A, goal, math.pi / 2) == 3
    full = 4 * REF.alpha3 / REF.alpha0 * math.pi / 2
    assert math.degrees(full) == pytest.approx(72.38, abs=0.01)
    assert all(abs(r - full) <= 1e-9 for r in plan.cycle_rotations[:-1])
    assert 0.0 < plan.cycle_rotations[-1] <= full + 1e-9
    assert_plan_checks(plan, REF, START_A, goal)


def test_fewer_cycles_cannot_reach() -> None:
    """The count is least: with one cycle less, even full sweeps at cos q2 = ±1 and the final approach at
    its extreme fall short (the bound), and the planner's own count agrees with the public one."""
    system = System.table1()
    for theta0_deg in (120.0, 180.0, 300.0, -120.0, -300.0):
        goal = goal_a(theta0_deg)
        rng = solver.CycleRange.for_start(START_A, math.pi)
        cap = solver.cycle_capacity(system, rng)
        assert cap.per_cycle == pytest.approx(4 * REF.alpha3 / REF.alpha0 * math.pi, rel=1e-12)
        d1 = goal.theta1 - START_A.theta1
        e = cap.excess(goal.theta0 - START_A.theta0, REF.delta_theta02(_q2(START_A), _q2(goal)), d1)
        n = solver.least_cycles(cap, e, d1)
        assert n == reference_least(REF, START_A, goal, math.pi)
        assert n is not None
        assert abs(e) > cap.half_width * abs(d1) + (n - 1) * cap.per_cycle


def test_orientation_turns_360_into_one_smooth_step() -> None:
    """Start θ0 = −50°, goal θ0 = 360° (the orientation of 0°), the arm as in example A: with attitude
    orientation, one smooth step turns the base by 50°; with attitude angle, cycles turn it by 410°."""
    goal = goal_a(360.0)
    plan = ok_plan(solver.plan(START_A, goal, attitude=Attitude.ORIENTATION, samples=101))
    assert plan.method is Method.SINGLE_STEP and plan.cycles == 0
    assert plan.theta0_final == pytest.approx(0.0, abs=1e-9)
    assert_plan_checks(plan, REF, START_A, goal_a(0.0))
    far = ok_plan(solver.plan(START_A, goal, samples=101))
    assert far.method is Method.MULTI_STEP and far.theta0_final == pytest.approx(2 * math.pi, abs=1e-9)


def test_orientation_picks_the_fewest_cycles() -> None:
    """Goal θ0 = 250° + 360° as an orientation: the nearest equivalent (250°, or −110°) that needs the
    fewest cycles is planned, unwrapped in theta0_final."""
    goal = goal_a(610.0)
    plan = ok_plan(solver.plan(START_A, goal, attitude=Attitude.ORIENTATION, samples=51))
    counts = {t: reference_least(REF, START_A, goal_a(t), math.pi) for t in (250.0, -110.0, 610.0)}
    assert plan.cycles == min(counts.values())
    reached = math.degrees(plan.theta0_final)
    assert counts[round(reached)] == plan.cycles and round(reached) in (250, -110)


def test_allow_cycles_false_restores_the_refusal() -> None:
    """allow_cycles false: Δθ0 beyond the tight bounds is refused as before (status, message, bounds)."""
    goal = goal_a(180.0)
    result = solver.plan(START_A, goal, allow_cycles=False)
    bounds = solver.base_rotation_bounds(System.table1(), START_A, goal)
    assert result.status is PlanStatus.OUTSIDE_BOUNDS and result.plan is None
    assert result.message == bounds.check(goal.theta0 - START_A.theta0).describe()
    assert "beyond the upper tight bound" in result.message


def test_forced_single_and_three_step_still_refuse() -> None:
    """Only auto and multi_step plan cycles."""
    for method in (Method.SINGLE_STEP, Method.THREE_STEP):
        assert solver.plan(START_A, goal_a(180.0), method=method).status is PlanStatus.OUTSIDE_BOUNDS


def test_multi_step_forced_within_the_bounds() -> None:
    """method multi_step within the tight bounds: zero cycles, the final approach alone, every check."""
    goal = goal_a(0.0)
    plan = ok_plan(solver.plan(START_A, goal, method=Method.MULTI_STEP, samples=51))
    assert plan.method is Method.MULTI_STEP and plan.cycles == 0
    assert_plan_checks(plan, REF, START_A, goal)


def test_max_sweep_below_the_arm_rotation_is_refused() -> None:
    """|Δθ1| = 90° > max_sweep = 60°: no multi-step manoeuvre respects the cap; the refusal says why."""
    result = solver.plan(START_A, goal_a(180.0), max_sweep=math.radians(60.0))
    assert result.status is PlanStatus.OUTSIDE_BOUNDS and "max_sweep" in result.message


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, 7.0])
def test_bad_max_sweep_is_an_input_error(bad: float) -> None:
    """max_sweep must be in (0, 2π]."""
    with pytest.raises(solver.InputError, match="max_sweep"):
        solver.plan(START_A, goal_a(180.0), max_sweep=bad)


def test_orientation_with_a_window_is_an_input_error() -> None:
    """attitude orientation needs the goal's θ0, not a window."""
    with pytest.raises(solver.InputError, match="attitude"):
        solver.plan(
            START_A, goal_a(0.0), attitude=Attitude.ORIENTATION, goal_attitude=solver.AttitudeWindow(0.0, 1.0)
        )


def test_window_beyond_reach_is_planned_to_its_nearest_edge() -> None:
    """A θ0_fin window beyond the tight bounds: cycles reach the window's nearer edge."""
    window = solver.AttitudeWindow(deg(200.0), deg(220.0))
    plan = ok_plan(solver.plan(START_A, goal_a(0.0), goal_attitude=window, samples=51))
    assert plan.method is Method.MULTI_STEP
    assert plan.theta0_final == pytest.approx(deg(200.0), abs=1e-9)


# --------------------------------------------------------------------------------------------------
# min_time against a scan


def _mid(theta0: float, theta1: float, q2: float) -> JointConfig:
    """(θ0, θ1, θ1 + q2) with θ2 − θ1 exactly within [−π, π] (so that q2 = ±π keeps its branch)."""
    theta2 = theta1 + q2
    while theta2 - theta1 > math.pi:
        theta2 = math.nextafter(theta2, -math.inf)
    while theta2 - theta1 < -math.pi:
        theta2 = math.nextafter(theta2, math.inf)
    return JointConfig(theta0, theta1, theta2)


def _scan_time(start: JointConfig, goal: JointConfig, sweeps: list[float], plus_first: bool) -> float | None:
    """Shortest time of cycles with these sweeps (each step its own shortest time under TORQUE), then
    the three-step min_time plan (solver.plan) from where they end; None if that plan is refused."""
    k = System.table1().coefficients
    q_plus, q_minus = math.pi, 0.0  # sweep forward folded, back stretched: the base turns positively
    order = [(q_plus, 1.0), (q_minus, -1.0)] if plus_first else [(q_minus, -1.0), (q_plus, 1.0)]
    theta0, theta1, q2, total = start.theta0, start.theta1, _q2(start), 0.0
    for delta in sweeps:
        for q_held, direction in order:
            steps: list[Segment] = []
            if q2 != q_held:
                steps.append(ElbowSegment(k, theta0, theta1, q2, q_held, 1.0))
            steps.append(LockedElbowSegment(k, steps[-1].theta0_end if steps else theta0, theta1,
                                            direction * delta, q_held, 1.0))  # fmt: skip
            for seg in steps:
                total += Trajectory((seg,)).shortest_duration(TORQUE, None)
            theta0, theta1, q2 = steps[-1].theta0_end, theta1 + direction * delta, q_held
    final = solver.plan(
        _mid(theta0, start.theta1, q2), goal, method=Method.THREE_STEP, objective=Objective.MIN_TIME,
        limits=Limits(torque=TORQUE), samples=11, allow_cycles=False,
    )  # fmt: skip
    if not final.success or final.plan is None:
        return None
    return total + final.plan.duration


@pytest.mark.parametrize("theta0_deg", [180.0, 300.0])
def test_min_time_beats_a_scan_over_cycle_counts_and_sweeps(theta0_deg: float) -> None:
    """No manoeuvre of a scan (1 to 2 more cycles than the least, equal sweeps and full-plus-remainder
    sweeps on a grid, both orders) is shorter than the planner's min_time plan (0.1% slack: the scan's
    grid and the planner's search)."""
    goal = goal_a(theta0_deg)
    plan = ok_plan(solver.plan(START_A, goal, objective=Objective.MIN_TIME, limits=Limits(torque=TORQUE)))
    least = reference_least(REF, START_A, goal, math.pi)
    best = math.inf
    tried = 0
    for n in range(least, least + 3):
        for x in np.linspace(0.05, 1.0, 20) * math.pi:
            for sweeps in ([float(x)] * n, [math.pi] * (n - 1) + [float(x)]):
                for plus_first in (True, False):
                    t = _scan_time(START_A, goal, sweeps, plus_first)
                    if t is not None:
                        tried += 1
                        best = min(best, t)
    assert tried >= 20
    assert plan.duration <= best * (1 + 1e-3), f"planner {plan.duration:.6g} s, scan {best:.6g} s"


# --------------------------------------------------------------------------------------------------
# Seeded random systems and targets


@settings(SETTINGS, max_examples=40)
@given(
    valid_systems(min_l2=0.1),
    st.sampled_from([1.0, -1.0]),
    st.floats(0.1, math.pi - 0.1),
    st.floats(0.1, math.pi - 0.1),
    st.floats(-2.0, 2.0),
    st.sampled_from([1.0, -1.0]),
    st.one_of(st.sampled_from([0.0, 1.0, 2.0]), st.floats(0.0, 5.0)),
    st.floats(0.5, math.pi),
)
# found by this test: a final approach of 6e-8 rad turns rounding in θ0 into an elbow cosine past the
# extreme (it was refused "misses the goal")
@example(
    ((0.5, 104.587, 0.58769, 0.0), (326.84, 189.52, 1.0804, 0.98248), (1822.63, 441.14, 0.65116, 0.88217)),
    1.0, 2.184914571949754, 2.1384793530713475, 5.96e-8, 1.0, 1.0, 2.9713933963293337,
)  # fmt: skip
def test_random_multi_step_plans_reach_their_goals_with_the_least_cycles(
    params: SystemParams,
    sigma: float,
    q2_in: float,
    q2_fin: float,
    d1: float,
    side: float,
    beyond: float,
    sweep: float,
) -> None:
    """Random systems and targets: every multi-step plan reaches its goal (momentum by quadrature, end
    effector, rest) and uses exactly the reference's least count of cycles. The target lies ``beyond``
    largest cycle rotations (reference: 4 α3/α0 · S) past a tight bound (whole numbers: exactly on the
    reach of that many cycles)."""
    ref = reference_coefficients(params)
    system = make_system(params)
    d1 = max(-sweep, min(sweep, d1))
    start = JointConfig(0.3, 0.2, 0.2 + sigma * q2_in)
    h = 2 * ref.alpha3 / ref.alpha0
    middle = ref.delta_theta02(sigma * q2_in, sigma * q2_fin) - (ref.alpha1 + ref.alpha2) / ref.alpha0 * d1
    d0 = middle + side * (h * abs(d1) + beyond * 2 * h * sweep)
    goal = JointConfig(0.3 + d0, 0.2 + d1, 0.2 + d1 + sigma * q2_fin)
    result = solver.plan(start, goal, system=system, method=Method.MULTI_STEP, max_sweep=sweep, samples=51)
    plan = ok_plan(result)
    least = reference_least(ref, start, goal, sweep)
    note(f"cycles {plan.cycles}, least {least}")
    assert plan.cycles == least
    scale = max(1.0, (ref.alpha1 + ref.alpha2 + 2 * ref.alpha3) / ref.alpha0, abs(goal.theta0))
    assert abs(plan.goal.theta0 - goal.theta0) <= 1e-9 * scale
    assert_boundary_conditions(plan, ref, _tuple(start), _tuple(goal), theta0_scale=scale)
    assert_continuous(plan)
    assert_momentum_quadrature(plan, ref, tol=1e-6 + 1e-9 * scale)
    xe, ye = end_effector(ref, *_tuple(goal))
    assert abs(plan.samples.x_e[-1] - xe) <= 1e-7 * max(1.0, scale) and abs(plan.samples.y_e[-1] - ye) <= 1e-6


def test_more_cycles_than_a_plan_may_hold_are_refused() -> None:
    """Δθ0 = 10⁵° would need about 700 cycles (144.76° each): refused at once, naming the count."""
    result = solver.plan(START_A, goal_a(1e5))
    assert result.status is PlanStatus.OUTSIDE_BOUNDS and "cycles would reach it" in result.message


# --------------------------------------------------------------------------------------------------
# Feasibility


@pytest.mark.parametrize("theta0_deg", [120.0, 180.0, 300.0, -120.0, -300.0])
def test_feasibility_says_multi_step_with_the_least_count(theta0_deg: float) -> None:
    """Beyond the tight bounds: verdict multi_step, the least count (reference bound) and the largest
    rotation per cycle 4 α3/α0 · S; the plan then uses exactly that count."""
    goal = goal_a(theta0_deg)
    for sweep in (math.pi, math.pi / 2):
        report = solver.feasibility(System.table1(), START_A, goal, max_sweep=sweep)
        assert report.verdict is solver.Verdict.MULTI_STEP and not report.within_bounds
        assert report.cycles is not None and report.cycles.feasible
        assert report.cycles.cycles == reference_least(REF, START_A, goal, sweep)
        assert report.cycles.per_cycle == pytest.approx(4 * REF.alpha3 / REF.alpha0 * sweep, rel=1e-12)
        assert f"{report.cycles.cycles} cycle(s)" in report.reason
        plan = ok_plan(solver.plan(START_A, goal, max_sweep=sweep, samples=11))
        assert plan.cycles == report.cycles.cycles


def test_feasibility_keeps_single_and_three_step_verdicts() -> None:
    """Within the bounds the verdict is unchanged (example A: single_step) and the count is 0."""
    report = solver.feasibility(System.table1(), START_A, goal_a(0.0))
    assert report.verdict is solver.Verdict.SINGLE_STEP
    assert report.cycles is not None and report.cycles.cycles == 0


def test_feasibility_without_cycles_is_todays_answer() -> None:
    """allow_cycles False: infeasible with the bound's sentence, as before cycles existed."""
    goal = goal_a(180.0)
    report = solver.feasibility(System.table1(), START_A, goal, allow_cycles=False)
    bounds = solver.base_rotation_bounds(System.table1(), START_A, goal)
    assert report.verdict is solver.Verdict.INFEASIBLE and report.cycles is None
    assert report.reason == bounds.check(goal.theta0 - START_A.theta0).describe()


def test_feasibility_infeasible_when_cycles_cannot_help() -> None:
    """max_sweep 60° < |Δθ1| = 90°: no count respects the cap; infeasible, saying why."""
    report = solver.feasibility(System.table1(), START_A, goal_a(180.0), max_sweep=math.radians(60.0))
    assert report.verdict is solver.Verdict.INFEASIBLE and "max_sweep" in report.reason


def test_feasibility_of_an_orientation() -> None:
    """θ0 = 360° as an orientation: one smooth step reaches 0°."""
    report = solver.feasibility(System.table1(), START_A, goal_a(360.0), attitude=Attitude.ORIENTATION)
    assert report.verdict is solver.Verdict.SINGLE_STEP
    assert report.goal.theta0 == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("theta0_deg", [-120.0, 180.0])
def test_refine_turns_the_stop_and_go_manoeuvre_into_one_motion(theta0_deg: float) -> None:
    """refine with min_torque_squared: one continuous collocation motion (θ1 reversing without stopping)
    warm-started from the multi-step plan, less ∫τ² and peak torque (the message says how much), the
    goal reached and the momentum equation integrated by solve_ivp within 1e-6 rad."""
    goal = goal_a(theta0_deg)
    warm = ok_plan(solver.plan(START_A, goal, objective=Objective.MIN_TORQUE_SQUARED, samples=51))
    result = solver.plan(START_A, goal, objective=Objective.MIN_TORQUE_SQUARED, refine=True, samples=51)
    plan = ok_plan(result)
    assert plan.method is Method.MULTI_STEP and plan.cycles == warm.cycles
    assert len(plan.trajectory.segments) == 1
    assert plan.effort < 0.5 * warm.effort and max(plan.peak_torque) < max(warm.peak_torque)
    assert "% less" in result.message
    rates = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 2001)).d_theta1
    assert rates.max() > 1e-3 and rates.min() < -1e-3  # θ1 reverses
    ends = plan.trajectory.evaluate(np.array([0.0, plan.duration]))
    for i, config in enumerate((START_A, goal)):  # at rest at both ends (free-form: accelerations free)
        assert np.allclose(
            [ends.theta0[i], ends.theta1[i], ends.theta2[i]], _tuple(config), rtol=0.0, atol=1e-7
        )
        assert max(abs(ends.d_theta0[i]), abs(ends.d_theta1[i]), abs(ends.d_theta2[i])) <= 1e-7
    xe, ye = end_effector(REF, *_tuple(goal))
    assert abs(ends.x_e[1] - xe) <= 1e-7 and abs(ends.y_e[1] - ye) <= 1e-7
    assert_momentum_ivp(plan, REF, n=401, tol=1e-6)


def test_a_vanishing_sweep_is_an_answer_not_an_overflow() -> None:
    """max_sweep 1e-300 rad: no count respects it (|Δθ1| is larger); feasibility says infeasible."""
    report = solver.feasibility(System.table1(), START_A, goal_a(180.0), max_sweep=1e-300)
    assert report.verdict is solver.Verdict.INFEASIBLE
    cap = solver.cycle_capacity(System.table1(), solver.CycleRange(0.0, math.pi, 1e-300))
    assert solver.least_cycles(cap, 10.0, 0.0) is None
