"""solver.certify: the exact range of x(w) (docs/method.md fact 2), compared with dense evaluations of the
quartic solved independently here, including a violation that a coarse grid misses."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.optimize import brentq, minimize_scalar

from solver import (
    JointConfig,
    PlanStatus,
    SingleStepProblem,
    System,
    certify,
    plan_single_step,
    resolve_endpoints,
)
from tests.solver.checks import assert_boundary_conditions, assert_finite_samples, ok_plan
from tests.solver.independent import (
    TABLE1,
    paper_endpoints,
    quartic_coefficients,
    reference_coefficients,
    x_of_w,
)

SYS = System.table1()
REF = reference_coefficients(TABLE1)
START_A, GOAL_A = paper_endpoints("A")
W_A = np.linspace(START_A.theta1, GOAL_A.theta1, 100_001)


def _x(b4: float, w: np.ndarray, theta0_fin: float = 0.0) -> np.ndarray:
    return x_of_w(REF, quartic_coefficients(REF, START_A, GOAL_A.theta1, GOAL_A.theta2, theta0_fin, b4), w)


def _true_max(b4: float) -> tuple[float, float]:
    """max x over [w_fin, w_in] by a dense grid refined with a bounded scalar search: (x_max, w_at_max)."""
    i = int(np.argmax(_x(b4, W_A)))
    lo, hi = W_A[max(i - 1, 0)], W_A[min(i + 1, W_A.size - 1)]
    res = minimize_scalar(
        lambda w: -float(_x(b4, np.array([w]))[0]),
        bounds=(min(lo, hi), max(lo, hi)),
        method="bounded",
        options={"xatol": 1e-12},
    )
    return -float(res.fun), float(res.x)


def test_coarse_grid_misses_a_violation_that_certify_catches() -> None:
    """Example A (θ0_fin = 0): b4 just above the largest feasible value pushes max x to 1 + 1e-7 at one
    interior w*. A 101-point grid over w sees max x < 1; certify() reports the violation at w*, and the
    plan is refused."""
    excess = 1e-7
    b4 = brentq(lambda b: _true_max(b)[0] - (1.0 + excess), 15.0, 30.0, xtol=1e-13)
    x_peak, w_peak = _true_max(b4)
    assert x_peak == pytest.approx(1.0 + excess, abs=1e-12)
    coarse = np.linspace(START_A.theta1, GOAL_A.theta1, 101)
    assert float(np.max(np.abs(_x(b4, coarse)))) < 1.0  # the grid misses it
    assert float(np.max(_x(b4, W_A))) > 1.0  # a dense evaluation does not
    problem = SingleStepProblem(SYS, *resolve_endpoints(SYS, START_A, GOAL_A))
    cert = problem.certificate(b4, 0.0)
    assert cert.exact and not cert.satisfied
    assert cert.x_max == pytest.approx(1.0 + excess, abs=1e-10)
    assert cert.margin == pytest.approx(-excess, abs=1e-10)
    assert cert.w_at_max == pytest.approx(w_peak, abs=1e-5)
    result = plan_single_step(SYS, START_A, GOAL_A, b4=b4)
    assert result.status is PlanStatus.RESTRICTION_VIOLATED
    assert result.plan is None


def test_just_inside_the_feasible_b4_is_planned_without_nan() -> None:
    """The same boundary from inside (max x = 1 − 1e-7): certified, planned, finite everywhere, reaches
    the goal."""
    b4 = brentq(lambda b: _true_max(b)[0] - (1.0 - 1e-7), 15.0, 30.0, xtol=1e-13)
    problem = SingleStepProblem(SYS, *resolve_endpoints(SYS, START_A, GOAL_A))
    cert = problem.certificate(b4, 0.0)
    assert cert.satisfied and cert.margin == pytest.approx(1e-7, abs=1e-10)
    plan = ok_plan(plan_single_step(SYS, START_A, GOAL_A, b4=b4, samples=2001))
    assert_finite_samples(plan)
    dense = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 100_001))
    for arr in (dense.theta0, dense.q2, dense.d_q2, dense.dd_q2, dense.tau1, dense.tau2):
        assert np.all(np.isfinite(arr))
    assert np.all(np.abs(np.cos(dense.q2)) <= 1.0)
    assert_boundary_conditions(
        plan, REF, (START_A.theta0, START_A.theta1, START_A.theta2), (0.0, GOAL_A.theta1, GOAL_A.theta2)
    )


@pytest.mark.parametrize("b4", [-60.0, -42.0, -15.0, 0.0, 10.0, 21.0, 40.0, 250.0])
@pytest.mark.parametrize("theta0_fin", [-0.3, 0.0, 0.4])
def test_certify_extremes_match_a_dense_evaluation(b4: float, theta0_fin: float) -> None:
    """certify() of example A's quartic for many (b4, θ0_fin) equals min/max of x on 1e5 points (to 1e-8) and
    is never inside them (it is exact, not sampled); satisfied ⇔ max|x| <= 1 on the dense
    grid (away from 1)."""
    problem = SingleStepProblem(SYS, *resolve_endpoints(SYS, START_A, GOAL_A))
    cert = certify(problem.path(b4, theta0_fin))
    x = _x(b4, W_A, theta0_fin)
    assert cert.exact
    assert cert.x_max == pytest.approx(float(x.max()), abs=1e-8)
    assert cert.x_min == pytest.approx(float(x.min()), abs=1e-8)
    assert cert.x_max >= float(x.max()) - 1e-12
    assert cert.x_min <= float(x.min()) + 1e-12
    worst = float(np.max(np.abs(x)))
    assert cert.margin == pytest.approx(1.0 - worst, abs=1e-8)
    if abs(worst - 1.0) > 1e-6:
        assert cert.satisfied == (worst < 1.0)
    i_max, i_min = int(np.argmax(x)), int(np.argmin(x))
    assert cert.w_at_max == pytest.approx(float(W_A[i_max]), abs=1e-3)
    assert cert.w_at_min == pytest.approx(float(W_A[i_min]), abs=1e-3)


def test_certificate_of_a_monotone_x() -> None:
    """With b4 = 0 the derivative of x is linear in w; extremes at the ends when it has no interior root.
    Checked for a step from q2 = 20° to 100°: the certificate equals the dense range."""
    start = JointConfig(0.0, 0.0, math.radians(20.0))
    goal = JointConfig(-0.3, 1.0, 1.0 + math.radians(100.0))
    problem = SingleStepProblem(SYS, *resolve_endpoints(SYS, start, goal))
    for th in np.linspace(-0.8, 0.2, 11):
        cert = certify(problem.path(0.0, float(th)))
        coef = quartic_coefficients(REF, start, goal.theta1, goal.theta2, float(th), 0.0)
        x = x_of_w(REF, coef, np.linspace(0.0, 1.0, 100_001))
        assert cert.x_max == pytest.approx(float(x.max()), abs=1e-8)
        assert cert.x_min == pytest.approx(float(x.min()), abs=1e-8)
