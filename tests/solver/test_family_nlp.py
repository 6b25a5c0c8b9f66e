"""The richer families' NLP (solver/families/family_nlp.py) through ``solver.plan``: its peak-locating stage
runs scale-free and on a convexified Hessian.

Before that stage was convexified, IPOPT took Newton steps of 1e3-3e4 in the scaled coefficients along
flat directions; the QA round 4 reproducer below (Table 1, min_time under torque limits and a q1 range)
then ran 400 iterations and answered the paper family's 21.18 s, where the (6, 2) family reaches
17.83 s. Before it ran scale-free, the same unlimited request planned at 10 s and at 160 s ended at
local optima 2.9% apart (peak × T², which does not depend on the duration; docs/method.md fact 5).
"""

from __future__ import annotations

import math
from functools import partial

import numpy as np
import pytest

import solver
from solver import JointConfig, Limits, Objective
from tests.solver.checks import assert_boundary_conditions, assert_momentum_ivp, ok_plan
from tests.solver.independent import TABLE1, reference_coefficients

REF = reference_coefficients(TABLE1)

#: A seeded random request on Table 1 (bench/cases.py's generator, seed 3, the sixth).
START = JointConfig(0.3655978157207005, 0.6306088434929729, -1.7835956819674719)
GOAL = JointConfig(0.5654499882460213, 0.3449004606868207, -1.9036042844314607)

#: QA round 4's reproducer (Table 1): min_time under torque limits [N m] and a q1 range [rad].
Q1_START = JointConfig(-0.44771006256242374, 0.7581909512320846, 0.1874785543211377)
Q1_GOAL = JointConfig(0.9385803203118044, -0.5681604678529744, -1.7265979451333344)
Q1_LIMITS = Limits(
    torque=(1.4179506348619606, 2.2397488346886063), q1=(-1.590015643021404, 1.3741395436786386)
)


def _as_tuple(q: JointConfig) -> tuple[float, float, float]:
    return (q.theta0, q.theta1, q.theta2)


def test_an_unlimited_plan_is_the_same_whatever_its_duration() -> None:
    """Without limits the optimal path does not depend on the duration and the peaks scale as 1/T²: the
    (8, 4) family's min_peak_torque plans of one request at 10, 40 and 160 s have the same peak × T²."""
    scaled = []
    for duration in (10.0, 40.0, 160.0):
        result = solver.plan(
            START, GOAL, duration=duration, objective=Objective.MIN_PEAK_TORQUE, u_degree=8, w_extra=4
        )
        plan = ok_plan(result)
        assert_boundary_conditions(plan, REF, _as_tuple(START), _as_tuple(GOAL))
        assert_momentum_ivp(plan, REF)
        scaled.append(np.array(plan.peak_torque) * duration**2)
    for other in scaled[1:]:
        np.testing.assert_allclose(other, scaled[0], rtol=1e-9)


def test_min_time_under_a_q1_range_is_no_longer_than_a_smaller_familys() -> None:
    """The (8, 4) family contains the (6, 2) family: its min_time plan is no longer, it keeps the torque
    limits and the q1 range on its samples, and IPOPT converges well inside its iteration limits."""
    plan_in = partial(
        solver.plan,
        Q1_START,
        Q1_GOAL,
        objective=Objective.MIN_TIME,
        limits=Q1_LIMITS,
        duration=14.164214920188673,
    )
    smaller = ok_plan(plan_in(u_degree=6, w_extra=2))
    result = plan_in(u_degree=8, w_extra=4)
    plan = ok_plan(result)
    assert plan.duration <= smaller.duration * (1.0 + 1e-9)
    assert plan.duration < 17.5  # 21.18 s (the paper family's plan) before the convexified stage
    assert result.solver is not None and result.solver.iterations < 100  # 400 before
    assert_boundary_conditions(plan, REF, _as_tuple(Q1_START), _as_tuple(Q1_GOAL))
    assert_momentum_ivp(plan, REF)
    samples = plan.samples
    q1 = np.asarray(samples.theta1) - np.asarray(samples.theta0)
    assert Q1_LIMITS.q1 is not None and Q1_LIMITS.torque is not None
    assert np.min(q1) >= Q1_LIMITS.q1[0] - 1e-9 and np.max(q1) <= Q1_LIMITS.q1[1] + 1e-9
    for peak, limit in zip(plan.peak_torque, Q1_LIMITS.torque, strict=True):
        assert peak <= limit * (1.0 + 1e-9)
    assert math.isclose(plan.duration, samples.t[-1], rel_tol=1e-12)


@pytest.mark.parametrize("duration", [2.5, 640.0])
def test_the_scale_free_stage_plans_short_and_long_manoeuvres(duration: float) -> None:
    """The same request at 2.5 s and 640 s (its epigraph 16² times larger and 16⁶ times smaller than at
    10 s): planned, and at the same peak × T² as at 10 s."""
    plan_at = partial(solver.plan, START, GOAL, objective=Objective.MIN_PEAK_TORQUE, u_degree=8, w_extra=4)
    ref = ok_plan(plan_at(duration=10.0))
    plan = ok_plan(plan_at(duration=duration))
    np.testing.assert_allclose(
        np.array(plan.peak_torque) * duration**2, np.array(ref.peak_torque) * 100.0, rtol=1e-9
    )
