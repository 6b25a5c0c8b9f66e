"""Sampled motion of the robot: angles, rates, accelerations and torques at given instants."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np
import numpy.typing as npt

from solver.dynamics import arm_loads, base_rate
from solver.model import Coefficients

__all__ = ["Motion", "motion_from_paths"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Motion:
    """The state of the robot at the instants ``t`` [s]: angles [rad], rates [rad/s], accelerations
    [rad/s²], joint torques [N m] and the end effector (x_e, y_e) [m] relative to the system CM.
    q1 = θ1 − θ0 and q2 = θ2 − θ1 are the joint angles."""

    t: FloatArray
    theta0: FloatArray
    theta1: FloatArray
    theta2: FloatArray
    q1: FloatArray
    q2: FloatArray
    d_theta0: FloatArray
    d_theta1: FloatArray
    d_theta2: FloatArray
    d_q1: FloatArray
    d_q2: FloatArray
    dd_theta0: FloatArray
    dd_theta1: FloatArray
    dd_theta2: FloatArray
    dd_q1: FloatArray
    dd_q2: FloatArray
    tau1: FloatArray
    tau2: FloatArray
    x_e: FloatArray
    y_e: FloatArray

    @classmethod
    def concatenate(cls, parts: list[Motion]) -> Motion:
        """Join motions sampled on consecutive time ranges."""
        if not parts:
            empty = np.zeros(0)
            return cls(**{f.name: empty for f in fields(cls)})
        return cls(**{f.name: np.concatenate([getattr(p, f.name) for p in parts]) for f in fields(cls)})

    def __len__(self) -> int:
        return int(self.t.shape[0])


def motion_from_paths(
    k: Coefficients,
    t: FloatArray,
    theta0: FloatArray,
    theta1: tuple[FloatArray, FloatArray, FloatArray],
    q2: tuple[FloatArray, FloatArray, FloatArray],
    c2: FloatArray,
    s2: FloatArray,
) -> Motion:
    """Complete a motion from θ0 and the (value, rate, acceleration) of θ1 and q2.

    ``c2``, ``s2`` are cos q2 and sin q2 (passed in so that degenerate segments stay exact).
    """
    th1, d1, dd1 = theta1
    qq2, dq2, ddq2 = q2
    d0 = base_rate(k, c2, d1, dq2)
    dd0, tau1, tau2, _ = arm_loads(k, c2, s2, d1, dd1, dq2, ddq2)
    dd2 = dd1 + ddq2
    theta2 = th1 + qq2
    return Motion(
        t=t,
        theta0=theta0,
        theta1=th1,
        theta2=theta2,
        q1=th1 - theta0,
        q2=qq2,
        d_theta0=d0,
        d_theta1=d1,
        d_theta2=d1 + dq2,
        d_q1=d1 - d0,
        d_q2=dq2,
        dd_theta0=dd0,
        dd_theta1=dd1,
        dd_theta2=dd2,
        dd_q1=dd1 - dd0,
        dd_q2=ddq2,
        tau1=tau1,
        tau2=tau2,
        x_e=k.a * np.cos(theta0) + k.b * np.cos(th1) + k.c * np.cos(theta2),
        y_e=k.a * np.sin(theta0) + k.b * np.sin(th1) + k.c * np.sin(theta2),
    )
