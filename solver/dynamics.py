"""Base motion from the momentum constraint, and the joint torques (docs/method.md fact 5).

The formulas take cos q2 and sin q2 as inputs and use only arithmetic, so the same functions serve
numpy arrays and CasADi expressions (the optimiser builds its NLP from them).

Kinetic energy: T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos q2 θ̇1 θ̇2); zero angular momentum:
α0 θ̇0 + (α1 + α3 cos q2) θ̇1 + (α2 + α3 cos q2) θ̇2 = 0.
"""

from __future__ import annotations

from typing import Any

from solver.model import Coefficients

__all__ = ["arm_loads", "base_acceleration", "base_rate", "elbow_rates", "joint_torques", "momentum"]

#: A number, a numpy array or a CasADi expression.
N = Any


def base_rate(k: Coefficients, c2: N, d_theta1: N, d_q2: N) -> N:
    """θ̇0 = −[(α1 + α2 + 2 α3 c2) θ̇1 + (α2 + α3 c2) q̇2] / α0."""
    out: N = -((k.alpha1 + k.alpha2 + 2.0 * k.alpha3 * c2) * d_theta1 + (k.alpha2 + k.alpha3 * c2) * d_q2) / (
        k.alpha0
    )
    return out


def base_acceleration(k: Coefficients, c2: N, s2: N, d_theta1: N, dd_theta1: N, d_q2: N, dd_q2: N) -> N:
    """θ̈0, the time derivative of :func:`base_rate` (using d(cos q2)/dt = −sin q2 q̇2)."""
    out: N = (
        -(
            (k.alpha1 + k.alpha2 + 2.0 * k.alpha3 * c2) * dd_theta1
            - 2.0 * k.alpha3 * s2 * d_q2 * d_theta1
            + (k.alpha2 + k.alpha3 * c2) * dd_q2
            - k.alpha3 * s2 * d_q2 * d_q2
        )
        / k.alpha0
    )
    return out


def joint_torques(
    k: Coefficients, c2: N, s2: N, dd_theta0: N, d_theta1: N, dd_theta1: N, dd_theta2: N
) -> tuple[N, N]:
    """Joint torques: τ1 = −α0 θ̈0 (reaction on the base), τ2 = α2 θ̈2 + α3 c2 θ̈1 + α3 s2 θ̇1²."""
    tau1: N = -k.alpha0 * dd_theta0
    tau2: N = k.alpha2 * dd_theta2 + k.alpha3 * c2 * dd_theta1 + k.alpha3 * s2 * d_theta1 * d_theta1
    return tau1, tau2


def momentum(k: Coefficients, c2: N, d_theta0: N, d_theta1: N, d_theta2: N) -> N:
    """Total angular momentum about the system CM (zero along every plan)."""
    out: N = (
        k.alpha0 * d_theta0 + (k.alpha1 + k.alpha3 * c2) * d_theta1 + (k.alpha2 + k.alpha3 * c2) * d_theta2
    )
    return out


def elbow_rates(x: N, dx_dw: N, ddx_dw: N, s2: N, d_w: N, dd_w: N) -> tuple[N, N]:
    """q̇2 and q̈2 when cos q2 = x(w) along w = θ1(t) (sin q2 = ``s2``, nonzero):
    from −sin q2 q2' = x' and −cos q2 q2'² − sin q2 q2'' = x'' (primes: d/dw)."""
    dq2_dw = -dx_dw / s2
    ddq2_dw = -(ddx_dw + x * dq2_dw * dq2_dw) / s2
    d_q2: N = dq2_dw * d_w
    dd_q2: N = ddq2_dw * d_w * d_w + dq2_dw * dd_w
    return d_q2, dd_q2


def arm_loads(
    k: Coefficients, c2: N, s2: N, d_theta1: N, dd_theta1: N, d_q2: N, dd_q2: N
) -> tuple[N, N, N, N]:
    """(θ̈0, τ1, τ2, q̇1) of a motion given by θ1 and q2 (values through c2 = cos q2, s2 = sin q2)."""
    dd_theta0 = base_acceleration(k, c2, s2, d_theta1, dd_theta1, d_q2, dd_q2)
    tau1, tau2 = joint_torques(k, c2, s2, dd_theta0, d_theta1, dd_theta1, dd_theta1 + dd_q2)
    d_q1: N = d_theta1 - base_rate(k, c2, d_theta1, d_q2)
    return dd_theta0, tau1, tau2, d_q1
