"""The limit-aware bounds (docs/method.md fact 8) against a brute-force search over random monotone paths,
and their ends attained by the three-step manoeuvre, through ``solver.feasibility`` and ``solver.plan``.

Each path has θ1 monotonic from θ1_in to θ1_fin and q2(θ1) random within the q2 range (or above the
keep-out disc's least cos q2) between the endpoints' q2; its Δθ0 comes from integrating the momentum
equation α0 dθ0 + (α1 + α3 cos q2) dθ1 + (α2 + α3 cos q2) dθ2 = 0 numerically (tests/solver/independent.py
coefficients), not from the code's formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import JointConfig, Limits, Method
from tests.solver.checks import assert_momentum_quadrature, ok_plan
from tests.solver.independent import (
    TABLE1,
    FloatArray,
    Ref,
    SystemParams,
    make_system,
    reference_coefficients,
)
from tests.solver.limit_checks import assert_keeps, band_of

r = math.radians
#: Paths per case, and points along each (trapezoid rule on a piecewise-linear q2: error ~1e-9 rad).
PATHS, POINTS = 400, 4001
OTHER: SystemParams = ((150.0, 20.0, 0.6, 0.0), (25.0, 1.5, 0.4, 0.7), (12.0, 0.8, 0.9, 0.3))


def delta_theta0(ref: Ref, start: JointConfig, d_theta1: float, q2: FloatArray) -> float:
    """Δθ0 along θ1 = θ1_in + Δθ1 s, q2(s) given at POINTS evenly spaced s (trapezoid rule)."""
    s = np.linspace(0.0, 1.0, q2.size)
    theta1 = start.theta1 + d_theta1 * s
    theta2 = theta1 + q2
    c = np.cos(q2)
    rate = -(
        (ref.alpha1 + ref.alpha3 * c) * np.gradient(theta1, s)
        + (ref.alpha2 + ref.alpha3 * c) * np.gradient(theta2, s)
    )
    return float(np.trapezoid(rate / ref.alpha0, s))


def random_paths(
    rng: np.random.Generator, q2_in: float, q2_fin: float, q_lo: float, q_hi: float
) -> list[FloatArray]:
    """q2(s) piecewise linear through random knots in [q_lo, q_hi] (ends fixed at q2_in, q2_fin); half of
    them rush to one end of the range and hold it (the paths nearest the bounds)."""
    s = np.linspace(0.0, 1.0, POINTS)
    out = []
    for i in range(PATHS):
        k = int(rng.integers(3, 40))
        knots = rng.uniform(q_lo, q_hi, k)
        if i % 2:
            knots[:] = q_lo if i % 4 == 1 else q_hi
        values = np.concatenate(([q2_in], knots, [q2_fin]))
        out.append(np.interp(s, np.linspace(0.0, 1.0, values.size), values))
    return out


def q2_span(
    params: SystemParams, sigma: float, q2: tuple[float, float] | None, radius: float | None
) -> tuple[float, float]:
    """The q2 the limits allow on the branch ``sigma``, as an interval of q2."""
    lo_x, hi_x = band_of(params, q2, radius)
    a, b = math.acos(hi_x), math.acos(lo_x)
    return (a, b) if sigma > 0 else (-b, -a)


CASES = [
    # (system, start (θ0, θ1, θ2) [deg], goal θ1, θ2 [deg], q2 range [deg] or None, keep-out [m] or None)
    (TABLE1, (-50.0, 30.0, 60.0), (-60.0, 30.0), (20.0, 100.0), None),
    (TABLE1, (0.0, 50.0, 40.0), (80.0, -90.0), (-175.0, -5.0), None),
    (TABLE1, (0.0, -30.0, 20.0), (50.0, 110.0), None, 0.9),
    (TABLE1, (10.0, 0.0, 45.0), (70.0, 175.0), (30.0, 130.0), 1.0),
    (OTHER, (0.0, 20.0, 120.0), (-40.0, 30.0), (60.0, 140.0), None),
]


@pytest.mark.parametrize(("params", "start_deg", "goal_deg", "q2_deg", "radius"), CASES)
def test_random_monotone_paths_stay_within_the_limited_bounds_and_three_steps_attain_them(
    params: SystemParams,
    start_deg: tuple[float, float, float],
    goal_deg: tuple[float, float],
    q2_deg: tuple[float, float] | None,
    radius: float | None,
) -> None:
    """Every random path's Δθ0 lies in the limit-aware tight bounds (which lie in the paper's), the
    paths come within 3% of both ends, and the three-step manoeuvre reaches each end exactly within the
    limits (dense check, integrated momentum)."""
    ref, system = reference_coefficients(params), make_system(params)
    start = JointConfig(*(r(a) for a in start_deg))
    goal = JointConfig(start.theta0, r(goal_deg[0]), r(goal_deg[1]))
    q2 = (r(q2_deg[0]), r(q2_deg[1])) if q2_deg is not None else None
    limits = Limits(q2=q2, keep_out_radius=radius)
    bounds = solver.feasibility(system, start, goal, limits=limits, allow_cycles=False).bounds
    tight, paper = bounds.tight, bounds.paper
    assert paper.lo <= tight.lo + 1e-12 and tight.hi <= paper.hi + 1e-12
    q2_in, q2_fin = start.theta2 - start.theta1, goal.theta2 - goal.theta1
    span = q2_span(params, math.copysign(1.0, q2_in), q2, radius)
    rng = np.random.default_rng(12)
    d1 = goal.theta1 - start.theta1
    reached = np.array([delta_theta0(ref, start, d1, q) for q in random_paths(rng, q2_in, q2_fin, *span)])
    assert np.all(reached >= tight.lo - 1e-7) and np.all(reached <= tight.hi + 1e-7)
    assert reached.min() <= tight.lo + 0.03 * tight.width and reached.max() >= tight.hi - 0.03 * tight.width
    unlimited = solver.feasibility(system, start, goal, allow_cycles=False).bounds.tight
    assert unlimited.lo <= tight.lo + 1e-12 and tight.hi <= unlimited.hi + 1e-12
    assert tight.width < unlimited.width - 1e-3  # the limits bind
    for end in (tight.lo, tight.hi):
        target = JointConfig(start.theta0 + end, goal.theta1, goal.theta2)
        result = solver.plan(start, target, system=system, method=Method.THREE_STEP, limits=limits)
        plan = ok_plan(result)
        final = plan.trajectory.evaluate(np.array([plan.duration]))
        assert abs(float(final.theta0[0]) - target.theta0) <= 1e-9
        assert_keeps(plan, params, q2, radius)
        assert_momentum_quadrature(plan, ref, tol=1e-6)
