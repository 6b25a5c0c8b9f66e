"""The richer families' NLP (solver/families/family_nlp.py) through ``solver.plan``: its peak-locating stage
runs scale-free and on a convexified Hessian.

Before that stage was convexified, IPOPT took Newton steps of 1e3-3e4 in the scaled coefficients along
flat directions; the QA round 4 reproducer below (Table 1, min_time under torque limits and a q1 range)
then ran 400 iterations and answered the paper family's 21.18 s, where the (6, 2) family reaches
17.83 s. Before it ran scale-free, the same unlimited request planned at 10 s and at 160 s ended at
local optima 2.9% apart (peak × T², which does not depend on the duration; docs/method.md fact 5).
Under limits the duration cannot be rescaled; min_peak_torque's epigraph is put in [1/4, 4] by its
torque reference instead: with joint-rate limits only (P in N² m²) the convexified stage had refused a
request the unconvexified one planned (QA round 5).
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
    (8, 4) family's min_peak_torque plans of one request at 10, 40 and 160 s have the same peak × T²
    (to 1e-9: power-of-two multiples of one duration give the NLP the same numbers), and so has the plan
    at 13 s (to 1e-5: the same NLP at a duration 1.3 times that; measured 1.3e-6)."""
    scaled = []
    for duration in (10.0, 40.0, 160.0, 13.0):
        result = solver.plan(
            START, GOAL, duration=duration, objective=Objective.MIN_PEAK_TORQUE, u_degree=8, w_extra=4
        )
        plan = ok_plan(result)
        assert_boundary_conditions(plan, REF, _as_tuple(START), _as_tuple(GOAL))
        assert_momentum_ivp(plan, REF)
        scaled.append(np.array(plan.peak_torque) * duration**2)
    for other in scaled[1:3]:
        np.testing.assert_allclose(other, scaled[0], rtol=1e-9)
    np.testing.assert_allclose(scaled[3], scaled[0], rtol=1e-5)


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


#: QA round 5: (8, 4) min_peak_torque under joint-rate limits only [rad/s] (Table 1, T [s]).
RATE_START = JointConfig(0.18617514082889297, -1.073127494335112, 1.7651102590595396)
RATE_GOAL = JointConfig(0.6165282913180865, -1.3892336322489598, -0.5781979092330738)
RATE_LIMITS = Limits(joint_rate=(0.5647746198449395, 1.0699823876724954))
RATE_DURATION = 2.969325715063409


def test_min_peak_torque_under_rate_limits_only_is_planned_within_them() -> None:
    """Refused (limits_infeasible, IPOPT at its iteration limit) while the epigraph (about 550 N² m²) met
    the locating stage's floor unscaled; planned as one step, no higher than the (6, 2) family's plan,
    with the rates within their limits on the samples."""
    plan_in = partial(
        solver.plan,
        RATE_START,
        RATE_GOAL,
        objective=Objective.MIN_PEAK_TORQUE,
        limits=RATE_LIMITS,
        duration=RATE_DURATION,
        method=solver.Method.SINGLE_STEP,
    )
    smaller = ok_plan(plan_in(u_degree=6, w_extra=2))
    result = plan_in(u_degree=8, w_extra=4)
    plan = ok_plan(result)
    assert max(plan.peak_torque) <= max(smaller.peak_torque) * (1.0 + 1e-9)
    assert result.solver is not None and result.solver.iterations < 100
    assert_boundary_conditions(plan, REF, _as_tuple(RATE_START), _as_tuple(RATE_GOAL))
    assert_momentum_ivp(plan, REF)
    assert RATE_LIMITS.joint_rate is not None
    rates = (np.max(np.abs(np.gradient(plan.samples.q1, plan.samples.t))), np.max(np.abs(plan.samples.d_q2)))
    for rate, limit in zip(rates, RATE_LIMITS.joint_rate, strict=True):
        assert rate <= limit * (1.0 + 1e-3)
    for peak, limit in zip(plan.peak_joint_rate, RATE_LIMITS.joint_rate, strict=True):
        assert peak <= limit * (1.0 + 1e-9)


#: QA round 5: (4, 2) min_peak_torque with θ0_fin in a window (Table 1), under torque limits [N m] that
#: its plan (peaks near 0.136 N m) cannot reach.
LOOSE_START = JointConfig(-0.3268462165815811, -1.6704980104875702, -4.182356204617341)
LOOSE_GOAL = JointConfig(-0.969786099673565, -0.9228423664754812, -3.021828386768807)
LOOSE_WINDOW = solver.AttitudeWindow(-1.0499562283122592, -0.8896159710348708)
LOOSE_LIMITS = Limits(torque=(1255.388007052404, 1255.388007052404))


def test_torque_limits_that_cannot_bind_leave_the_plan() -> None:
    """Limits 9000 times the plan's peaks put the epigraph (τ/τ_max)² near 1e-8, where IPOPT's tolerances
    stopped the NLP early: 0.155 N m (0.230 with the convexified stage unscaled) against 0.136 N m without
    the limits. With the epigraph's unit, the same plan either way."""
    plan_with = partial(
        solver.plan,
        LOOSE_START,
        LOOSE_GOAL,
        duration=49.36562939917961,
        objective=Objective.MIN_PEAK_TORQUE,
        u_degree=4,
        w_extra=2,
        goal_attitude=LOOSE_WINDOW,
    )
    free = ok_plan(plan_with())
    limited = ok_plan(plan_with(limits=LOOSE_LIMITS))
    np.testing.assert_allclose(limited.peak_torque, free.peak_torque, rtol=1e-6)
    assert LOOSE_WINDOW.lo <= limited.theta0_final <= LOOSE_WINDOW.hi
    assert_momentum_ivp(limited, REF)
