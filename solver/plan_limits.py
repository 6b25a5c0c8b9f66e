"""The last gate of every plan: the limits it must keep, checked on the plan itself."""

from __future__ import annotations

from dataclasses import replace

from solver.joint_limits import limit_margins
from solver.model import System
from solver.problem import Limits
from solver.result import PlanResult, PlanStatus

__all__ = ["REFINABLE", "enforce_limits"]

#: The refusals under limits that ``refine`` answers by refining from the plan without them (the
#: collocation imposes them): the plan breaks them or they narrow the bounds, or the solver gave up.
REFINABLE = frozenset({PlanStatus.LIMITS_INFEASIBLE, PlanStatus.SOLVER_FAILED})


def enforce_limits(system: System, limits: Limits, result: PlanResult) -> PlanResult:
    """``result`` as :attr:`PlanStatus.LIMITS_INFEASIBLE` when its plan breaks ``limits`` (peak torque
    and rate, the joint ranges and the keep-out disc: :func:`~solver.joint_limits.limit_margins`);
    a plan that keeps them gets its margins. Results without a plan pass unchanged."""
    if not result.success or result.plan is None:
        return result
    plan = result.plan
    broken = limits.broken_by(plan.peak_torque, plan.peak_joint_rate)
    if limits.has_ranges:
        margins = limit_margins(system, limits, plan.trajectory, plan.certificate)
        broken = "; ".join(b for b in (broken, margins.broken(limits)) if b)
        result = replace(result, plan=replace(plan, margins=margins))
    if not broken:
        return result
    return PlanResult(
        PlanStatus.LIMITS_INFEASIBLE,
        f"{PlanStatus.LIMITS_INFEASIBLE.message}: {broken}",
        result.bounds,
        None,
        result.certificate,
        result.solver,
    )
