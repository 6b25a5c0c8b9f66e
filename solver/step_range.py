"""What one single step can do for a request (the feasibility map's answer, :class:`SingleStepRange`)."""

from __future__ import annotations

from dataclasses import dataclass

from solver.bounds import Interval
from solver.result import PlanStatus

__all__ = ["SingleStepRange"]


@dataclass(frozen=True)
class SingleStepRange:
    """What one single step can do for a request.

    ``theta0_final_range``: the θ0_fin [rad] (absolute) reachable within the goal's window (or free),
    exact (:func:`~solver.theta_range.exact_theta0_range`); ``b4_range``: the feasible b4 for the
    requested θ0_fin, exact (tangency roots, :meth:`SingleStepProblem.exact_b4_interval`), None when
    θ0_fin is free or none exists;
    ``centre``: a robust interior (b4, θ0_fin), the optimiser's starting point; ``status``: the LP status
    or the structural reason (a :class:`~solver.result.PlanStatus`) no single step exists.
    """

    feasible: bool
    status: PlanStatus
    detail: str
    theta0_final_range: Interval | None = None
    b4_range: Interval | None = None
    centre: tuple[float, float] | None = None
