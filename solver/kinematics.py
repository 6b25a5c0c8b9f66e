"""End-effector kinematics (paper eq. 4) and the two ways of giving a configuration.

A configuration is either joint form (θ0, θ1, θ2: absolute angles of base, link 1, link 2) or
end-effector form (θ0, xE, yE and the elbow sign σ = sign of q2). Angles in radians, lengths in metres,
positions relative to the system centre of mass.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

from solver.errors import InputError
from solver.model import System
from solver.validation import check_real

__all__ = [
    "Configuration",
    "EndEffectorConfig",
    "JointConfig",
    "forward_kinematics",
    "inverse_kinematics",
    "resolve_endpoints",
    "wrap_angle",
]

FloatArray = npt.NDArray[np.float64]

#: Points this close outside the annulus (relative to its radius) are clamped onto it.
_REACH_TOL = 1e-9


def wrap_angle(angle: float) -> float:
    """``angle`` wrapped to (−π, π]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


@dataclass(frozen=True)
class JointConfig:
    """Joint form: absolute angles θ0 (base), θ1 (link 1), θ2 (link 2) [rad]."""

    theta0: float
    theta1: float
    theta2: float

    @property
    def q2(self) -> float:
        """Relative elbow angle q2 = θ2 − θ1, wrapped to [−π, π] (−π is kept as given)."""
        d = self.theta2 - self.theta1
        return d if -math.pi <= d <= math.pi else wrap_angle(d)

    @property
    def q1(self) -> float:
        """Shoulder joint angle q1 = θ1 − θ0 (not wrapped)."""
        return self.theta1 - self.theta0


@dataclass(frozen=True)
class EndEffectorConfig:
    """End-effector form: base attitude θ0 [rad], end effector (x, y) [m], elbow sign (+1: q2 >= 0)."""

    theta0: float
    x: float
    y: float
    elbow: Literal[1, -1] = 1


Configuration = JointConfig | EndEffectorConfig


def forward_kinematics(
    system: System,
    theta0: float | FloatArray,
    theta1: float | FloatArray,
    theta2: float | FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """End-effector position (eq. 4): xE = a cos θ0 + b cos θ1 + c cos θ2, likewise yE with sin."""
    k = system.coefficients
    t0, t1, t2 = (np.asarray(v, dtype=float) for v in (theta0, theta1, theta2))
    x = k.a * np.cos(t0) + k.b * np.cos(t1) + k.c * np.cos(t2)
    y = k.a * np.sin(t0) + k.b * np.sin(t1) + k.c * np.sin(t2)
    return x, y


def inverse_kinematics(system: System, config: EndEffectorConfig, field: str = "end_effector") -> JointConfig:
    """Joint form of an end-effector configuration; refuses points outside the annulus R_min..R_max.

    θ1 is returned in (−π, π]; q2 = σ·acos((r² − b² − c²)/(2bc)), θ2 = θ1 + q2.
    """
    theta0 = check_real(f"{field}.theta0", config.theta0)
    x = check_real(f"{field}.x", config.x)
    y = check_real(f"{field}.y", config.y)
    if isinstance(config.elbow, bool) or config.elbow not in (1, -1):
        raise InputError(f"{field}.elbow", config.elbow, "must be +1 (q2 >= 0) or -1 (q2 <= 0)")
    k = system.coefficients
    radius = math.hypot(x, y)
    if radius < k.r_min * (1.0 - _REACH_TOL) - 1e-12 or radius > k.r_max * (1.0 + _REACH_TOL):
        raise InputError(
            field,
            (x, y),
            f"the point lies {radius:.6g} m from the system CM, outside the reachable annulus "
            f"R_min = {k.r_min:.6g} m <= r <= R_max = {k.r_max:.6g} m",
            code="unreachable_pose",
        )
    cos_q2 = (radius**2 - k.b**2 - k.c**2) / (2.0 * k.b * k.c)
    q2 = config.elbow * math.acos(min(1.0, max(-1.0, cos_q2)))
    theta1 = wrap_angle(math.atan2(y, x) - math.atan2(k.c * math.sin(q2), k.b + k.c * math.cos(q2)))
    return JointConfig(theta0, theta1, theta1 + q2)


def _to_joint(system: System, config: Configuration, field: str) -> JointConfig:
    if isinstance(config, EndEffectorConfig):
        return inverse_kinematics(system, config, field)
    if isinstance(config, JointConfig):
        return JointConfig(
            check_real(f"{field}.theta0", config.theta0),
            check_real(f"{field}.theta1", config.theta1),
            check_real(f"{field}.theta2", config.theta2),
        )
    raise InputError(field, config, "must be a JointConfig or an EndEffectorConfig")


def _pi_towards(q2: float, other: float) -> float:
    """±π (within 1e-12) written with the sign of ``other``; any other q2 unchanged."""
    if abs(abs(q2) - math.pi) <= 1e-12 and other != 0.0:
        return math.copysign(math.pi, other)
    return q2


def resolve_endpoints(
    system: System, start: Configuration, goal: Configuration
) -> tuple[JointConfig, JointConfig]:
    """Both endpoints in joint form, with q2 wrapped to [−π, π] (θ2 = θ1 + q2).

    q2 moves without wrapping, so it crosses 0 exactly when its sign changes. q2 = π is on both elbow
    branches; it is written −π when the other end has q2 < 0.

    If either endpoint is in end-effector form, Δθ1 is the wrapped difference in (−π, π]; two joint-form
    endpoints are taken as given (Δθ1 may then exceed half a turn).
    """
    s = _to_joint(system, start, "start")
    g = _to_joint(system, goal, "goal")
    theta1_goal = g.theta1
    if isinstance(start, EndEffectorConfig) or isinstance(goal, EndEffectorConfig):
        theta1_goal = s.theta1 + wrap_angle(g.theta1 - s.theta1)
    q2_start, q2_goal = s.q2, g.q2
    # q2 = π lies on both elbow branches: it takes the sign of the other end (no crossing of 0).
    q2_start = _pi_towards(q2_start, q2_goal)
    q2_goal = _pi_towards(q2_goal, q2_start)
    s = JointConfig(s.theta0, s.theta1, s.theta1 + q2_start)
    g = JointConfig(g.theta0, theta1_goal, theta1_goal + q2_goal)
    return s, g
