"""The one entry point: a planning problem object and the one-call :func:`plan`.

Flow: validate → kinematics (end-effector form → joint form) → bounds prefilter (refuse outside the
tight bounds before any solver) → feasibility map (the exact b4 interval with θ0_fin fixed, the exact
θ0_fin range with a window; the LP for the refusals and the rest) → optimiser (IPOPT, cached NLP) → exact
certificate → sampled trajectory → result with status. ``auto`` falls back to the three-step manoeuvre
when no single smooth step exists but the request is within the tight bounds.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import Any

from solver.bounds import BOUND_TOL, BaseRotationBounds, base_rotation_bounds
from solver.cycle_bounds import Attitude, CycleRange, check_max_sweep, window_target
from solver.cycle_window import window_cycles
from solver.cycles import plan_multi_step, plan_orientation
from solver.errors import InputError
from solver.families import FamilyShape, PaperFamily, build_family_plan, optimise_family
from solver.feasibility import SingleStepRange, bound_refusal, single_step_range
from solver.joint_limits import x_band
from solver.kinematics import Configuration, JointConfig, resolve_endpoints
from solver.model import System
from solver.nlp import expired
from solver.optimise import optimise_single_step
from solver.plan_limits import enforce_limits
from solver.plan_refine import refine_past_limits, refine_plan
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.refine import RefineSettings
from solver.result import Method, PlanResult, PlanStatus, timed_out
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem
from solver.three_step import plan_three_step_optimised
from solver.validation import check_ranges, check_request

__all__ = ["PlanningProblem", "plan", "plan_single_step", "plan_three_step"]


@dataclass(frozen=True)
class PlanningProblem:
    """A planning request (SI units, radians). :meth:`validate` checks it; :meth:`solve` plans it.

    ``u_degree`` (4..8) and ``w_extra`` (0..4) choose a richer polynomial family for the single step
    (4, 0 is the paper's); ``refine`` (``min_torque_squared`` only) polishes the polynomial plan by
    direct collocation of the free-floating dynamics (:mod:`solver.refine`), with ``refine_settings``
    (default: the solver settings' iteration and time limits). A refinement that fails leaves the
    polynomial plan, ``PlanResult.refinement`` saying why; where the polynomial plan breaks the limits,
    the refinement (which imposes them) starts from the plan without limits.

    ``goal_attitude`` None asks for the goal's θ0 exactly; an :class:`AttitudeWindow` leaves θ0_fin free
    within it (the goal's θ0 is then ignored). ``b4`` is needed by, and only used with,
    ``Objective.FIXED_B4``. ``duration`` is the manoeuvre time [s] (for ``min_time``: ignored, the
    result says the shortest). ``samples`` instants are returned.

    ``allow_cycles`` lets ``auto`` plan a multi-cycle manoeuvre (:mod:`solver.cycles`) for a request
    outside the tight bounds, or whose one and three steps break the limits (False: refuse it, as
    before); ``method`` MULTI_STEP forces one.
    ``max_sweep`` [rad] caps θ1's travel in any one step of it. ``attitude`` ORIENTATION lets θ0_fin be
    the goal's θ0 plus any multiple of 2π (the cheapest is planned).
    """

    start: Configuration
    goal: Configuration
    system: System = field(default_factory=System.table1)
    duration: float = 10.0
    objective: Objective = Objective.MIN_PEAK_TORQUE
    b4: float | None = None
    method: Method = Method.AUTO
    limits: Limits = field(default_factory=Limits)
    goal_attitude: AttitudeWindow | None = None
    samples: int = 201
    settings: SolverSettings = field(default_factory=SolverSettings)
    u_degree: int = 4
    w_extra: int = 0
    refine: bool = False
    refine_settings: RefineSettings | None = None
    allow_cycles: bool = True
    max_sweep: float = math.pi
    attitude: Attitude = Attitude.ANGLE

    @property
    def shape(self) -> FamilyShape:
        """The polynomial family of single steps (validated: u_degree 4..8, w_extra 0..4)."""
        return FamilyShape(self.u_degree, self.w_extra)

    def validate(self) -> None:
        """Raise :class:`InputError` for requests that make no sense, before anything is solved
        (:func:`solver.validation.check_request`)."""
        check_request(self)
        check_max_sweep(self.max_sweep)
        if self.attitude is Attitude.ORIENTATION and self.goal_attitude is not None:
            raise InputError("attitude", self.attitude.value, "orientation needs the goal's θ0, not a window")
        if self.method is Method.MULTI_STEP and self.objective is Objective.FIXED_B4:
            raise InputError("method", self.method.value, "multi_step cannot use objective fixed_b4")

    def solve(self) -> PlanResult:
        """Plan the request; see the module docstring for the flow. The deadline of the settings is
        checked between stages (and stops every solve): when it passes the answer is SOLVER_TIMEOUT."""
        self.validate()
        start, goal = resolve_endpoints(self.system, self.start, self.goal)
        fixed = self.goal_attitude is None and self.attitude is Attitude.ANGLE
        check_ranges(self.system, self.limits, start, goal, goal_theta0=fixed)
        if self.attitude is Attitude.ORIENTATION:
            rng = CycleRange.for_limits(self.system, start, self.limits, self.max_sweep)
            plain = replace(self, start=start, attitude=Attitude.ANGLE)
            return plan_orientation(self.system, start, goal, rng, self.method, plain.solve_for)
        bounds = base_rotation_bounds(self.system, start, goal, x_band(self.system, self.limits))
        refusal = self._prefilter(start, goal, bounds)
        cycles = self.method is Method.MULTI_STEP or (
            refusal is not None and self.method is Method.AUTO and self.allow_cycles
        )
        if refusal is not None and not cycles:  # limits that narrow the bounds: the refinement may keep them
            cycled = self._cycles_of(start, goal, bounds)
            return refine_past_limits(self, refusal, start, goal, bounds, cycled)
        if refusal is not None and self.objective is Objective.FIXED_B4:
            note = "; cycles would reach it, but objective fixed_b4 plans the paper's single step only"
            return replace(refusal, message=refusal.message + note)
        deadline = self.settings.deadline
        if expired(deadline):
            return timed_out(bounds)
        result = self._multi_step(start, goal, bounds) if cycles else self._polynomial(start, goal, bounds)
        if self.refine and refusal is not None and not result.success:  # no cycles: refine past the limits
            result = refusal if refusal.status is PlanStatus.LIMITS_INFEASIBLE else result
        if not self.refine or result.status is PlanStatus.LIMITS_INFEASIBLE or not result.success:
            return refine_past_limits(self, result, start, goal, bounds, self._cycles_of(start, goal, bounds))
        return refine_plan(self, result, start, goal, bounds)

    def solve_for(self, theta0_final: float, method: Method) -> PlanResult:
        """This request with the goal's θ0 replaced by ``theta0_final`` [rad] and ``method``."""
        start, goal = resolve_endpoints(self.system, self.start, self.goal)
        goal = JointConfig(theta0_final, goal.theta1, goal.theta2)
        return replace(self, start=start, goal=goal, method=method).solve()

    def _multi_step(self, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds) -> PlanResult:
        """The multi-cycle manoeuvre, its limits checked; with a θ0_fin window, to the window's point
        nearest the reach, else to other attitudes of the window (:mod:`solver.cycle_window`)."""
        rng = CycleRange.for_limits(self.system, start, self.limits, self.max_sweep)

        def to(theta0: float) -> PlanResult:
            return self._check_limits(plan_multi_step(
                self.system, start, JointConfig(theta0, goal.theta1, goal.theta2), bounds, rng=rng,
                objective=self.objective, limits=self.limits, duration=self.duration, samples=self.samples,
            ))  # fmt: skip

        if (w := self.goal_attitude) is None:
            return to(goal.theta0)
        target = window_target(w.lo, w.hi, start, goal, self.system, rng)
        return window_cycles(to, w.lo, w.hi, target, self.settings.deadline)

    def _polynomial(self, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds) -> PlanResult:
        """The polynomial plan: one smooth step if one exists (unless three steps are asked for),
        else the three-step manoeuvre; for ``auto``, cycles where three steps break the limits."""
        single: PlanResult | None = None
        if self.method is not Method.THREE_STEP:
            single = self._single_step(start, goal, bounds)
            if single.success or self.method is Method.SINGLE_STEP:
                return single
            if single.status is PlanStatus.SOLVER_TIMEOUT:
                return single
            if expired(self.settings.deadline):
                return timed_out(bounds)
        common = self._common()
        three = self._check_limits(
            plan_three_step_optimised(self.system, start, goal, bounds, samples=self.samples, **common)
        )
        if single is not None and self.objective is Objective.FIXED_B4 and three.success:
            # the three steps choose their own b4: say that the given one was not flown, and why
            note = f"; the single step with b4 = {self.b4:g} was not planned ({single.message})"
            three = replace(three, message=three.message + note)
        if three.status is PlanStatus.LIMITS_INFEASIBLE and self._cycles_after() and not self.refine:
            three = cycled if (cycled := self._multi_step(start, goal, bounds)).success else three
        return three

    def _cycles_after(self) -> bool:
        """Whether ``auto`` plans cycles where one and three steps break the limits (not ``fixed_b4``)."""
        return self.method is Method.AUTO and self.allow_cycles and self.objective is not Objective.FIXED_B4

    def _cycles_of(
        self, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds
    ) -> Callable[[], PlanResult] | None:
        """The multi-cycle plan as the last candidate of :func:`~solver.plan_refine.refine_past_limits`
        (None where :meth:`_cycles_after` says no)."""
        return (lambda: self._multi_step(start, goal, bounds)) if self._cycles_after() else None

    def _prefilter(
        self, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds
    ) -> PlanResult | None:
        """Refuse a request beyond the tight bounds (of the limits' band), before any solve."""
        refusal = bound_refusal(self.system, self.limits, start, goal, self.goal_attitude, bounds)
        if refusal is None:
            return None
        status, reason = refusal
        message = reason if status is PlanStatus.OUTSIDE_BOUNDS else f"{status.message}: {reason}"
        return PlanResult(status, message, bounds)

    def _single_step(self, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds) -> PlanResult:
        problem = SingleStepProblem(self.system, start, goal, limits=self.limits)
        structure = problem.structure()
        if not structure.ok:
            return PlanResult(structure.status, f"{structure.status.message} ({structure.detail})", bounds)
        if self.objective is Objective.FIXED_B4 and self.goal_attitude is None:
            assert self.b4 is not None
            theta0_final = goal.theta0
            if problem.degenerate and abs(theta0_final - problem.locked_theta0_final) <= BOUND_TOL:
                theta0_final = problem.locked_theta0_final
            result = problem.build(self.b4, theta0_final, self.duration, self.samples, bounds)
            return self._check_limits(result)
        exact = None
        if self.goal_attitude is None and not (problem.singular_start or problem.singular_end):
            # θ0_fin fixed: the feasibility map is the b4 interval, computed exactly (tangency roots);
            # its midpoint is its Chebyshev centre. A window's map: single_step_range.
            # a richer family starts from the paper family's plan (the same map), or from the unlimited
            # map when no quartic step keeps the ranges (a richer family may keep limits none keeps)
            exact = PaperFamily().b4_interval(problem, goal.theta0)
            if not self.shape.is_paper and (exact is None or not math.isfinite(exact.hi - exact.lo)):
                exact = PaperFamily().b4_interval(SingleStepProblem(self.system, start, goal), goal.theta0)
        if exact is not None and math.isfinite(exact.lo) and math.isfinite(exact.hi):
            centre = (0.5 * (exact.lo + exact.hi), goal.theta0)
            feas = SingleStepRange(True, PlanStatus.OK, "", None, exact, centre)
        else:
            limits = self.limits if self.shape.is_paper else None
            feas = single_step_range(self.system, start, goal, self.goal_attitude, self.settings, limits)
        if not feas.feasible or feas.centre is None:
            status = feas.status if feas.status is not PlanStatus.OK else PlanStatus.NO_SINGLE_STEP_SOLUTION
            if status is PlanStatus.OUTSIDE_BOUNDS:
                status = PlanStatus.NO_SINGLE_STEP_SOLUTION
            return PlanResult(status, f"{status.message}: {feas.detail}", bounds)
        if problem.degenerate:  # q2 held at 0 or π: the one step there is (b4 = 0), no optimisation
            b4, theta0_final = feas.centre
            duration = self.duration
            if self.objective is Objective.MIN_TIME:
                step = Trajectory((problem.segment(b4, theta0_final, self.duration),))
                duration = step.shortest_duration(self.limits.torque, self.limits.joint_rate)
            result = problem.build(b4, theta0_final, duration, self.samples, bounds)
            return self._check_limits(result)
        outcome = optimise_single_step(
            problem,
            theta_range=feas.theta0_final_range,
            start_point=feas.centre,
            b4_range=feas.b4_range,
            fixed_b4=self.b4,
            settings=self.settings,
            **self._common(),
        )
        if not self.shape.is_paper and outcome.status is not PlanStatus.SOLVER_TIMEOUT:
            # A richer family, warm-started from the paper family's optimum, or from the LP centre when
            # the paper family has none (e.g. under limits only the richer family meets).
            b4_warm, theta_warm = (
                (outcome.b4, outcome.theta0_final) if outcome.status is PlanStatus.OK else feas.centre
            )
            warm = PaperFamily().start(problem, b4_warm, theta_warm)
            fallback = outcome.status is PlanStatus.OK  # the paper step answers if IPOPT's is unusable
            family = optimise_family(
                problem, self.shape, warm=warm, settings=self.settings, fallback=fallback, **self._common()
            )
            return self._check_limits(build_family_plan(problem, family, self.samples, bounds))
        if outcome.status is not PlanStatus.OK:
            return PlanResult(
                outcome.status,
                f"{outcome.status.message}: {outcome.detail}",
                bounds,
                certificate=outcome.certificate,
                solver=outcome.stats,
            )
        result = problem.build(outcome.b4, outcome.theta0_final, outcome.duration, self.samples, bounds)
        result = PlanResult(
            result.status, result.message, bounds, result.plan, result.certificate, outcome.stats
        )
        return self._check_limits(result)

    def _common(self) -> dict[str, Any]:
        """The arguments every stage takes from the request: objective, goal window, limits, duration."""
        return {
            "objective": self.objective,
            "window": self.goal_attitude,
            "limits": self.limits,
            "duration": self.duration,
        }

    def _check_limits(self, result: PlanResult) -> PlanResult:
        """:func:`~solver.plan_limits.enforce_limits` with this request's system and limits."""
        return enforce_limits(self.system, self.limits, result)


def plan(
    start: Configuration,
    goal: Configuration,
    *,
    system: System | None = None,
    duration: float = 10.0,
    objective: Objective = Objective.MIN_PEAK_TORQUE,
    b4: float | None = None,
    method: Method = Method.AUTO,
    limits: Limits | None = None,
    goal_attitude: AttitudeWindow | None = None,
    samples: int = 201,
    settings: SolverSettings | None = None,
    u_degree: int = 4,
    w_extra: int = 0,
    refine: bool = False,
    refine_settings: RefineSettings | None = None,
    allow_cycles: bool = True,
    max_sweep: float = math.pi,
    attitude: Attitude = Attitude.ANGLE,
) -> PlanResult:
    """Plan a manoeuvre from ``start`` to ``goal``; see :class:`PlanningProblem` for the arguments.

    Returns a :class:`~solver.result.PlanResult` with an explicit status; raises
    :class:`~solver.errors.InputError` only for invalid input.
    """
    return PlanningProblem(
        start=start,
        goal=goal,
        system=system if system is not None else System.table1(),
        duration=duration,
        objective=objective,
        b4=b4,
        method=method,
        limits=limits if limits is not None else Limits(),
        goal_attitude=goal_attitude,
        samples=samples,
        settings=settings if settings is not None else SolverSettings(),
        u_degree=u_degree,
        w_extra=w_extra,
        refine=refine,
        refine_settings=refine_settings,
        allow_cycles=allow_cycles,
        max_sweep=max_sweep,
        attitude=attitude,
    ).solve()


def plan_single_step(
    system: System,
    start: Configuration,
    goal: Configuration,
    *,
    b4: float,
    duration: float = 10.0,
    samples: int = 201,
) -> PlanResult:
    """The paper's mode: one smooth step with the given ``b4`` to the goal's θ0, i.e. :func:`plan` with
    ``objective=fixed_b4`` and ``method=single_step`` (refusals as there)."""
    return plan(start, goal, system=system, duration=duration, objective=Objective.FIXED_B4, b4=b4,
                method=Method.SINGLE_STEP, samples=samples)  # fmt: skip


def plan_three_step(
    system: System, start: Configuration, goal: Configuration, *, duration: float = 10.0, samples: int = 201
) -> PlanResult:
    """The three-step manoeuvre to the goal's θ0 with the time split of the least peak torque, i.e.
    :func:`plan` with ``method=three_step`` (and ``min_peak_torque``)."""
    return plan(start, goal, system=system, duration=duration, objective=Objective.MIN_PEAK_TORQUE,
                method=Method.THREE_STEP, samples=samples)  # fmt: skip
