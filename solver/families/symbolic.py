"""A family member as CasADi expressions: the symbolic profile a family gives its NLP
(:meth:`solver.families.base.Family.symbolic`)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from solver.families.algebra import (
    FamilyShape,
    Profile,
    ca_root,
    derivative,
    horner,
    profile,
    s_coefficients,
    u_coefficients,
)
from solver.model import Coefficients
from solver.nlp import Params
from solver.nlp_step import shoulder_angle
from solver.transform import x_of_v

__all__ = ["SymbolicMember", "polynomial_member"]


@dataclass(frozen=True)
class SymbolicMember:
    """The symbolic member of an NLP: its profile at given instants τ, and x at given ξ.

    ``k`` holds α0..α3 (symbols); ``h`` = Δθ1, ``sigma`` the elbow sign, ``duration`` the duration the
    NLP sees; ``ucoef`` and ``scoef`` the coefficients of U(ξ) and s(τ) (ascending, expressions)."""

    k: Coefficients
    h: Any
    sigma: Any
    duration: Any
    ucoef: list[Any]
    scoef: list[Any]

    def __call__(self, nodes: Any) -> Profile:
        """The profile (w, x, q2, torques, ...) at the instants ``nodes``."""
        return profile(self.k, self.h, self.sigma, self.duration, self.ucoef, self.scoef, nodes, ca_root)

    def x(self, xi: Any) -> Any:
        """x = cos q2 at ξ."""
        return x_of_v(self.k, -horner(derivative(self.ucoef), xi) / self.h)

    def x_w(self, xi: Any) -> Any:
        """dx/dw at ξ (w = w_in + h ξ)."""
        ddu = derivative(derivative(self.ucoef))
        return -horner(ddu, xi) / (self.h * self.h) / (2.0 * self.k.alpha3)

    def q1(self, prof: Profile, w_in: Any) -> Any:
        """The shoulder angle q1 = θ1 − θ0 along ``prof`` (θ1 = w_in + h ξ)."""
        return shoulder_angle(self.k, w_in + self.h * prof.xi, horner(self.ucoef, prof.xi), prof.x, prof.s2)


def polynomial_member(
    shape: FamilyShape, params: Params, u_free: Sequence[Any], w_free: Sequence[Any], theta0_final: Any
) -> SymbolicMember:
    """The (n, k) member with free u-coefficients ``u_free`` (n − 3), w-coefficients ``w_free`` (k) and
    ``theta0_final``, the problem's data read from the NLP's named parameters
    (:func:`solver.nlp_step.step_params`)."""
    alpha = params["alpha"]
    k = Coefficients(alpha[0], alpha[1], alpha[2], alpha[3], 0.0, 0.0, 0.0, 0.0, 0.0)
    h, u_in, v_in, v_fin = (params[n] for n in ("h", "u_in", "v_in", "v_fin"))
    u_fin = k.alpha0 * theta0_final + params["u_fin_rest"]
    ucoef = u_coefficients(shape.u_degree, (u_in, -h * v_in, u_fin, -h * v_fin), list(u_free))
    scoef = s_coefficients(shape.w_extra, list(w_free))
    return SymbolicMember(k, h, params["sigma"], params["duration"], ucoef, scoef)
