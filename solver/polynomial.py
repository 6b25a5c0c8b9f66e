"""The paper's polynomial family: a rest-to-rest quintic w(t) and a quartic u(w) (eqs. 6, 7, 24, 25).

The quartic is stored in the shifted variable ω = w − w_in (better conditioned; b4 is the same in
both forms) and reported in absolute w as [b4, b3, b2, b1, b0] (w in radians).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from solver.model import Coefficients
from solver.transform import x_of_v

__all__ = ["QuarticPath", "quintic", "quintic_in_time", "quintic_peak_acceleration", "quintic_peak_rate"]

FloatArray = npt.NDArray[np.float64]


def quintic(tau: Any) -> tuple[Any, Any, Any]:
    """The rest-to-rest quintic s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on τ ∈ [0, 1], with ds/dτ and d²s/dτ².

    Works on floats, numpy arrays and CasADi expressions.
    """
    tau2 = tau * tau
    s = tau2 * tau * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau2 * (1.0 - tau) * (1.0 - tau)
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return s, ds, dds


def quintic_in_time(t: FloatArray, duration: float) -> tuple[FloatArray, FloatArray, FloatArray]:
    """s, ds/dt and d²s/dt² of the quintic at instants ``t`` [s] of a step of ``duration`` [s]
    (``t`` clipped to the step)."""
    tau = np.clip(np.asarray(t, dtype=float) / duration, 0.0, 1.0)
    s, ds, dds = quintic(tau)
    return s, ds / duration, dds / duration**2


def quintic_peak_rate() -> float:
    """max ds/dτ = 15/8 (at τ = 1/2)."""
    return 15.0 / 8.0


def quintic_peak_acceleration() -> float:
    """max |d²s/dτ²| = 10/√3 (at τ = 1/2 ± √3/6)."""
    return 10.0 / math.sqrt(3.0)


@dataclass(frozen=True)
class QuarticPath:
    """u(ω) = b4 ω⁴ + c3 ω³ + c2 ω² + c1 ω + c0 with ω = w − w_in ∈ [0, h] (h = Δθ1 ≠ 0).

    ``shifted`` holds (b4, c3, c2, c1, c0). The restriction variable is x(ω) = (v − α1)/(2 α3) = cos q2
    with v = −du/dω, a cubic in ω.
    """

    k: Coefficients
    w_in: float
    h: float
    shifted: tuple[float, float, float, float, float]

    @classmethod
    def through(
        cls,
        k: Coefficients,
        w_in: float,
        w_fin: float,
        u_in: float,
        u_fin: float,
        v_in: float,
        v_fin: float,
        b4: float,
    ) -> QuarticPath:
        """The quartic with leading coefficient ``b4`` meeting u and v = −u' at both ends."""
        h = w_fin - w_in
        r1 = u_fin - u_in + v_in * h - b4 * h**4
        r2 = v_in - v_fin - 4.0 * b4 * h**3
        c3 = (r2 - 2.0 * r1 / h) / h**2
        c2 = (3.0 * r1 - h * r2) / h**2
        return cls(k, w_in, h, (b4, c3, c2, -v_in, u_in))

    @property
    def b4(self) -> float:
        """The free coefficient b4 (the same in absolute and shifted form)."""
        return self.shifted[0]

    def absolute(self) -> tuple[float, float, float, float, float]:
        """[b4, b3, b2, b1, b0] of u(w) in absolute w (radians)."""
        b4, c3, c2, c1, c0 = self.shifted
        s = self.w_in
        return (
            b4,
            c3 - 4.0 * b4 * s,
            c2 - 3.0 * c3 * s + 6.0 * b4 * s**2,
            c1 - 2.0 * c2 * s + 3.0 * c3 * s**2 - 4.0 * b4 * s**3,
            c0 - c1 * s + c2 * s**2 - c3 * s**3 + b4 * s**4,
        )

    def u(self, omega: Any) -> Any:
        """u at ω."""
        b4, c3, c2, c1, c0 = self.shifted
        return c0 + omega * (c1 + omega * (c2 + omega * (c3 + omega * b4)))

    def x(self, omega: Any) -> tuple[Any, Any, Any]:
        """x = (v − α1)/(2 α3) and its first two ω-derivatives, at ω."""
        b4, c3, c2, c1, _ = self.shifted
        scale = 1.0 / (2.0 * self.k.alpha3)
        v = -(c1 + omega * (2.0 * c2 + omega * (3.0 * c3 + omega * 4.0 * b4)))
        dv = -(2.0 * c2 + omega * (6.0 * c3 + omega * 12.0 * b4))
        ddv = -(6.0 * c3 + omega * 24.0 * b4)
        return x_of_v(self.k, v), dv * scale, ddv * scale

    def x_only(self, omega: Any) -> Any:
        """x = (v − α1)/(2 α3) at ω: the first value of :meth:`x` (the same numbers), without the
        derivatives (the scans' b4 intervals need x alone)."""
        b4, c3, c2, c1, _ = self.shifted
        return x_of_v(self.k, -(c1 + omega * (2.0 * c2 + omega * (3.0 * c3 + omega * 4.0 * b4))))

    def x_polynomial(self) -> FloatArray:
        """Coefficients of x(ω) = (v − α1)/(2 α3), highest power first (a cubic in ω)."""
        b4, c3, c2, c1, _ = self.shifted
        scale = 1.0 / (2.0 * self.k.alpha3)
        return np.array([-4.0 * b4, -3.0 * c3, -2.0 * c2, -c1 - self.k.alpha1], dtype=float) * scale

    def critical_points(self) -> FloatArray:
        """The ω strictly inside the segment where dx/dω = 0 (real roots of a quadratic)."""
        b4, c3, c2, _, _ = self.shifted
        qa, qb, qc = 12.0 * b4, 6.0 * c3, 2.0 * c2
        lo, hi = min(0.0, self.h), max(0.0, self.h)
        scale = max(abs(qa) * self.h**2, abs(qb) * abs(self.h), abs(qc), 1e-300)
        if abs(qa) * self.h**2 <= 1e-14 * scale:
            roots = [] if abs(qb) * abs(self.h) <= 1e-14 * scale else [-qc / qb]
        else:
            disc = qb * qb - 4.0 * qa * qc
            if disc < 0.0:
                roots = []
            else:
                sq = math.sqrt(disc)
                q = -0.5 * (qb + math.copysign(sq, qb))
                roots = [q / qa] + ([qc / q] if q != 0.0 else [])
        return np.array([r for r in roots if lo < r < hi], dtype=float)
