"""``refine``: the collocation refinement (:mod:`solver.refine`) of a request's polynomial plan, and the
refinement of a request whose polynomial plan breaks its limits (the collocation imposes them itself,
so it starts from the plan without limits)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

from solver.bounds import BaseRotationBounds
from solver.cycles import refine_intervals, refined_multi_step
from solver.kinematics import JointConfig
from solver.nlp import expired
from solver.plan_limits import REFINABLE, enforce_limits
from solver.problem import Limits
from solver.refine import RefineSettings, build_refined_plan
from solver.refine import refine as refine_trajectory
from solver.result import Method, PlanResult, PlanStatus, Refinement, timed_out

if TYPE_CHECKING:
    from solver.planner import PlanningProblem

__all__ = ["refine_past_limits", "refine_plan", "timed_out"]


def refine_plan(
    request: PlanningProblem,
    result: PlanResult,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
) -> PlanResult:
    """The collocation refinement of ``request``'s successful polynomial plan ``result`` (joint-form
    ``start`` and ``goal``): the refined plan if it passes the request's limits, else ``result`` with
    the refinement's reason (:class:`~solver.result.Refinement`); SOLVER_TIMEOUT when the deadline
    passes."""
    assert result.plan is not None
    settings, deadline = request.settings, request.settings.deadline
    if expired(deadline):
        return timed_out(bounds)
    default = RefineSettings(
        intervals=refine_intervals(len(result.plan.trajectory.segments)),
        max_iter=settings.max_iter,
        max_cpu_time=settings.max_cpu_time,
    )
    refined = refine_trajectory(
        request.system, start, goal, result.plan.trajectory, duration=request.duration,
        limits=request.limits, window=request.goal_attitude, deadline=deadline,
        settings=request.refine_settings if request.refine_settings is not None else default,
    )  # fmt: skip
    if refined.status is PlanStatus.SOLVER_TIMEOUT and expired(deadline):
        return timed_out(bounds)
    built = build_refined_plan(refined, start, goal, request.samples, bounds, method=result.plan.method)
    plan = enforce_limits(request.system, request.limits, built)
    if result.plan.method is Method.MULTI_STEP:
        plan = refined_multi_step(plan, result.plan)
    if plan.success:
        return replace(plan, refinement=Refinement(True, "", refined.stats))
    # the refinement gave nothing that may be flown: keep the polynomial plan, and say so
    reason = plan.message if refined.success else f"{refined.status.value}: {refined.detail}"
    return replace(result, refinement=Refinement(False, reason, refined.stats))


def refine_past_limits(
    request: PlanningProblem,
    refusal: PlanResult,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    cycles: Callable[[], PlanResult] | None = None,
) -> PlanResult:
    """``refine`` where the plan breaks the limits, they narrow the bounds or the solver gave up under
    them (``refusal``, :data:`~solver.plan_limits.REFINABLE`; any other result, or a request without
    ``refine`` or limits, is returned as it is): the collocation imposes the limits itself, so it starts
    from the plan without limits. Its plan when that passes the dense limit check (the message then
    says what the polynomial plan did); else, when ``cycles`` (the multi-cycle plan, for ``auto``) keeps
    the limits, that plan refined if the refinement keeps them; else ``refusal``, its message saying why
    the refinement gave no plan. SOLVER_TIMEOUT when the deadline passes."""
    if not request.refine or refusal.status not in REFINABLE or request.limits == Limits():
        return refusal
    loose = replace(request, start=start, goal=goal, limits=Limits(), refine=False).solve()
    if loose.status is PlanStatus.SOLVER_TIMEOUT:
        return timed_out(bounds)
    if not loose.success or loose.plan is None:
        note = (
            f"; refine: the plan without limits, which the refinement starts from, failed ({loose.message})"
        )
        return replace(refusal, message=refusal.message + note)
    out = refine_plan(request, loose, start, goal, bounds)
    if out.status is PlanStatus.SOLVER_TIMEOUT:
        return out
    if out.refinement is not None and out.refinement.converged:
        did = "breaks them" if refusal.status is PlanStatus.LIMITS_INFEASIBLE else "failed under them"
        note = (
            "; the refinement started from the plan without limits (the figures above compare with it), "
            f"as the polynomial plan {did}: {_what_broke(refusal.message)}"
        )
        return replace(out, message=out.message + note)
    if cycles is not None and (cycled := cycles()).success:
        return refine_plan(request, cycled, start, goal, bounds)  # cycles keep them: refined if that may be
    reason = _what_broke(out.refinement.reason) if out.refinement is not None else out.message
    note = f"; refine: the refinement from the plan without limits gave no plan within them ({reason})"
    return replace(refusal, message=refusal.message + note, refinement=out.refinement)


def _what_broke(message: str) -> str:
    """A LIMITS_INFEASIBLE message without its generic lead (which names every kind of limit)."""
    lead = f"{PlanStatus.LIMITS_INFEASIBLE.message}: "
    return message[len(lead) :] if message.startswith(lead) else message
