"""The general (n, k) family behind the :class:`~solver.families.base.Family` interface."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from solver.certificate import Certificate
from solver.families.algebra import FamilyShape
from solver.families.base import Family
from solver.families.polynomial import FamilyPath, FamilySegment, FamilyStart
from solver.families.symbolic import SymbolicMember, polynomial_member
from solver.nlp import Params
from solver.single_step import SingleStepProblem

__all__ = ["PolynomialFamily"]


class PolynomialFamily(Family):
    """The general (n, k) family behind the :class:`~solver.families.base.Family` interface: its free
    parameters are the n − 3 u-coefficients then the k w-coefficients."""

    def __init__(self, shape: FamilyShape) -> None:
        self.shape = shape

    @property
    def n_free(self) -> int:
        """(n − 3) + k."""
        return self.shape.u_free + self.shape.w_extra

    def path(self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float) -> FamilyPath:
        """The member as a :class:`FamilyPath`."""
        n_u = self.shape.u_free
        return FamilyPath.of(problem, self.shape, params[:n_u], params[n_u:], theta0_final)

    def segment(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float, duration: float
    ) -> FamilySegment:
        """The member's segment."""
        path = self.path(problem, params, theta0_final)
        return FamilySegment(path, duration, theta0_final, problem.q2_in, problem.q2_fin)

    def certificate(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float
    ) -> Certificate:
        """The exact certificate over the visited range of w (see :meth:`FamilyPath.certify`)."""
        return self.path(problem, params, theta0_final).certify().as_certificate()

    def symbolic(self, params: Params, free: Sequence[Any], theta0_final: Any) -> SymbolicMember:
        """The member of the u-coefficients ``free[:n − 3]`` and w-coefficients ``free[n − 3:]``."""
        n_u = self.shape.u_free
        return polynomial_member(self.shape, params, free[:n_u], free[n_u:], theta0_final)

    def embed(self, problem: SingleStepProblem, start: FamilyStart) -> tuple[float, ...]:
        """A smaller family's member, padded with zero coefficients (the families are nested)."""
        u, w = start.padded(self.shape)
        return (*u, *w)
