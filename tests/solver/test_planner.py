"""solver.plan: the flow, the fallbacks, the refusals, and seeded random requests."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import solver
import solver.planner as planner_module
from solver import (
    AttitudeWindow,
    Body,
    InputError,
    JointConfig,
    Limits,
    Method,
    Objective,
    PlanResult,
    PlanStatus,
    SolverSettings,
    System,
)
from tests.paper_cases import CASES, TABLE1

r = math.radians


def _momentum_and_goal_checks(result: PlanResult, system: System, goal_theta0: float | None) -> None:
    """Independent checks of a successful plan: θ0 integrated from the momentum equation on a dense
    grid (trapezoid) matches θ0 from the plan; rest at both ends; the goal is reached."""
    assert result.plan is not None
    k = system.coefficients
    t = np.linspace(0.0, result.plan.duration, 20001)
    m = result.plan.trajectory.evaluate(t)
    for arr in (m.theta0, m.theta1, m.theta2, m.tau1, m.tau2):
        assert np.all(np.isfinite(arr))
    c2 = np.cos(m.theta2 - m.theta1)
    rate0 = -((k.alpha1 + k.alpha3 * c2) * m.d_theta1 + (k.alpha2 + k.alpha3 * c2) * m.d_theta2) / k.alpha0
    integrated = m.theta0[0] + np.concatenate(([0.0], np.cumsum(0.5 * (rate0[1:] + rate0[:-1]) * np.diff(t))))
    assert np.max(np.abs(integrated - m.theta0)) < 1e-5
    assert abs(m.d_theta1[0]) + abs(m.d_theta2[0]) + abs(m.d_theta1[-1]) + abs(m.d_theta2[-1]) < 1e-9
    g = result.plan.goal
    assert m.theta1[-1] == pytest.approx(g.theta1, abs=1e-9)
    assert math.cos(m.theta2[-1] - g.theta2) == pytest.approx(1.0, abs=1e-12)
    if goal_theta0 is not None:
        assert m.theta0[-1] == pytest.approx(goal_theta0, abs=1e-8)
    assert m.theta0[-1] == pytest.approx(result.plan.theta0_final, abs=1e-8)
    cert = result.plan.certificate
    assert cert.satisfied and cert.exact
    assert cert.x_min - 1e-9 <= float(np.min(c2)) and float(np.max(c2)) <= cert.x_max + 1e-9


def test_three_step_fallback_reaches_the_goal_exactly() -> None:
    start, goal = CASES["A"]
    bounds = solver.base_rotation_bounds(TABLE1, start, goal)
    target = start.theta0 + bounds.tight.hi - r(1.0)
    result = solver.plan(start, JointConfig(target, goal.theta1, goal.theta2))
    assert result.success, result.message
    assert result.plan is not None and result.plan.method is Method.THREE_STEP
    _momentum_and_goal_checks(result, TABLE1, target)
    forced = solver.plan(start, JointConfig(target, goal.theta1, goal.theta2), method=Method.SINGLE_STEP)
    assert forced.status is PlanStatus.NO_SINGLE_STEP_SOLUTION


@pytest.mark.parametrize(
    "objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED, Objective.MIN_TIME]
)
def test_three_step_split_follows_the_objective(objective: Objective) -> None:
    start, goal = CASES["A"]
    bounds = solver.base_rotation_bounds(TABLE1, start, goal)
    far = JointConfig(start.theta0 + bounds.tight.lo + r(0.5), goal.theta1, goal.theta2)
    limits = Limits(torque=(1.0, 1.0)) if objective is Objective.MIN_TIME else Limits()
    result = solver.plan(start, far, objective=objective, limits=limits, method=Method.THREE_STEP)
    assert result.success and result.plan is not None
    _momentum_and_goal_checks(result, TABLE1, far.theta0)
    if objective is Objective.MIN_TIME:
        assert max(result.plan.peak_torque) == pytest.approx(1.0, rel=1e-3)
    if objective is Objective.MIN_PEAK_TORQUE:
        # Equalised peaks: every step's peak equals the plan's peak (1/T² scaling).
        peaks = []
        for seg in result.plan.trajectory.segments:
            mm = seg.evaluate(np.linspace(0.0, seg.duration, 2001))
            peaks.append(max(np.max(np.abs(mm.tau1)), np.max(np.abs(mm.tau2))))
        assert max(peaks) == pytest.approx(min(peaks), rel=1e-6)


def test_outside_bounds_is_refused_before_any_solver(monkeypatch: pytest.MonkeyPatch) -> None:
    calls: list[str] = []

    def forbidden(name: str) -> Any:
        def fail(*args: Any, **kwargs: Any) -> Any:
            calls.append(name)
            raise AssertionError(f"{name} ran")

        return fail

    for name in ("single_step_range", "optimise_single_step", "plan_three_step_optimised"):
        monkeypatch.setattr(planner_module, name, forbidden(name))
    start, goal = CASES["A"]
    far = JointConfig(r(95.0) + start.theta0, goal.theta1, goal.theta2)
    result = solver.plan(start, far, allow_cycles=False)
    assert result.status is PlanStatus.OUTSIDE_BOUNDS
    assert "upper tight bound" in result.message and "beyond" in result.message
    window = solver.plan(start, goal, goal_attitude=AttitudeWindow(r(60.0), r(70.0)), allow_cycles=False)
    assert window.status is PlanStatus.OUTSIDE_BOUNDS
    assert calls == []


def test_example_c_plans_the_locked_elbow_and_refuses_the_rounded_value() -> None:
    result = solver.plan(*CASES["C"])
    assert result.success, result.message
    assert result.plan is not None and result.plan.b4 == 0.0
    _momentum_and_goal_checks(result, TABLE1, CASES["C"][1].theta0)
    start, goal = CASES["C"]
    rounded = solver.plan(start, JointConfig(r(-50.18), goal.theta1, goal.theta2), allow_cycles=False)
    assert rounded.status is PlanStatus.OUTSIDE_BOUNDS
    assert "-50.177" in rounded.message


def test_inner_attitude_with_locked_ends_uses_three_steps() -> None:
    start, goal = CASES["C"]
    result = solver.plan(start, JointConfig(r(-30.0), goal.theta1, goal.theta2))
    assert result.success and result.plan is not None
    assert result.plan.method is Method.THREE_STEP
    _momentum_and_goal_checks(result, TABLE1, r(-30.0))


def test_elbow_sign_change_uses_three_steps() -> None:
    start = JointConfig(0.0, r(10.0), r(40.0))
    goal = JointConfig(r(-5.0), r(60.0), r(20.0))  # q2: +30° → −40°
    single = solver.plan(start, goal, method=Method.SINGLE_STEP)
    assert single.status is PlanStatus.ELBOW_SIGN_CHANGE
    result = solver.plan(start, goal)
    assert result.success and result.plan is not None
    assert result.plan.method is Method.THREE_STEP
    _momentum_and_goal_checks(result, TABLE1, goal.theta0)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"objective": Objective.FIXED_B4}, "b4"),
        ({"b4": 1.0}, "b4"),
        ({"objective": Objective.MIN_TIME}, "limits.torque"),
        ({"duration": 0.0}, "duration"),
        ({"duration": math.nan}, "duration"),
        ({"samples": 1}, "samples"),
        ({"objective": Objective.FIXED_B4, "b4": math.inf}, "b4"),
    ],
)
def test_bad_requests_name_the_field(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(InputError) as err:
        solver.plan(*CASES["A"], **kwargs)
    assert err.value.field == field


def test_bad_limits_name_the_field() -> None:
    with pytest.raises(InputError) as err:
        Limits(torque=(1.0, -1.0))
    assert err.value.field == "limits.torque[1]"


def _random_system(rng: np.random.Generator) -> System:
    return System(
        (
            Body(float(rng.uniform(50, 1000)), float(rng.uniform(5, 300)), float(rng.uniform(0.2, 2.0)), 0.0),
            Body(float(rng.uniform(5, 100)), float(rng.uniform(0.5, 10)), float(rng.uniform(0.1, 1.0)),
                 float(rng.uniform(0.1, 1.0))),
            Body(float(rng.uniform(5, 100)), float(rng.uniform(0.5, 10)), float(rng.uniform(0.1, 1.0)),
                 float(rng.uniform(0.0, 1.0))),
        )
    )  # fmt: skip


def test_seeded_random_requests_are_checked_plans_or_explicit_statuses() -> None:
    """300 seeded random requests (random systems, endpoints, objectives): no exception escapes;
    every success passes the independent momentum check and the exact certificate; every solve
    respects its iteration and time limits."""
    rng = np.random.default_rng(20261213)
    settings = SolverSettings()
    statuses: dict[str, int] = {}
    for _ in range(300):
        system = _random_system(rng)
        sign = 1.0 if rng.random() < 0.5 else -1.0
        start = JointConfig(float(rng.uniform(-1, 1)), float(rng.uniform(-3, 3)), 0.0)
        start = JointConfig(start.theta0, start.theta1, start.theta1 + sign * float(rng.uniform(0.05, 3.0)))
        d1 = float(rng.uniform(-2.5, 2.5))
        q2_goal = (
            sign * float(rng.uniform(0.05, 3.0))
            if rng.random() < 0.85
            else -sign * float(rng.uniform(0.05, 3.0))
        )
        goal_core = JointConfig(0.0, start.theta1 + d1, start.theta1 + d1 + q2_goal)
        bounds = solver.base_rotation_bounds(system, start, goal_core)
        pick = float(rng.uniform(-0.2, 1.2))
        theta0 = start.theta0 + bounds.tight.lo + pick * bounds.tight.width
        goal = JointConfig(theta0, goal_core.theta1, goal_core.theta2)
        objective = [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED, Objective.MIN_TIME][
            int(rng.integers(3))
        ]
        limits = Limits(torque=(1.0, 2.0)) if objective is Objective.MIN_TIME else Limits()
        free = rng.random() < 0.2
        result = solver.plan(start, goal, system=system, objective=objective, limits=limits,
                             goal_attitude=AttitudeWindow.free() if free else None, samples=51,
                             allow_cycles=False)  # fmt: skip
        statuses[result.status.value] = statuses.get(result.status.value, 0) + 1
        assert result.status.message
        if result.solver.name == "ipopt":
            assert result.solver.iterations <= settings.max_iter
            assert result.solver.solve_time <= settings.max_cpu_time * 1.5 + 0.5
        inside = 0.0 <= pick <= 1.0
        if not inside and not free:
            assert result.status is PlanStatus.OUTSIDE_BOUNDS
            continue
        assert result.success, (result.status, result.message)
        _momentum_and_goal_checks(result, system, None if free else theta0)
    assert statuses.get("ok", 0) > 200


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"u_degree": 9}, "u_degree"),
        ({"u_degree": 3}, "u_degree"),
        ({"w_extra": 5}, "w_extra"),
        ({"w_extra": -1}, "w_extra"),
        ({"objective": Objective.FIXED_B4, "b4": 1.0, "u_degree": 5}, "u_degree"),
        ({"refine": True}, "refine"),
    ],
)
def test_family_and_refine_options_are_validated(kwargs: dict[str, Any], field: str) -> None:
    with pytest.raises(InputError) as err:
        solver.plan(*CASES["A"], **kwargs)
    assert err.value.field == field


def test_richer_family_and_refinement_through_plan() -> None:
    """plan() wires the richer families and the refinement: each lowers ∫τ² and passes the checks."""
    paper = solver.plan(*CASES["A"], objective=Objective.MIN_TORQUE_SQUARED)
    rich = solver.plan(*CASES["A"], objective=Objective.MIN_TORQUE_SQUARED, u_degree=6, w_extra=2)
    refined = solver.plan(*CASES["A"], objective=Objective.MIN_TORQUE_SQUARED, refine=True)
    for result in (paper, rich, refined):
        assert result.success, result.message
    assert paper.plan is not None and rich.plan is not None and refined.plan is not None
    assert rich.plan.trajectory.segments[0].kind is solver.SegmentKind.POLYNOMIAL
    assert refined.plan.trajectory.segments[0].kind is solver.SegmentKind.COLLOCATION
    assert refined.plan.effort < rich.plan.effort < paper.plan.effort
    _momentum_and_goal_checks(rich, TABLE1, CASES["A"][1].theta0)
    assert refined.plan.samples.theta0[-1] == pytest.approx(CASES["A"][1].theta0, abs=1e-8)
    assert not refined.plan.certificate.exact and refined.plan.certificate.satisfied


def test_fixed_attitude_plans_start_from_the_exact_interval(monkeypatch: pytest.MonkeyPatch) -> None:
    """With θ0_fin fixed, the 1-D feasibility map is the exact b4 interval: no LP runs for a plan whose
    single step exists, and the optimum is the same as from the LP's centre through the window path
    (whose x rows and time grid measure the peak less exactly: its peak is at most 1e-5 higher)."""
    theta = CASES["B"][1].theta0
    reference = solver.plan(*CASES["B"], goal_attitude=AttitudeWindow(theta, theta))  # the LP's centre

    def no_lp(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("the LP ran")

    monkeypatch.setattr(planner_module, "single_step_range", no_lp)
    result = solver.plan(*CASES["B"])
    assert result.success and result.plan is not None and reference.plan is not None
    assert result.plan.b4 == pytest.approx(reference.plan.b4, rel=1e-5)
    peak, ref_peak = max(result.plan.peak_torque), max(reference.plan.peak_torque)
    assert ref_peak * (1.0 - 1e-5) <= peak <= ref_peak * (1.0 + 1e-9)


def test_a_fixed_b4_that_no_single_step_takes_says_why_three_steps_were_planned() -> None:
    """fixed_b4 under method auto: b4 = 1e9 breaks |x(w)| <= 1 on example A (x reaches about ±2.8e7), so
    the planner falls back to the three-step manoeuvre, whose steps choose their own b4. The answer says
    so: the given b4 and the single step's own refusal are in its message (it once read as if the given
    b4 had been flown)."""
    start, goal = CASES["A"]
    single = solver.plan(start, goal, objective=Objective.FIXED_B4, b4=1e9, method=Method.SINGLE_STEP)
    assert single.status is PlanStatus.RESTRICTION_VIOLATED
    result = solver.plan(start, goal, objective=Objective.FIXED_B4, b4=1e9)
    assert result.success and result.plan is not None
    assert result.plan.method is Method.THREE_STEP and result.plan.b4 is None
    assert "b4 = 1e+09 was not planned" in result.message
    assert single.message in result.message
    _momentum_and_goal_checks(result, TABLE1, goal.theta0)
    # a b4 that one step takes is flown as given, with no such note
    given = solver.plan(start, goal, objective=Objective.FIXED_B4, b4=-15.0)
    assert given.plan is not None and given.plan.method is Method.SINGLE_STEP and given.plan.b4 == -15.0
    assert "not planned" not in given.message
