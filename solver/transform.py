"""The paper's transformation (A.3) of (θ0, θ1, θ2) to (u, v, w), du + v dw = 0, and its inverse (A.4)."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from solver.model import Coefficients

__all__ = ["inverse_transform", "transform"]

FloatArray = npt.NDArray[np.float64]


def transform(
    k: Coefficients, theta0: float | FloatArray, theta1: float | FloatArray, theta2: float | FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """u = α0 θ0 + α2 θ2 − α3 sin(θ1 − θ2), v = α1 + 2 α3 cos(θ1 − θ2), w = θ1."""
    t0, t1, t2 = (np.asarray(a, dtype=float) for a in (theta0, theta1, theta2))
    u = k.alpha0 * t0 + k.alpha2 * t2 - k.alpha3 * np.sin(t1 - t2)
    v = k.alpha1 + 2.0 * k.alpha3 * np.cos(t1 - t2)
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
    x = (vv - k.alpha1) / (2.0 * k.alpha3)
    q2 = sigma * np.arccos(x)
    theta2 = ww + q2
    theta0 = (uu - k.alpha2 * theta2 - k.alpha3 * np.sin(q2)) / k.alpha0
    return theta0, ww.copy(), theta2
