"""The paper's transformation (A.3) of (θ0, θ1, θ2) to (u, v, w), du + v dw = 0, and its inverse (A.4).

The one home of u, v, x(v) and θ0 from u: every module of the core computes them here. The scalar
helpers take floats, numpy arrays or CasADi expressions alike.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from solver.model import Coefficients

__all__ = ["inverse_transform", "theta0_of_u", "transform", "u_of", "v_of_x", "x_of_v"]

FloatArray = npt.NDArray[np.float64]


def x_of_v(k: Coefficients, v: Any) -> Any:
    """x = (v − α1)/(2 α3) = cos q2, the restriction variable (eq. 23)."""
    return (v - k.alpha1) / (2.0 * k.alpha3)


def v_of_x(k: Coefficients, x: Any) -> Any:
    """v = α1 + 2 α3 x, x = cos q2."""
    return k.alpha1 + 2.0 * k.alpha3 * x


def u_of(k: Coefficients, theta0: Any, theta2: Any, sin_q2: Any) -> Any:
    """u = α0 θ0 + α2 θ2 + α3 sin q2 (= α0 θ0 + α2 θ2 − α3 sin(θ1 − θ2))."""
    return k.alpha0 * theta0 + k.alpha2 * theta2 + k.alpha3 * sin_q2


def theta0_of_u(k: Coefficients, u: Any, theta2: Any, sin_q2: Any) -> Any:
    """θ0 = (u − α2 θ2 − α3 sin q2)/α0, the inverse of :func:`u_of`."""
    return (u - k.alpha2 * theta2 - k.alpha3 * sin_q2) / k.alpha0


def transform(
    k: Coefficients, theta0: float | FloatArray, theta1: float | FloatArray, theta2: float | FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """u = α0 θ0 + α2 θ2 − α3 sin(θ1 − θ2), v = α1 + 2 α3 cos(θ1 − θ2), w = θ1."""
    t0, t1, t2 = (np.asarray(a, dtype=float) for a in (theta0, theta1, theta2))
    u = u_of(k, t0, t2, np.sin(t2 - t1))
    v = v_of_x(k, np.cos(t1 - t2))
    return u, v, t1.copy()


def inverse_transform(
    k: Coefficients,
    u: float | FloatArray,
    v: float | FloatArray,
    w: float | FloatArray,
    sigma: int,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """(θ0, θ1, θ2) from (u, v, w) on the branch ``sigma`` (+1: q2 in [0, π], −1: q2 in [−π, 0]).

    θ1 = w, q2 = σ acos(x) with x = (v − α1)/(2 α3), θ2 = w + q2, θ0 = (u − α2 θ2 − α3 sin q2)/α0.
    ``x`` must lie in [−1, 1] (the algorithmic restriction, eq. 23); values outside give NaN.
    """
    uu, vv, ww = (np.asarray(a, dtype=float) for a in (u, v, w))
    q2 = sigma * np.arccos(x_of_v(k, vv))
    theta2 = ww + q2
    theta0 = theta0_of_u(k, uu, theta2, np.sin(q2))
    return theta0, ww.copy(), theta2
