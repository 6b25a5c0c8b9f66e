"""Richer smooth families: u(w) of degree n = 4..8 and w(t) of degree 5 + k, k = 0..4.

Both are written in normalised variables, ξ = (w − w_in)/h ∈ ℝ (h = Δθ1 ≠ 0) and τ = t/T ∈ [0, 1]:

- w(t) = w_in + h s(τ), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ + τ³(1 − τ)³ Σ_{j<k} c_j (2τ − 1)^j. Every member is
  rest to rest (s(0) = 0, s(1) = 1, s' = s'' = 0 at both ends); for k > 0, s may leave [0, 1] or turn
  back (w(t) non-monotonic).
- U(ξ) = u(w) = H(ξ) + ξ²(1 − ξ)² Σ_{j<n−3} a_j (2ξ − 1)^j, H the cubic Hermite interpolant of the
  boundary values (u and du/dξ = −h v at both ends). For n = 4, a_0 = b4 h⁴ (the paper's quartic).

v = −du/dw holds identically, so the momentum constraint du + v dw = 0 holds for every member; the
restriction variable x = (v − α1)/(2 α3) is affine in (a, θ0_fin). The families are nested (a member
of (n, k) is one of (n + 1, k) and (n, k + 1) with a zero coefficient), so the optimal cost cannot
increase with n or k; the optimiser keeps its warm start when IPOPT ends at a worse local minimum, so
the costs it returns cannot increase either along a chain of warm starts.

The exact certificate generalises :mod:`solver.certificate`: the range of w visited is
[w_in + h min s, w_in + h max s], from the real roots of s'(τ) = τ²(1 − τ)² r(τ) (r has degree k), and
the extrema of x (a polynomial of degree n − 1 in ξ) over that range are at its ends or at the real
roots of U''(ξ).

The optimiser (:func:`optimise_family`) builds one CasADi/IPOPT NLP per structure (n, k, objective,
which limits are given, grid sizes), caches it and re-solves it per request from a warm start (the
paper-family solution, extra coefficients zero). The torques are those of :mod:`solver.dynamics`
applied to CasADi expressions. The paper's family itself (n = 4, k = 0) is left to
:func:`solver.optimise.optimise_single_step`, so that it gives exactly that optimiser's plans.
"""

from solver.families.algebra import U_DEGREES, W_EXTRAS, FamilyShape
from solver.families.base import Family
from solver.families.family_nlp import family_solver_builds
from solver.families.general import PolynomialFamily
from solver.families.optimise import optimise_family
from solver.families.outcome import FamilyOutcome, build_family_plan, dense_cost
from solver.families.paper import PaperFamily
from solver.families.polynomial import (
    FamilyCertificate,
    FamilyPath,
    FamilySegment,
    FamilyStart,
)

__all__ = [
    "U_DEGREES",
    "W_EXTRAS",
    "Family",
    "FamilyCertificate",
    "FamilyOutcome",
    "FamilyPath",
    "FamilySegment",
    "FamilyShape",
    "FamilyStart",
    "PaperFamily",
    "PolynomialFamily",
    "build_family_plan",
    "dense_cost",
    "family_of",
    "family_solver_builds",
    "optimise_family",
]


def family_of(shape: FamilyShape) -> Family:
    """The family of ``shape``: the paper's for (4, 0), the general (n, k) family otherwise."""
    if shape.is_paper:
        return PaperFamily()
    return PolynomialFamily(shape)
