"""Property tests (hypothesis, derandomised): random valid systems and reachable endpoints.

- every successful single step satisfies the momentum equation (independent quadrature), its certificate
  (x(w) of the quartic solved here, on a dense grid, |x| <= 1 and x = cos q2 of the motion) and the boundary
  conditions; no NaN in its samples;
- every three-step plan within the tight bounds reaches the goal, with the same checks;
- every refused input raises InputError, never another exception;
- end-effector reachability follows the annulus.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import fields
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, note, settings
from hypothesis import strategies as st

from solver import (
    Body,
    EndEffectorConfig,
    InputError,
    JointConfig,
    PlanResult,
    PlanStatus,
    System,
    inverse_kinematics,
    plan_single_step,
    plan_three_step,
)
from tests.solver.checks import (
    assert_boundary_conditions,
    assert_finite_samples,
    assert_momentum_quadrature,
    assert_momentum_zero,
    ok_plan,
)
from tests.solver.independent import (
    Ref,
    SystemParams,
    b4_interval_on_grid,
    end_effector,
    make_system,
    quartic_coefficients,
    reference_coefficients,
    x_of_w,
)

SETTINGS = settings(
    derandomize=True,
    database=None,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


@st.composite
def valid_systems(draw: st.DrawFn, min_l2: float = 0.05) -> SystemParams:
    """Masses and inertias > 0, lengths >= 0 with r0 = 0, b > 0 and l2 >= ``min_l2`` (so α3 > 0 when > 0)."""
    mass = st.floats(0.5, 2000.0)
    inertia = st.floats(0.005, 500.0)
    length = st.floats(0.0, 1.5)
    l1, r1 = draw(length), draw(length)
    assume(l1 + r1 >= 0.05)
    return (
        (draw(mass), draw(inertia), draw(length), 0.0),
        (draw(mass), draw(inertia), l1, r1),
        (draw(mass), draw(inertia), draw(st.floats(min_l2, 1.5)), draw(length)),
    )


@st.composite
def endpoints(draw: st.DrawFn) -> tuple[JointConfig, float, float]:
    """A start (joint form), Δθ1 and q2_fin with q2 of one sign and away from 0 and π."""
    sigma = draw(st.sampled_from([1.0, -1.0]))
    q2_in = sigma * draw(st.floats(0.1, math.pi - 0.1))
    q2_fin = sigma * draw(st.floats(0.1, math.pi - 0.1))
    theta1 = draw(st.floats(-math.pi, math.pi))
    d_theta1 = draw(st.sampled_from([1.0, -1.0])) * draw(st.floats(0.15, 2.5))
    start = JointConfig(draw(st.floats(-math.pi, math.pi)), theta1, theta1 + q2_in)
    return start, d_theta1, q2_fin


def _tuple(j: JointConfig) -> tuple[float, float, float]:
    return (j.theta0, j.theta1, j.theta2)


def _theta0_scale(ref: Ref, *angles: float) -> float:
    """The scale of rounding errors in θ0: the sensitivity (α1 + α2 + 2 α3)/α0 of the base to the arm
    (eq. 12), which multiplies the arm's rounding errors, or the size of θ0 itself; at least 1 (random
    systems reach 1e5)."""
    return max(1.0, (ref.alpha1 + ref.alpha2 + 2 * ref.alpha3) / ref.alpha0, *(abs(a) for a in angles))


@settings(SETTINGS, max_examples=200)
@given(
    valid_systems(),
    endpoints(),
    st.one_of(st.floats(0.3, 0.7), st.floats(0.3, 0.7), st.floats(0.0, 1.0)),  # single steps reach the middle
    st.one_of(st.floats(0.02, 0.98), st.floats(0.02, 0.98), st.sampled_from([1e-4, 1.0 - 1e-4])),
    st.floats(0.5, 50.0),
)
def test_successful_single_steps_are_correct(
    params: SystemParams,
    ends: tuple[JointConfig, float, float],
    theta_fraction: float,
    b4_fraction: float,
    duration: float,
) -> None:
    """θ0_fin anywhere in the tight bounds; b4 inside the interval that keeps |x| <= 1 on a 2001-point w grid
    (computed here). Empty interval ⇒ provably no b4: the planner must refuse. Otherwise the plan is OK (or is
    refused for a violation smaller than the grid can see) and, when OK, passes every independent check."""
    note(f"system {params}; start {ends[0]}, Δθ1 {ends[1]!r}, q2_fin {ends[2]!r}")
    system = make_system(params)
    ref = reference_coefficients(params)
    start, d_theta1, q2_fin = ends
    goal_theta1 = start.theta1 + d_theta1
    lo, hi = ref.tight(d_theta1, start.theta2 - start.theta1, q2_fin)
    theta0_fin = start.theta0 + lo + theta_fraction * (hi - lo)
    goal = JointConfig(theta0_fin, goal_theta1, goal_theta1 + q2_fin)
    b_lo, b_hi = b4_interval_on_grid(ref, start, goal.theta1, goal.theta2, theta0_fin, n=2001)
    if b_lo > b_hi:
        event("no b4 keeps |x| <= 1: refused")
        b4 = b_lo if math.isfinite(b_lo) else 0.0
        result = plan_single_step(system, start, goal, b4=b4, duration=duration)
        assert result.status is PlanStatus.RESTRICTION_VIOLATED
        return
    b4 = b_lo + b4_fraction * (b_hi - b_lo)
    result = plan_single_step(system, start, goal, b4=b4, duration=duration, samples=101)
    if result.status is PlanStatus.RESTRICTION_VIOLATED:
        event("violation between grid points: refused")
        assert result.certificate is not None and result.certificate.margin > -1e-6
        return
    plan = ok_plan(result)
    event("planned" if plan.certificate.margin > 1e-3 else "planned, margin <= 1e-3")
    note(f"margin {plan.certificate.margin:.3g}, b4 {b4:.6g} in [{b_lo:.6g}, {b_hi:.6g}]")
    scale = _theta0_scale(ref, start.theta0, theta0_fin)
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, ref, _tuple(start), _tuple(goal), theta0_scale=scale)
    assert_momentum_zero(plan, ref)
    # near-tangent steps (small margin) have sharp q2 rates: more quadrature panels
    panels = 200 if plan.certificate.margin > 1e-3 else 2000
    assert_momentum_quadrature(plan, ref, tol=1e-6 + 1e-9 * scale, panels=panels)
    # the certificate against x(w) of the quartic solved here
    coef = quartic_coefficients(ref, start, goal.theta1, goal.theta2, theta0_fin, b4)
    assert np.allclose(plan.coefficients, coef, rtol=1e-7, atol=1e-7 * max(1.0, float(np.max(np.abs(coef)))))
    w = np.linspace(start.theta1, goal.theta1, 20001)
    x = x_of_w(ref, coef, w)
    assert np.max(np.abs(x)) <= 1.0 + 1e-12
    cert = plan.certificate
    assert cert.satisfied
    assert cert.x_max >= float(x.max()) - 1e-9 and cert.x_min <= float(x.min()) + 1e-9
    assert abs(cert.x_max - float(x.max())) <= 1e-6 and abs(cert.x_min - float(x.min())) <= 1e-6
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 2001))
    assert np.allclose(np.cos(m.q2), x_of_w(ref, coef, m.theta1), atol=1e-8)
    assert np.all(np.sign(m.q2) == np.sign(q2_fin))


@settings(SETTINGS, max_examples=100)
@given(
    valid_systems(), endpoints(), st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.0, 1.0)), st.booleans()
)
def test_three_step_plans_reach_every_goal_in_the_bounds(
    params: SystemParams, ends: tuple[JointConfig, float, float], fraction: float, cross: bool
) -> None:
    """Any θ0_fin in the tight bounds (ends included), with or without an elbow sign change, is reached:
    final θ0 within 1e-9 rad, end effector from eq. (4), rest at both ends, momentum by quadrature."""
    system = make_system(params)
    ref = reference_coefficients(params)
    start, d_theta1, q2_fin = ends
    if cross:
        q2_fin = -q2_fin
    lo, hi = ref.tight(d_theta1, start.theta2 - start.theta1, q2_fin)
    goal = JointConfig(
        start.theta0 + lo + fraction * (hi - lo), start.theta1 + d_theta1, start.theta1 + d_theta1 + q2_fin
    )
    plan = ok_plan(plan_three_step(system, start, goal, duration=10.0, samples=101))
    scale = _theta0_scale(ref, start.theta0, goal.theta0)
    assert abs(plan.goal.theta0 - goal.theta0) <= 1e-9 * scale
    assert_finite_samples(plan)
    assert_boundary_conditions(plan, ref, _tuple(start), _tuple(goal), theta0_scale=scale)
    assert_momentum_zero(plan, ref)
    assert_momentum_quadrature(plan, ref, tol=1e-6 + 1e-9 * scale)


# --------------------------------------------------------------------------------------------------
# Refusals


def _any_number() -> st.SearchStrategy[Any]:
    return st.one_of(
        st.floats(allow_nan=True, allow_infinity=True),
        st.sampled_from([0.0, -0.0, -1.0, 1e-300, math.nan, math.inf, -math.inf]),
        st.integers(-5, 5),
        st.sampled_from(["1", None, True]),
    )


def _plausible(low: float, high: float) -> st.SearchStrategy[Any]:
    """Mostly valid numbers, sometimes anything."""
    return st.one_of(st.floats(low, high), st.floats(low, high), st.floats(low, high), _any_number())


@st.composite
def any_bodies(draw: st.DrawFn) -> tuple[Body, Body, Body]:
    out = []
    for i in range(3):
        out.append(
            Body(
                mass=draw(_plausible(0.5, 1000.0)),
                inertia=draw(_plausible(0.01, 100.0)),
                l=draw(st.one_of(st.just(0.0), _plausible(0.0, 1.5))),
                r=draw(st.one_of(st.just(0.0), st.just(0.0), _plausible(0.0, 1.0)))
                if i == 0
                else draw(_plausible(0.0, 1.0)),
            )
        )
    return out[0], out[1], out[2]


@st.composite
def any_config(draw: st.DrawFn) -> Any:
    if draw(st.booleans()):
        return JointConfig(draw(_plausible(-4, 4)), draw(_plausible(-4, 4)), draw(_plausible(-4, 4)))
    elbow: Any = draw(st.sampled_from([1, -1, 1, 0]))
    return EndEffectorConfig(
        draw(_plausible(-4, 4)), draw(_plausible(-2.5, 2.5)), draw(_plausible(-2.5, 2.5)), elbow
    )


FIELDS = {"b4", "duration", "samples", "start", "goal", "bodies"}


def _assert_named(err: InputError) -> None:
    assert err.field.split(".")[0].split("[")[0] in FIELDS, err.field
    assert err.code in ("validation_error", "unreachable_pose")
    assert err.rule


def _assert_result(result: PlanResult) -> None:
    assert isinstance(result, PlanResult)
    assert isinstance(result.status, PlanStatus)
    assert result.message
    assert result.success == (result.plan is not None)
    if result.plan is not None:
        for f in fields(result.plan.samples):
            assert np.all(np.isfinite(getattr(result.plan.samples, f.name))), f.name


@settings(SETTINGS, max_examples=150)
@given(
    any_bodies(),
    any_config(),
    any_config(),
    _plausible(-50, 50),
    st.one_of(st.just(10.0), _plausible(0.1, 100)),
    st.one_of(st.just(51), st.integers(-3, 300)),
)
def test_refusals_are_input_errors(
    bodies: tuple[Body, Body, Body], start: Any, goal: Any, b4: Any, duration: Any, samples: Any
) -> None:
    """Whatever the input, the core raises InputError (naming a field) or returns a PlanResult; never another
    exception, never NaN in a plan."""
    try:
        system = System(bodies)
    except InputError as err:
        _assert_named(err)
        return
    calls: list[Callable[[], PlanResult]] = [
        lambda: plan_single_step(system, start, goal, b4=b4, duration=duration, samples=samples),
        lambda: plan_three_step(system, start, goal, duration=duration, samples=samples),
    ]
    for call in calls:
        try:
            result = call()
        except InputError as err:
            _assert_named(err)
        else:
            _assert_result(result)


@settings(SETTINGS, max_examples=60)
@given(valid_systems(min_l2=0.0), endpoints(), st.floats(0.0, 1.0), st.floats(-30.0, 30.0))
def test_valid_systems_never_raise_anything_else(
    params: SystemParams, ends: tuple[JointConfig, float, float], fraction: float, b4: float
) -> None:
    """Valid systems (including l2 = 0, which System accepts) with goals inside the tight bounds: a PlanResult
    or an InputError, never another exception."""
    try:
        system = make_system(params)
    except InputError as err:
        _assert_named(err)
        return
    ref = reference_coefficients(params)
    start, d_theta1, q2_fin = ends
    lo, hi = ref.tight(d_theta1, start.theta2 - start.theta1, q2_fin)
    goal = JointConfig(
        start.theta0 + lo + fraction * (hi - lo), start.theta1 + d_theta1, start.theta1 + d_theta1 + q2_fin
    )
    calls: list[Callable[[], PlanResult]] = [
        lambda: plan_single_step(system, start, goal, b4=b4),
        lambda: plan_three_step(system, start, goal),
    ]
    for call in calls:
        try:
            result = call()
        except InputError as err:
            _assert_named(err)
        else:
            _assert_result(result)


@settings(SETTINGS, max_examples=100)
@given(valid_systems(), st.floats(0.0, 4.0), st.floats(-math.pi, math.pi), st.sampled_from([1, -1]))
def test_end_effector_reachability_is_the_annulus(
    params: SystemParams, radius: float, phi: float, elbow: int
) -> None:
    """Points clearly outside |b − c| <= r <= b + c raise InputError('unreachable_pose'); points clearly
    inside resolve to joint angles that reproduce them through eq. (4) on the requested elbow branch."""
    system = make_system(params)
    ref = reference_coefficients(params)
    cfg = EndEffectorConfig(0.25, radius * math.cos(phi), radius * math.sin(phi), elbow)  # type: ignore[arg-type]
    r_min, r_max = abs(ref.b - ref.c), ref.b + ref.c
    if radius > r_max * (1 + 1e-6) or radius < r_min * (1 - 1e-6) - 1e-9:
        try:
            inverse_kinematics(system, cfg, "goal")
        except InputError as err:
            assert err.code == "unreachable_pose" and err.field == "goal"
        else:
            raise AssertionError(f"r = {radius} outside [{r_min}, {r_max}] was accepted")
    elif r_min * (1 + 1e-6) + 1e-9 < radius < r_max * (1 - 1e-6):
        j = inverse_kinematics(system, cfg, "goal")
        assert end_effector(ref, j.theta0, j.theta1, j.theta2) == pytest.approx((cfg.x, cfg.y), abs=1e-9)
        assert elbow * (j.theta2 - j.theta1) >= 0.0
