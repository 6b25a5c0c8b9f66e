"""Where the robot's bodies are in the plane, given its absolute angles (system CM at the origin).

With zero momentum the system centre of mass stays at the origin. For body i with mass m_i, l_i the
distance from joint i to its CM and r_i from its CM to the next joint (for the base: base CM to joint 1),
the base CM p0 satisfies m0 p0 + m1 p1 + m2 p2 = 0, which gives

    p0 = −[(m1 + m2) r0 e(θ0) + (m1 l1 + m2 (l1 + r1)) e(θ1) + m2 l2 e(θ2)] / M,

and the joints and the end effector follow link by link (e(θ) = (cos θ, sin θ)). The end effector
found this way equals the paper's eq. (4): a e(θ0) + b e(θ1) + c e(θ2).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from solver import System

__all__ = ["RobotPose", "base_corners", "base_side", "robot_pose"]

FloatArray = npt.NDArray[np.float64]


def base_side(system: System) -> float:
    """Side [m] of the square drawn for the base: the uniform square plate with the base's mass and
    inertia (I = m s²/6), 1.0 m for the Table 1 system."""
    base = system.bodies[0]
    return math.sqrt(6.0 * base.inertia / base.mass)


@dataclass(frozen=True)
class RobotPose:
    """Positions [m] at N instants, each an (N, 2) array: base CM, joint 1 (shoulder), joint 2 (elbow)
    and end effector; ``theta0`` (N,) is the base attitude [rad]."""

    base: FloatArray
    shoulder: FloatArray
    elbow: FloatArray
    end_effector: FloatArray
    theta0: FloatArray


def _unit(theta: FloatArray) -> FloatArray:
    return np.stack([np.cos(theta), np.sin(theta)], axis=-1)


def robot_pose(
    system: System,
    theta0: FloatArray | float,
    theta1: FloatArray | float,
    theta2: FloatArray | float,
) -> RobotPose:
    """Body positions for absolute angles θ0, θ1, θ2 [rad] (scalars or arrays of one shape)."""
    t0 = np.atleast_1d(np.asarray(theta0, dtype=float))
    t1 = np.atleast_1d(np.asarray(theta1, dtype=float))
    t2 = np.atleast_1d(np.asarray(theta2, dtype=float))
    b0, b1, b2 = system.bodies
    total = b0.mass + b1.mass + b2.mass
    e0, e1, e2 = _unit(t0), _unit(t1), _unit(t2)
    base = (
        -(
            (b1.mass + b2.mass) * b0.r * e0
            + (b1.mass * b1.l + b2.mass * (b1.l + b1.r)) * e1
            + b2.mass * b2.l * e2
        )
        / total
    )
    shoulder = base + b0.r * e0
    elbow = shoulder + (b1.l + b1.r) * e1
    end_effector = elbow + (b2.l + b2.r) * e2
    return RobotPose(base, shoulder, elbow, end_effector, t0)


def base_corners(centre: FloatArray, theta0: float, side: float) -> FloatArray:
    """The (4, 2) corners of the base square centred at ``centre`` and turned by ``theta0`` [rad].

    Corner 0 → corner 1 runs along the base's own x axis, so atan2 of that edge is θ0.
    """
    half = 0.5 * side
    local = np.array([[-half, -half], [half, -half], [half, half], [-half, half]])
    c, s = math.cos(theta0), math.sin(theta0)
    rot = np.array([[c, -s], [s, c]])
    out: FloatArray = np.asarray(centre, dtype=float) + local @ rot.T
    return out
