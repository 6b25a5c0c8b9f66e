"""The ``Family`` interface: what every family of smooth single steps provides (after python-control's
flatsys basis families: one small interface, concrete families behind it).

A family knows its free parameters, the member (an evaluable segment) for given parameters and θ0_fin,
that member's exact certificate, its symbolic profile for the NLP, and how to embed a smaller family's
member as its warm start. The
paper's family (:class:`~solver.families.paper.PaperFamily`, b4) and the general (n, k) family
(:class:`~solver.families.polynomial.PolynomialFamily`) implement it; :func:`family_of` picks one.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any

from solver.certificate import Certificate
from solver.families.algebra import FamilyShape
from solver.families.polynomial import FamilyStart
from solver.families.symbolic import SymbolicMember
from solver.nlp import Params
from solver.segments import Segment
from solver.single_step import SingleStepProblem

__all__ = ["Family"]


class Family(ABC):
    """A family of smooth rest-to-rest single steps between the endpoints of a :class:`SingleStepProblem`."""

    shape: FamilyShape

    @property
    @abstractmethod
    def n_free(self) -> int:
        """The number of free parameters (θ0_fin aside)."""

    @abstractmethod
    def segment(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float, duration: float
    ) -> Segment:
        """The member with ``params`` ending at ``theta0_final``, flown in ``duration`` seconds."""

    @abstractmethod
    def certificate(
        self, problem: SingleStepProblem, params: Sequence[float], theta0_final: float
    ) -> Certificate:
        """The member's exact certificate (the range of x = cos q2 over the motion)."""

    @abstractmethod
    def symbolic(self, params: Params, free: Sequence[Any], theta0_final: Any) -> SymbolicMember:
        """The member as CasADi expressions of the free parameters ``free`` and ``theta0_final`` (NLP
        variables, unscaled), the problem's data being the NLP's named parameters ``params``
        (:func:`solver.nlp_step.step_params`): the symbolic profile of the NLP's rows."""

    @abstractmethod
    def embed(self, problem: SingleStepProblem, start: FamilyStart) -> tuple[float, ...]:
        """The parameters of this family's member that equals ``start`` (a member of a smaller family)."""
