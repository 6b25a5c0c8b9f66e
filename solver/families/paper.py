"""The paper's family (u a quartic in w, w a quintic in t) behind the :class:`Family` interface: its one
free parameter is b4, its closed forms are those of :class:`~solver.single_step.SingleStepProblem`
(the exact b4 interval by tangency roots, the locked elbow, the exact certificate)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from solver.bounds import Interval
from solver.certificate import Certificate
from solver.families.algebra import FamilyShape
from solver.families.base import Family
from solver.families.polynomial import FamilyStart
from solver.families.symbolic import SymbolicMember, polynomial_member
from solver.nlp import Params
from solver.segments import Segment
from solver.single_step import SingleStepProblem

__all__ = ["PaperFamily"]


class PaperFamily(Family):
    """u = b4 w⁴ + …: the member for (b4,) is the quartic step (the locked elbow when q2 is held)."""

    shape = FamilyShape(4, 0)

    @property
    def n_free(self) -> int:
        """One: b4."""
        return 1

    def segment(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float, duration: float
    ) -> Segment:
        """The quartic (or locked-elbow) segment of b4 = ``params[0]``."""
        return problem.segment(params[0], theta0_final, duration)

    def certificate(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float
    ) -> Certificate:
        """The exact certificate (docs/method.md fact 2)."""
        return problem.certificate(params[0], theta0_final)

    def symbolic(self, params: Params, free: Sequence[Any], theta0_final: Any) -> SymbolicMember:
        """The quartic of b4 = ``free[0]``: the (4, 0) member with a_0 = b4 h⁴."""
        h = params["h"]
        return polynomial_member(self.shape, params, (free[0] * h**4,), (), theta0_final)

    def embed(self, problem: SingleStepProblem, start: FamilyStart) -> tuple[float, ...]:
        """b4 = a_0 / h⁴ of a paper-family start (the family has no smaller one)."""
        (u,), _ = start.padded(self.shape)
        return (u / problem.h**4,)

    def start(self, problem: SingleStepProblem, b4: float, theta0_final: float) -> FamilyStart:
        """The member (b4, θ0_fin) as a warm start for a richer family (a_0 = b4 h⁴, the rest zero)."""
        return FamilyStart.from_b4(problem, b4, theta0_final)

    def b4_interval(self, problem: SingleStepProblem, theta0_final: float) -> Interval | None:
        """The exact interval of feasible b4 for a fixed θ0_fin (docs/method.md fact 1), or None."""
        return problem.exact_b4_interval(theta0_final)
