"""θ0_fin free in a window: the 2-D scan's start (solver/window_scan.py) and the binding rows' check
(solver/slot_bias.py), through ``solver.plan``; the window's map without the LP against the LP's.

Reference: the test's own nested search over the polygon of single steps, each step measured by the core
(``Trajectory.peaks``, the grid the plan reports its peaks on, or ``shortest_duration``): at each θ0_fin
the best b4 of the exact b4 interval (60 values, then a bounded scalar search around the best), and
over θ0_fin the best of 13 values across the reachable part of the window, then a bounded scalar search
around it. The plan must reach that optimum within 2e-5 (the slots' tolerance, docs/method.md fact 10),
end inside the window and pass the exact certificate.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import solver
from solver import (
    AttitudeWindow,
    JointConfig,
    Limits,
    Method,
    Objective,
    SingleStepProblem,
    resolve_endpoints,
)
from solver.feasibility import single_step_range
from solver.problem import SolverSettings
from solver.segments import Trajectory
from solver.window_scan import window_map
from tests.paper_cases import TABLE1
from tests.solver.step_requests import random_steps

DURATION = 10.0
HALF = 0.1  # the window's half-width [rad] (bench/plan_latency.py's window row)


def _bounded(cost: Callable[[float], float], grid: np.ndarray) -> float:
    """The least ``cost`` over ``grid``, then a bounded search between the best one's neighbours."""
    costs = np.array([cost(float(v)) for v in grid])
    i = int(np.argmin(costs))
    lo, hi = float(grid[max(i - 1, 0)]), float(grid[min(i + 1, grid.size - 1)])
    if hi <= lo:
        return float(costs[i])
    found = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9 * (hi - lo)})
    return min(float(costs[i]), float(found.fun))


def _searched(start: JointConfig, goal: JointConfig, window: AttitudeWindow, limits: Limits | None) -> float:
    """The test's nested search (module docstring): the least dense peak |τ| [N m], or with torque
    limits the shortest duration [s], over the single steps with θ0_fin in ``window``."""
    s, g = resolve_endpoints(TABLE1, start, goal)
    prob = SingleStepProblem(TABLE1, s, g)
    reach = solver.feasibility(TABLE1, start, goal, goal_attitude=window).single_step.theta0_final_range
    assert reach is not None
    t_lo, t_hi = max(window.lo, reach.lo), min(window.hi, reach.hi)

    def step_cost(b4: float, theta: float) -> float:
        if not prob.certificate(b4, theta).satisfied:
            return math.inf
        traj = Trajectory((prob.segment(b4, theta, DURATION),))
        if limits is not None and limits.torque is not None:
            return traj.shortest_duration(limits.torque, None)
        return max(traj.peaks()[0])

    def at_theta(theta: float) -> float:
        interval = prob.exact_b4_interval(theta)
        if interval is None or not interval.hi > interval.lo:
            return math.inf
        pad = 1e-6 * (interval.hi - interval.lo)
        b4s = np.linspace(interval.lo + pad, interval.hi - pad, 60)
        return _bounded(lambda b4: step_cost(b4, theta), b4s)

    pad = 1e-9 * (t_hi - t_lo)
    return _bounded(at_theta, np.linspace(t_lo + pad, t_hi - pad, 13))


def _window(goal: JointConfig) -> AttitudeWindow:
    return AttitudeWindow(goal.theta0 - HALF, goal.theta0 + HALF)


def _checked(result: solver.PlanResult, window: AttitudeWindow) -> solver.Plan:
    assert result.success and result.plan is not None, result.message
    plan = result.plan
    assert plan.certificate.satisfied
    assert window.lo <= plan.goal.theta0 <= window.hi
    return plan


@pytest.mark.parametrize("case", random_steps(5, seed=21), ids=lambda c: f"{c[1].theta0:.4f}")
def test_min_peak_torque_in_a_window_reaches_the_searched_optimum(
    case: tuple[JointConfig, JointConfig],
) -> None:
    window = _window(case[1])
    result = solver.plan(*case, duration=DURATION, goal_attitude=window, method=Method.SINGLE_STEP)
    plan = _checked(result, window)
    best = _searched(*case, window, None)
    assert max(plan.peak_torque) <= best * (1.0 + 2e-5), (max(plan.peak_torque), best)


@pytest.mark.parametrize("case", random_steps(2, seed=22), ids=lambda c: f"{c[1].theta0:.4f}")
def test_min_time_in_a_window_reaches_the_searched_optimum(case: tuple[JointConfig, JointConfig]) -> None:
    window, limits = _window(case[1]), Limits(torque=(5.0, 2.0))
    result = solver.plan(
        *case, objective=Objective.MIN_TIME, limits=limits, goal_attitude=window, method=Method.SINGLE_STEP
    )
    plan = _checked(result, window)
    best = _searched(*case, window, limits)
    assert plan.duration <= best * (1.0 + 2e-5), (plan.duration, best)


def test_a_binding_joint_rate_limit_holds_in_a_window() -> None:
    # example A's min_peak_torque optimum in its window turns the shoulder at 0.474 rad/s (the core's
    # dense grid): a limit 5% below binds, the scan ranks its points by the limit rows first, and the
    # plan keeps the limit at a higher peak torque
    start = JointConfig(math.radians(-50), math.radians(30), math.radians(60))
    goal = JointConfig(0.0, math.radians(-60), math.radians(30))
    window = _window(goal)
    free = _checked(solver.plan(start, goal, goal_attitude=window, method=Method.SINGLE_STEP), window)
    assert free.peak_joint_rate[0] == pytest.approx(0.4742, abs=1e-4)
    rate = 0.95 * free.peak_joint_rate[0]
    limits = Limits(joint_rate=(rate, 10.0))
    result = solver.plan(start, goal, goal_attitude=window, limits=limits, method=Method.SINGLE_STEP)
    limited = _checked(result, window)
    assert limited.peak_joint_rate[0] <= rate * (1.0 + 1e-9)
    assert max(limited.peak_torque) > max(free.peak_torque) * (1.0 + 1e-3)


@pytest.mark.parametrize("case", random_steps(6, seed=23), ids=lambda c: f"{c[1].theta0:.4f}")
def test_the_window_map_is_the_lp_maps_range_with_a_centre_inside(
    case: tuple[JointConfig, JointConfig],
) -> None:
    s, g = resolve_endpoints(TABLE1, *case)
    prob = SingleStepProblem(TABLE1, s, g)
    # a window across one end of the reachable range and one inside it
    reach = single_step_range(TABLE1, s, g, AttitudeWindow.free(), SolverSettings()).theta0_final_range
    assert reach is not None
    for window in (AttitudeWindow(reach.hi - 0.05, reach.hi + 0.05), _window(g)):
        quick = window_map(prob, window)
        lp = single_step_range(TABLE1, s, g, window, SolverSettings())
        assert quick is not None and quick.feasible and lp.theta0_final_range is not None
        assert quick.theta0_final_range is not None and quick.centre is not None
        assert quick.theta0_final_range.lo == pytest.approx(lp.theta0_final_range.lo, abs=1e-12)
        assert quick.theta0_final_range.hi == pytest.approx(lp.theta0_final_range.hi, abs=1e-12)
        b4, theta = quick.centre
        assert window.lo <= theta <= window.hi
        assert prob.certificate(b4, theta).satisfied


def test_a_window_beyond_the_reach_is_left_to_the_lp_map() -> None:
    start, goal = resolve_endpoints(TABLE1, *random_steps(1, seed=24)[0])
    prob = SingleStepProblem(TABLE1, start, goal)
    reach = single_step_range(TABLE1, start, goal, AttitudeWindow.free(), SolverSettings()).theta0_final_range
    assert reach is not None
    assert window_map(prob, AttitudeWindow(reach.hi + 0.01, reach.hi + 0.2)) is None
