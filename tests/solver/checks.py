"""Shared assertions on successful plans, all computed from reference.py (not from the code under test)."""

from __future__ import annotations

from dataclasses import fields

import numpy as np

from solver import Plan, PlanResult, PlanStatus
from tests.solver.independent import (
    FloatArray,
    Ref,
    base_rate_from_arm,
    end_effector,
    integrate_base_ivp,
    integrate_base_quadrature,
)


def ok_plan(result: PlanResult) -> Plan:
    """The plan of a successful result (fails with the result's message otherwise)."""
    assert result.status is PlanStatus.OK, f"{result.status}: {result.message}"
    assert result.success
    assert result.plan is not None
    return result.plan


def assert_finite_samples(plan: Plan) -> None:
    """No NaN or infinity anywhere in the plan's samples."""
    for f in fields(plan.samples):
        values = getattr(plan.samples, f.name)
        assert np.all(np.isfinite(values)), f"{f.name} has non-finite samples"


def assert_boundary_conditions(
    plan: Plan,
    ref: Ref,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    goal_xy: tuple[float, float] | None = None,
    ee_tol: float = 1e-6,
    theta0_scale: float = 1.0,
) -> None:
    """Starts at ``start`` and ends at ``goal`` (θ0 within 1e-6 rad, θ1, θ2 within 1e-9 rad), the end effector
    from eq. (4) within ``ee_tol`` of the goal's (``goal_xy``, else eq. (4) at ``goal``), and at rest
    (rates and accelerations ~ 0) at t = 0 and t = T.

    ``theta0_scale`` (>= 1) widens the θ0 tolerances for systems whose base rotates much more than the arm:
    θ0 is recovered from u with the sensitivity (α1 + α2 + 2 α3)/α0, which multiplies rounding errors."""
    m = plan.trajectory.evaluate(np.array([0.0, plan.duration]))
    assert abs(m.theta0[0] - start[0]) <= 1e-9 * theta0_scale
    assert abs(m.theta1[0] - start[1]) <= 1e-9
    assert abs(m.theta2[0] - start[2]) <= 1e-9
    assert abs(m.theta0[1] - goal[0]) <= 1e-6 + 1e-9 * theta0_scale
    assert abs(m.theta1[1] - goal[1]) <= 1e-9
    assert abs(m.theta2[1] - goal[2]) <= 1e-9
    assert abs(plan.goal.theta0 - goal[0]) <= 1e-6 + 1e-9 * theta0_scale
    target = goal_xy if goal_xy is not None else end_effector(ref, *goal)
    xe, ye = end_effector(ref, float(m.theta0[1]), float(m.theta1[1]), float(m.theta2[1]))
    assert abs(xe - target[0]) <= ee_tol and abs(ye - target[1]) <= ee_tol
    assert abs(m.x_e[1] - xe) <= 1e-12 and abs(m.y_e[1] - ye) <= 1e-12
    for name in ("d_theta0", "d_theta1", "d_theta2", "d_q1", "d_q2", "dd_theta1"):
        assert np.all(np.abs(getattr(m, name)) <= 1e-9), name
    # θ̈0 and q̈2 vanish at the ends of a rest-to-rest quintic (q̈2 may be O(ε) large relative to θ̈1 only
    # near a singular end, which an OK plan does not have)
    for name in ("dd_theta0", "dd_q2", "tau1", "tau2"):
        assert np.all(np.abs(getattr(m, name)) <= 1e-7), name
    s = plan.samples
    assert s.t[0] == 0.0 and abs(s.t[-1] - plan.duration) <= 1e-12


def assert_momentum_ivp(plan: Plan, ref: Ref, n: int = 401, tol: float = 1e-6) -> None:
    """θ0(t) of the plan agrees within ``tol`` with solve_ivp of the momentum equation (3), driven by θ1, θ2
    and their rates from the trajectory, at n instants along the whole motion."""
    t = np.linspace(0.0, plan.duration, n)
    theta0 = integrate_base_ivp(ref, plan.trajectory, plan.start.theta0, t)
    m = plan.trajectory.evaluate(t)
    err = np.max(np.abs(theta0 - m.theta0))
    assert err <= tol, f"θ0 differs from the integrated momentum equation by {err:.3g} rad"


def assert_momentum_quadrature(plan: Plan, ref: Ref, tol: float = 1e-6, panels: int = 200) -> float:
    """As :func:`assert_momentum_ivp` with a vectorised Gauss–Legendre quadrature (fast; for property tests).
    Returns the largest error."""
    t, theta0 = integrate_base_quadrature(ref, plan.trajectory, plan.start.theta0, panels)
    m = plan.trajectory.evaluate(t)
    err = float(np.max(np.abs(theta0 - m.theta0)))
    assert err <= tol, f"θ0 differs from the integrated momentum equation by {err:.3g} rad"
    return err


def assert_momentum_zero(plan: Plan, ref: Ref, t: FloatArray | None = None) -> None:
    """The sampled rates satisfy eq. (3): θ̇0 equals −[(α1 + α3 c2) θ̇1 + (α2 + α3 c2) θ̇2]/α0."""
    m = plan.trajectory.evaluate(t) if t is not None else plan.samples
    rate = base_rate_from_arm(ref, m.theta1, m.theta2, m.d_theta1, m.d_theta2)
    scale = max(1.0, float(np.max(np.abs(m.d_theta1))), float(np.max(np.abs(m.d_theta2))))
    assert np.max(np.abs(rate - m.d_theta0)) <= 1e-9 * scale


def assert_rates_match_finite_differences(
    plan: Plan, n: int = 201, h: float = 1e-5, rtol: float = 1e-6
) -> None:
    """Rates and accelerations agree with central differences of the angles and the rates."""
    t = np.linspace(h, plan.duration - h, n)
    m = plan.trajectory.evaluate(t)
    mp = plan.trajectory.evaluate(t + h)
    mm = plan.trajectory.evaluate(t - h)
    for angle, rate, acc in [
        ("theta0", "d_theta0", "dd_theta0"),
        ("theta1", "d_theta1", "dd_theta1"),
        ("theta2", "d_theta2", "dd_theta2"),
        ("q1", "d_q1", "dd_q1"),
        ("q2", "d_q2", "dd_q2"),
    ]:
        fd = (getattr(mp, angle) - getattr(mm, angle)) / (2 * h)
        scale = max(1e-3, float(np.max(np.abs(getattr(m, rate)))))
        assert np.max(np.abs(fd - getattr(m, rate))) <= rtol * scale, rate
        fd2 = (getattr(mp, rate) - getattr(mm, rate)) / (2 * h)
        scale2 = max(1e-3, float(np.max(np.abs(getattr(m, acc)))))
        assert np.max(np.abs(fd2 - getattr(m, acc))) <= rtol * scale2, acc
