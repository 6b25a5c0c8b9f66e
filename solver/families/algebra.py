"""The polynomial algebra of the families: shapes, coefficients in normalised variables, the
profile of a step (numpy or CasADi), and real roots on an interval. See :mod:`solver.families`."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt
from numpy.polynomial import polynomial as npoly

from solver.dynamics import arm_loads, elbow_rates
from solver.model import Coefficients
from solver.transform import x_of_v
from solver.validation import check_choice

FloatArray = npt.NDArray[np.float64]

#: Allowed degrees of u(w) and numbers of extra w(t) coefficients.
U_DEGREES = (4, 5, 6, 7, 8)
W_EXTRAS = (0, 1, 2, 3, 4)

_QUINTIC = (0.0, 0.0, 0.0, 10.0, -15.0, 6.0)
#: Ascending coefficients in ξ of the cubic Hermite basis h00, h10, h01, h11 on [0, 1].
_HERMITE = (
    (1.0, 0.0, -3.0, 2.0),
    (0.0, 1.0, -2.0, 1.0),
    (0.0, 0.0, 3.0, -2.0),
    (0.0, 0.0, -1.0, 1.0),
)


# --------------------------------------------------------------------------------------------------
# Shapes and the polynomial algebra (arithmetic only: floats, numpy arrays and CasADi expressions)


@dataclass(frozen=True)
class FamilyShape:
    """A family: ``u_degree`` n (4..8; n − 3 free u-coefficients) and ``w_extra`` k (0..4 free
    w(t)-coefficients). ``FamilyShape(4, 0)`` is the paper's family. Invalid values raise
    :class:`~solver.errors.InputError` naming the field."""

    u_degree: int = 4
    w_extra: int = 0

    def __post_init__(self) -> None:
        for name, allowed in (("u_degree", U_DEGREES), ("w_extra", W_EXTRAS)):
            object.__setattr__(self, name, check_choice(name, getattr(self, name), allowed))

    @property
    def u_free(self) -> int:
        """Number of free coefficients of u(w): n − 3."""
        return self.u_degree - 3

    @property
    def is_paper(self) -> bool:
        """True for the paper's family (quartic u, quintic w)."""
        return self.u_degree == 4 and self.w_extra == 0


def horner(coeffs: Sequence[Any], x: Any) -> Any:
    """Σ coeffs[i] xⁱ (ascending coefficients), by Horner's rule."""
    out: Any = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        out = out * x + c
    return out


def derivative(coeffs: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of the derivative (at least one coefficient)."""
    out = [coeffs[i] * float(i) for i in range(1, len(coeffs))]
    return out if out else [0.0 * coeffs[0]]


@lru_cache(maxsize=16)
def _bubble(power: int, count: int, length: int) -> tuple[tuple[float, ...], ...]:
    """Ascending coefficients (padded to ``length``) of y^power (1 − y)^power (2y − 1)^j, j < count."""
    base = npoly.polymul(npoly.polypow([0.0, 1.0], power), npoly.polypow([1.0, -1.0], power))
    cols = []
    for j in range(count):
        c = npoly.polymul(base, npoly.polypow([-1.0, 2.0], j))
        padded = np.zeros(length)
        padded[: c.size] = c
        cols.append(tuple(float(v) for v in padded))
    return tuple(cols)


@lru_cache(maxsize=8)
def rate_basis(w_extra: int) -> FloatArray:
    """Row j: ascending coefficients (length k + 1) of 3(1 − 2τ) φ_j + τ(1 − τ) φ_j', φ_j = (2τ − 1)^j."""
    rows = np.zeros((w_extra, w_extra + 1))
    tau = npoly.Polynomial([0.0, 1.0])
    for j in range(w_extra):
        phi = npoly.Polynomial([-1.0, 2.0]) ** j
        row = (3.0 * (1.0 - 2.0 * tau) * phi + tau * (1.0 - tau) * phi.deriv()).coef
        rows[j, : row.size] = row
    rows.setflags(write=False)
    return rows


def u_coefficients(u_degree: int, ends: Sequence[Any], free: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of U(ξ) (degree ``u_degree``) for ``ends`` = (u_in, dU/dξ(0), u_fin,
    dU/dξ(1)) and the ``free`` coefficients a_j (n − 3 of them)."""
    length = u_degree + 1
    out: list[Any] = [0.0] * length
    for basis, value in zip(_HERMITE, ends, strict=True):
        for i, b in enumerate(basis):
            if b != 0.0:
                out[i] = out[i] + b * value
    for col, a in zip(_bubble(2, u_degree - 3, length), free, strict=True):
        for i, b in enumerate(col):
            if b != 0.0:
                out[i] = out[i] + b * a
    return out


def s_coefficients(w_extra: int, free: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of s(τ) (degree 5 + ``w_extra``) for the ``free`` coefficients c_j."""
    length = 6 + w_extra
    out: list[Any] = [*_QUINTIC, *([0.0] * w_extra)]
    for col, c in zip(_bubble(3, w_extra, length), free, strict=True):
        for i, b in enumerate(col):
            if b != 0.0:
                out[i] = out[i] + b * c
    return out


@dataclass(frozen=True)
class Profile:
    """Everything the torques need along a step, at given instants (numpy or CasADi)."""

    xi: Any
    x: Any
    s2: Any
    d_w: Any
    dd_w: Any
    d_q2: Any
    dd_q2: Any
    dd_theta0: Any
    tau1: Any
    tau2: Any
    d_q1: Any


def profile(
    k: Coefficients,
    h: Any,
    sigma: Any,
    duration: Any,
    ucoef: Sequence[Any],
    scoef: Sequence[Any],
    tau: Any,
    root: Callable[[Any], Any],
) -> Profile:
    """The step at instants τ = t/T: w(t), x(w(t)), q2 and its derivatives, θ̈0, torques, q̇1.

    ``root(y)`` is √y for y >= 0 (numpy or CasADi flavour); s2 = σ root(1 − x²).
    """
    ds_coef = derivative(scoef)
    xi = horner(scoef, tau)
    d_w = h * horner(ds_coef, tau) / duration
    dd_w = h * horner(derivative(ds_coef), tau) / (duration * duration)
    du = derivative(ucoef)
    ddu = derivative(du)
    scale = 1.0 / (2.0 * k.alpha3)  # dx/dv
    x = x_of_v(k, -horner(du, xi) / h)
    x_w = -horner(ddu, xi) / (h * h) * scale
    x_ww = -horner(derivative(ddu), xi) / (h * h * h) * scale
    s2 = sigma * root(1.0 - x * x)
    d_q2, dd_q2 = elbow_rates(x, x_w, x_ww, s2, d_w, dd_w)
    dd_theta0, tau1, tau2, d_q1 = arm_loads(k, x, s2, d_w, dd_w, d_q2, dd_q2)
    return Profile(xi, x, s2, d_w, dd_w, d_q2, dd_q2, dd_theta0, tau1, tau2, d_q1)


def np_root(y: Any) -> Any:
    return np.sqrt(np.maximum(y, 0.0))


def ca_root(y: Any) -> Any:
    return ca.sqrt(ca.fmax(y, 1e-12))


def real_roots_in(coeffs: FloatArray, lo: float, hi: float) -> FloatArray:
    """The real parts of all roots of the polynomial ``coeffs`` (ascending) that lie in [lo, hi].

    Extra candidates (real parts of complex roots) are harmless: evaluating a polynomial at more
    points of the interval cannot hide its extremes, and near-double real roots are never lost.
    Leading terms below 1e-14 of the polynomial's size on the interval are dropped first (they move
    its values there by less than that, and would make the companion matrix overflow).
    """
    c = np.asarray(coeffs, dtype=float)
    reach = max(1.0, abs(lo), abs(hi))
    size = np.abs(c) * reach ** np.arange(c.size)
    if not np.all(np.isfinite(size)) or float(np.max(size, initial=0.0)) == 0.0:
        return np.zeros(0)
    keep = np.flatnonzero(size > 1e-14 * float(np.max(size)))
    c = c[: int(keep[-1]) + 1]
    if c.size <= 1:
        return np.zeros(0)
    roots = npoly.polyroots(c)
    re = np.real(roots)
    return np.asarray(re[(re >= lo) & (re <= hi) & np.isfinite(re)], dtype=float)
