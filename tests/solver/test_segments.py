"""Peak measurement of sampled motions (solver.segments.peak_of) and the quartic step's loads."""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import SingleStepProblem, resolve_endpoints
from solver.pencil import QuarticPencil
from solver.segments import QuarticSegment, peak_of
from tests.paper_cases import CASES, TABLE1


@pytest.mark.parametrize("phase", [0.0, 0.123, 0.4999, 1.7])
def test_parabolic_peak_is_much_closer_than_the_largest_sample(phase: float) -> None:
    """f(t) = 3 sin(5t + phase) − 1 on 1001 points: the true max |f| is 4 (sin = −1) or 2 (sin = 1)."""
    t = np.linspace(0.0, 2.0, 1001)
    f = 3.0 * np.sin(5.0 * t + phase) - 1.0
    dense = np.linspace(0.0, 2.0, 2_000_001)
    truth = float(np.max(np.abs(3.0 * np.sin(5.0 * dense + phase) - 1.0)))
    assert abs(peak_of(f) - truth) < 1e-9
    assert peak_of(f) >= float(np.max(np.abs(f)))


def test_the_peak_is_the_highest_refined_lobe_not_the_lobe_of_the_largest_sample() -> None:
    """Two lobes of nearly equal height (as min_time and min_peak_torque make them): the lobe whose
    sample is largest is not the one whose true top is highest."""
    t = np.linspace(0.0, 1.0, 1001)

    def f(tt: np.ndarray) -> np.ndarray:
        # a lobe at 0.2 sampled on its top, a 1e-6 higher lobe at 0.7005 sampled half a step off
        return np.exp(-(((tt - 0.2) / 0.05) ** 2)) + (1.0 + 1e-6) * np.exp(-(((tt - 0.7005) / 0.05) ** 2))

    truth = float(np.max(np.abs(f(np.linspace(0.0, 1.0, 2_000_001)))))
    assert int(np.argmax(f(t))) == 200  # the largest sample is the lower lobe's
    assert abs(peak_of(f(t)) - truth) < 1e-7
    assert abs(peak_of(-f(t)) - truth) < 1e-7


def test_a_min_time_steps_peak_is_the_top_of_its_narrow_lobe() -> None:
    """Table 1, the quartic step, min_time in a window: the |τ2| lobe at t/T = 0.4895 is narrow (1.9e-4
    of its height lost at the nearest of 1001 samples), and its parabola put the top 1.5e-6 low."""
    start = solver.JointConfig(-2.164050916016846, 2.043735590960308, 4.525990763126187)
    goal = solver.JointConfig(-0.39862119921798556, -2.089086413987597, -0.7439813282555563)
    result = solver.plan(
        start,
        goal,
        duration=5.0,
        objective=solver.Objective.MIN_TIME,
        limits=solver.Limits(torque=(0.758562398105557, 3.919070608885392)),
        goal_attitude=solver.AttitudeWindow(-0.7122551909348308, -0.367707025164956),
    )
    assert result.success and result.plan is not None
    plan = result.plan
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 200_001))
    dense = (float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
    for j in range(2):
        assert plan.peak_torque[j] >= dense[j] * (1.0 - 1e-9)


def test_peak_at_an_end_is_the_sample() -> None:
    t = np.linspace(0.0, 1.0, 11)
    assert peak_of(t**2) == 1.0
    assert peak_of(-(t**3)) == 1.0
    assert peak_of(np.zeros(5)) == 0.0


def test_a_pencils_loads_are_the_loads_of_each_step() -> None:
    """QuarticPencil.loads (the active-set scan's steps of many b4 at once, docs/method.md
    fact 1: x is affine in b4) against the motion of each step built on its own (``evaluate``, the
    plan's path) for example A at several b4 across its exact interval."""
    start, goal = CASES["A"]
    s, g = resolve_endpoints(TABLE1, start, goal)
    prob = SingleStepProblem(TABLE1, s, g)
    interval = prob.exact_b4_interval(g.theta0)
    assert interval is not None
    low, high = (prob.segment(b4, g.theta0, 10.0) for b4 in (interval.lo, interval.hi))
    assert isinstance(low, QuarticSegment) and isinstance(high, QuarticSegment)
    weights = np.array([0.05, 0.3, 0.5, 0.77, 0.95])
    t = np.linspace(0.0, 10.0, 57)
    got = QuarticPencil(low, (high,), t).loads(weights)
    for row, w in enumerate(weights):
        motion = prob.segment(interval.lo + w * (interval.hi - interval.lo), g.theta0, 10.0).evaluate(t)
        for value, want in zip(got, (motion.tau1, motion.tau2, motion.d_q1, motion.d_q2), strict=True):
            assert value.shape == (len(weights), len(t))
            np.testing.assert_allclose(value[row], want, rtol=1e-9, atol=1e-9 * float(np.max(np.abs(want))))
