"""Joint torques (docs/method.md fact 5) checked against the Euler–Lagrange equations by finite differences,
the momentum of the sampled motions, and time scaling (paper section 4: the duration changes torques, not
the path)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver import JointConfig, Plan, System, plan_single_step, plan_three_step
from solver.dynamics import base_acceleration, base_rate, joint_torques, momentum
from tests.solver.checks import ok_plan
from tests.solver.independent import (
    PAPER_CASES,
    TABLE1,
    generalized_forces_fd,
    paper_endpoints,
    reference_coefficients,
)

SYS = System.table1()
K = SYS.coefficients
REF = reference_coefficients(TABLE1)


def _plans() -> dict[str, Plan]:
    out = {}
    for name in ("A", "B"):
        start, goal = paper_endpoints(name)
        out[name] = ok_plan(plan_single_step(SYS, start, goal, b4=PAPER_CASES[name].b4))
    start, goal = paper_endpoints("A")
    lo, hi = REF.tight(goal.theta1 - start.theta1, start.q2, goal.q2)
    three = JointConfig(start.theta0 + lo + 0.25 * (hi - lo), goal.theta1, goal.theta2)
    out["A three-step"] = ok_plan(plan_three_step(SYS, start, three))
    start, goal = paper_endpoints("C")
    out["C"] = ok_plan(plan_single_step(SYS, start, goal, b4=0.0))
    return out


PLANS = _plans()


@pytest.mark.parametrize("name", list(PLANS))
def test_torques_satisfy_the_euler_lagrange_equations(name: str) -> None:
    """With T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos(θ2 − θ1) θ̇1 θ̇2), the generalised forces
    Q = d/dt ∂T/∂θ̇ − ∂T/∂θ (all by finite differences along the motion) are Q_θ0 = −τ1, Q_θ1 = τ1 − τ2,
    Q_θ2 = τ2 (joint i acts on body i, its reaction on body i − 1), and they sum to zero (no external
    torque)."""
    plan = PLANS[name]
    t = np.linspace(1e-3, plan.duration - 1e-3, 301)
    q = generalized_forces_fd(REF, plan.trajectory, t)
    m = plan.trajectory.evaluate(t)
    scale = max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
    assert scale > 1e-3  # not vacuous
    tol = 1e-6 * scale
    assert np.max(np.abs(q[0] + m.tau1)) <= tol
    assert np.max(np.abs(q[1] - (m.tau1 - m.tau2))) <= tol
    assert np.max(np.abs(q[2] - m.tau2)) <= tol
    assert np.max(np.abs(q.sum(axis=0))) <= tol


@pytest.mark.parametrize("name", list(PLANS))
def test_peaks_are_the_largest_values(name: str) -> None:
    """peak_torque and peak_joint_rate are max |τ|, max |q̇| over the motion (dense check, 0.1 % slack)."""
    plan = PLANS[name]
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    for got, arr in zip(plan.peak_torque, (m.tau1, m.tau2), strict=True):
        assert got == pytest.approx(float(np.max(np.abs(arr))), rel=1e-3, abs=1e-12)
    for got, arr in zip(plan.peak_joint_rate, (m.d_q1, m.d_q2), strict=True):
        assert got == pytest.approx(float(np.max(np.abs(arr))), rel=1e-3, abs=1e-12)


@pytest.mark.parametrize("k", [0.5, 2.0, 3.7])
@pytest.mark.parametrize("case", ["single", "three"])
def test_time_scaling(k: float, case: str) -> None:
    """Duration k·T: the same path at the same fraction of T; rates / k; accelerations, torques / k²"""
    start, goal = paper_endpoints("A")

    def make(duration: float) -> Plan:
        if case == "single":
            return ok_plan(plan_single_step(SYS, start, goal, b4=-15.0, duration=duration))
        return ok_plan(
            plan_three_step(SYS, start, JointConfig(0.4, goal.theta1, goal.theta2), duration=duration)
        )

    p1, pk = make(10.0), make(10.0 * k)
    s = np.linspace(0.0, 1.0, 501)
    m1 = p1.trajectory.evaluate(10.0 * s)
    mk = pk.trajectory.evaluate(10.0 * k * s)
    for name in ("theta0", "theta1", "theta2", "q2", "x_e", "y_e"):
        assert np.allclose(getattr(mk, name), getattr(m1, name), atol=1e-12), name
    for name in ("d_theta0", "d_theta1", "d_q2"):
        assert np.allclose(getattr(mk, name) * k, getattr(m1, name), atol=1e-12), name
    for name in ("dd_theta0", "dd_q2", "tau1", "tau2"):
        assert np.allclose(getattr(mk, name) * k**2, getattr(m1, name), atol=1e-11), name
    assert pk.peak_torque == pytest.approx([p / k**2 for p in p1.peak_torque], rel=1e-9)


def test_minimum_duration_under_a_torque_limit() -> None:
    """docs/method.md fact 5: under a torque limit L, duration T·sqrt(peak/L) makes the peak torque
    equal L."""
    start, goal = paper_endpoints("A")
    p = ok_plan(plan_single_step(SYS, start, goal, b4=-15.0, duration=10.0))
    limit = 0.5 * max(p.peak_torque)
    t_min = 10.0 * math.sqrt(max(p.peak_torque) / limit)
    q = ok_plan(plan_single_step(SYS, start, goal, b4=-15.0, duration=t_min))
    assert max(q.peak_torque) == pytest.approx(limit, rel=1e-9)


def test_dynamics_functions_against_the_formulas() -> None:
    """base_rate, base_acceleration, joint_torques and momentum on random states against eq. (3), its time
    derivative by finite differences and fact 5."""
    rng = np.random.default_rng(5)
    for _ in range(50):
        q2, d1, dq2, dd1, ddq2 = rng.normal(size=5)
        c2, s2 = math.cos(q2), math.sin(q2)
        d0 = base_rate(K, c2, d1, dq2)
        assert momentum(K, c2, d0, d1, d1 + dq2) == pytest.approx(0.0, abs=1e-12)
        mom = (
            REF.alpha0 * d0
            + (REF.alpha1 + REF.alpha3 * c2) * d1
            + (REF.alpha2 + REF.alpha3 * c2) * (d1 + dq2)
        )
        assert mom == pytest.approx(0.0, abs=1e-12)
        h = 1e-6

        def rate_at(
            dt: float, q2: float = q2, d1: float = d1, dq2: float = dq2, dd1: float = dd1, ddq2: float = ddq2
        ) -> float:
            return float(base_rate(K, math.cos(q2 + dq2 * dt), d1 + dd1 * dt, dq2 + ddq2 * dt))

        fd = (rate_at(h) - rate_at(-h)) / (2 * h)
        assert base_acceleration(K, c2, s2, d1, dd1, dq2, ddq2) == pytest.approx(fd, rel=1e-6, abs=1e-8)
        dd0 = base_acceleration(K, c2, s2, d1, dd1, dq2, ddq2)
        tau1, tau2 = joint_torques(K, c2, s2, dd0, d1, dd1, dd1 + ddq2)
        assert tau1 == pytest.approx(-REF.alpha0 * dd0)
        assert tau2 == pytest.approx(
            REF.alpha2 * (dd1 + ddq2) + REF.alpha3 * c2 * dd1 + REF.alpha3 * s2 * d1**2
        )
