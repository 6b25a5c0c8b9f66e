"""The feasibility map (LPs over the (b4, θ0_fin) polygon) against brute force and a second LP solver."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import solver
from solver import AttitudeWindow, SingleStepProblem, SolverSettings, resolve_endpoints
from solver.feasibility import LPStatus, PolygonMap, Verdict, polygon_map, single_step_range
from tests.paper_cases import CASES, PAPER_B4, TABLE1

SETTINGS = SolverSettings()


def _exact_worst(prob: SingleStepProblem, theta: float, guess: float) -> float:
    """min over b4 of max |x(w)| (exact certificate); max|x| is convex in b4 (fact 1)."""

    def worst(b4: float) -> float:
        c = prob.certificate(b4, theta)
        return max(abs(c.x_min), abs(c.x_max))

    span = 400.0
    res = minimize_scalar(worst, bounds=(guess - span, guess + span), method="bounded",
                          options={"xatol": 1e-9})  # fmt: skip
    return float(res.fun)


def _exact_theta_edge(prob: SingleStepProblem, inside: float, direction: float, guess: float) -> float:
    """Bisect on θ0_fin from a feasible value to the edge of the single-step range."""
    lo, hi = 0.0, 0.05
    while _exact_worst(prob, inside + direction * hi, guess) < 1.0:
        hi *= 2.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if _exact_worst(prob, inside + direction * mid, guess) < 1.0:
            lo = mid
        else:
            hi = mid
    return inside + direction * lo


@pytest.mark.parametrize("name", ["A", "B"])
def test_theta_range_agrees_with_brute_force(name: str) -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    rng = single_step_range(TABLE1, start, goal, AttitudeWindow.free(), SETTINGS)
    assert rng.feasible and rng.theta0_final_range is not None
    lp = rng.theta0_final_range
    exact_lo = _exact_theta_edge(prob, goal.theta0, -1.0, PAPER_B4[name])
    exact_hi = _exact_theta_edge(prob, goal.theta0, 1.0, PAPER_B4[name])
    # The LP keeps |x| <= 1 − 1e-3 on a grid: slightly inside the exact range, by well under 0.5°.
    assert exact_lo <= lp.lo + 1e-6 and lp.hi <= exact_hi + 1e-6
    assert lp.lo - exact_lo < math.radians(0.5)
    assert exact_hi - lp.hi < math.radians(0.5)


@pytest.mark.parametrize("name", ["A", "B"])
def test_free_attitude_plan_lies_in_lp_range(name: str) -> None:
    result = solver.plan(*CASES[name], goal_attitude=AttitudeWindow.free())
    assert result.success, result.message
    assert result.plan is not None
    report = solver.feasibility(TABLE1, *CASES[name], goal_attitude=AttitudeWindow.free())
    rng = report.single_step.theta0_final_range
    assert rng is not None
    assert rng.lo - 1e-9 <= result.plan.theta0_final <= rng.hi + 1e-9
    # Free θ0_fin can only help the objective.
    fixed = solver.plan(*CASES[name])
    assert fixed.plan is not None
    assert max(result.plan.peak_torque) <= max(fixed.plan.peak_torque) * (1 + 1e-6)


def test_window_is_respected() -> None:
    lo, hi = math.radians(5.0), math.radians(8.0)
    result = solver.plan(*CASES["A"], goal_attitude=AttitudeWindow(lo, hi))
    assert result.success and result.plan is not None
    assert lo - 1e-9 <= result.plan.theta0_final <= hi + 1e-9


@pytest.mark.parametrize("name", ["A", "B"])
def test_b4_interval_matches_the_exact_certificate(name: str) -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    rng = single_step_range(TABLE1, start, goal, None, SETTINGS)
    assert rng.b4_range is not None
    inside = np.linspace(rng.b4_range.lo, rng.b4_range.hi, 200)
    assert all(prob.certificate(float(b), goal.theta0).satisfied for b in inside)
    width = rng.b4_range.hi - rng.b4_range.lo
    # The interval is exact (tangency roots): its ends are where the certificate switches.
    eps = 1e-7 * width
    assert prob.certificate(rng.b4_range.lo + eps, goal.theta0).satisfied
    assert prob.certificate(rng.b4_range.hi - eps, goal.theta0).satisfied
    assert not prob.certificate(rng.b4_range.lo - eps, goal.theta0).satisfied
    assert not prob.certificate(rng.b4_range.hi + eps, goal.theta0).satisfied


@pytest.mark.parametrize("name", ["A", "B"])
@pytest.mark.parametrize("second", ["HIGHS", "SCIPY"])
def test_clarabel_agrees_with_a_second_solver(name: str, second: str) -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    answers = {}
    for backend in ("CLARABEL", second):
        pm = PolygonMap(SETTINGS.grid)
        pm.solver = backend
        pm.load(prob, SETTINGS.margin, AttitudeWindow.free())
        assert pm.solve(fixed=True) is LPStatus.OPTIMAL
        answers[backend] = (pm.theta_range(), pm.b4_range())
    (t1, b1), (t2, b2) = answers["CLARABEL"], answers[second]
    tol = 1e-6
    assert t1.lo == pytest.approx(t2.lo, abs=tol) and t1.hi == pytest.approx(t2.hi, abs=tol)
    assert b1.lo == pytest.approx(b2.lo, rel=tol, abs=tol) and b1.hi == pytest.approx(b2.hi, rel=tol, abs=tol)


def test_lps_are_dpp_and_resolve_without_recanonicalising() -> None:
    pm = polygon_map(SETTINGS.grid)
    assert pm.fixed_lp.is_dcp(dpp=True) and pm.window_lp.is_dcp(dpp=True)
    start, goal = resolve_endpoints(TABLE1, *CASES["A"])
    prob = SingleStepProblem(TABLE1, start, goal)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(2):
            pm.load(prob, SETTINGS.margin, AttitudeWindow.free())
            assert pm.solve(fixed=True) is LPStatus.OPTIMAL
    assert polygon_map(SETTINGS.grid) is pm


def test_empty_single_step_set_is_a_status() -> None:
    """Inside the tight bounds but beyond every single step: an explicit status, then three steps."""
    start, goal = resolve_endpoints(TABLE1, *CASES["A"])
    bounds = solver.base_rotation_bounds(TABLE1, start, goal)
    theta = start.theta0 + bounds.tight.hi - math.radians(1.0)
    far = solver.JointConfig(theta, goal.theta1, goal.theta2)
    report = solver.feasibility(TABLE1, start, far)
    assert report.within_bounds
    assert not report.single_step.feasible
    assert report.single_step.status is solver.PlanStatus.NO_SINGLE_STEP_SOLUTION
    assert report.single_step.b4_range is None
    assert report.verdict is Verdict.THREE_STEP


def test_outside_bounds_is_infeasible_with_reason() -> None:
    """Without cycles (allow_cycles False), beyond the tight bounds is infeasible, with the bound."""
    start, goal = CASES["A"]
    report = solver.feasibility(
        TABLE1, start, solver.JointConfig(math.radians(60.0), goal.theta1, goal.theta2), allow_cycles=False
    )
    assert report.verdict is Verdict.INFEASIBLE and report.cycles is None
    assert not report.within_bounds
    assert "upper tight bound" in report.reason


@pytest.mark.parametrize("name", ["A", "B"])
def test_exact_interval_without_a_starting_point_matches_the_map(name: str) -> None:
    """The tangency scan alone finds the same exact b4 interval as the LP-started search."""
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    rng = single_step_range(TABLE1, start, goal, None, SETTINGS)
    alone = prob.exact_b4_interval(goal.theta0)
    assert rng.b4_range is not None and alone is not None
    assert alone.lo == pytest.approx(rng.b4_range.lo, rel=1e-12)
    assert alone.hi == pytest.approx(rng.b4_range.hi, rel=1e-12)
    beyond = solver.JointConfig(goal.theta0 + math.radians(40.0), goal.theta1, goal.theta2)
    assert prob.exact_b4_interval(beyond.theta0) is None


@pytest.mark.parametrize("name", ["A", "B"])
def test_lp_b4_interval_agrees_with_the_exact_one(name: str) -> None:
    """The grid LP's b4 interval (|x| <= 1 − margin at grid points) and the exact interval (tangency
    roots) are computed independently; they agree to the grid's resolution (1% of the width here)."""
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    pm = polygon_map(SETTINGS.grid)
    pm.load(prob, SETTINGS.margin, AttitudeWindow.free())
    assert pm.solve(fixed=True) is LPStatus.OPTIMAL
    lp = pm.b4_range()
    exact = prob.exact_b4_interval(goal.theta0)
    assert exact is not None
    width = exact.hi - exact.lo
    assert abs(lp.lo - exact.lo) < 0.01 * width and abs(lp.hi - exact.hi) < 0.01 * width
    centre_b4, _ = pm.centre(fixed=True)
    assert exact.lo < centre_b4 < exact.hi
