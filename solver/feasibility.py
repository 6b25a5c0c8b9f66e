"""The feasibility report of a request: the bounds, the single steps' map, and a verdict.

The map of single steps is the polygon of :mod:`solver.polygon_map` (an LP on a w grid) and, for a
fixed θ0_fin, the exact b4 interval (docs/method.md fact 1); with joint ranges or a keep-out disc, both
keep x = cos q2 within their band (fact 8), and so do the bounds. The shoulder range q1 = θ1 − θ0 is
nonlinear: it is not part of the bounds nor of the map (the planner checks it on every plan).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from scipy.optimize import minimize_scalar

from solver.bounds import BOUND_TOL, BaseRotationBounds, BoundCheck, Interval, base_rotation_bounds, narrowing
from solver.cycle_bounds import (
    Attitude,
    CycleRange,
    CycleReport,
    check_max_sweep,
    cycle_report,
    orientation_targets,
    window_target,
)
from solver.joint_limits import x_band
from solver.kinematics import Configuration, JointConfig, resolve_endpoints
from solver.model import System
from solver.polygon_map import LPStatus, PolygonMap, polygon_map
from solver.problem import AttitudeWindow, Limits, SolverSettings
from solver.result import PlanStatus
from solver.single_step import SingleStepProblem, band_names
from solver.step_range import SingleStepRange
from solver.theta_range import exact_theta0_range
from solver.validation import check_ranges, check_types
from solver.window_scan import window_map

__all__ = [
    "FeasibilityReport",
    "LPStatus",
    "PolygonMap",
    "SingleStepRange",
    "Verdict",
    "bound_refusal",
    "feasibility",
    "polygon_map",
    "single_step_range",
]


class Verdict(Enum):
    """How a request can be flown."""

    SINGLE_STEP = "single_step"
    THREE_STEP = "three_step"
    MULTI_STEP = "multi_step"
    INFEASIBLE = "infeasible"


def single_step_range(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    window: AttitudeWindow | None,
    settings: SolverSettings,
    limits: Limits | None = None,
) -> SingleStepRange:
    """The feasibility map of single steps for resolved endpoints; ``window`` None fixes θ0_fin.

    The reachable θ0_fin range is exact (:func:`~solver.theta_range.exact_theta0_range`, closed form).
    With a window, the map is the closed form of
    :func:`~solver.window_scan.window_map`; otherwise, or where that has no answer (singular, degenerate
    or unreachable), one LP (the window blocks of :class:`PolygonMap`) gives the Chebyshev centre of the
    polygon. With θ0_fin fixed, the map is the b4 interval, computed exactly
    (:meth:`SingleStepProblem.exact_b4_interval`), and its midpoint is the centre; the LP is solved only
    when that interval is empty. ``limits``: their q2 range and keep-out disc narrow the map
    (docs/method.md fact 8); when they are what leaves it empty, the status is LIMITS_INFEASIBLE, naming
    them and the best step's miss."""
    problem = SingleStepProblem(system, start, goal, limits=limits)
    structure = problem.structure()
    if not structure.ok:
        return SingleStepRange(False, structure.status, structure.detail)
    if problem.degenerate:
        locked = problem.locked_theta0_final
        reachable = (
            window.lo - BOUND_TOL <= locked <= window.hi + BOUND_TOL
            if window is not None
            else abs(goal.theta0 - locked) <= BOUND_TOL
        )
        if not reachable:
            return SingleStepRange(
                False,
                PlanStatus.SINGULAR_ENDPOINT,
                f"q2 is held at {math.degrees(problem.q2_in):.6g}°, where one step only reaches "
                f"θ0_fin = {math.degrees(locked):.6g}° (with b4 = 0)",
                Interval(locked, locked),
            )
        return SingleStepRange(
            True,
            PlanStatus.OK,
            "",
            Interval(locked, locked),
            Interval(0.0, 0.0) if window is None else None,
            (0.0, locked),
        )
    if problem.singular_start or problem.singular_end:
        which = "start" if problem.singular_start else "goal"
        return SingleStepRange(False, PlanStatus.SINGULAR_ENDPOINT, f"q2 is 0 or π at the {which}")
    if window is None:
        # θ0_fin fixed: the exact b4 interval (its midpoint is its Chebyshev centre) and the exact range
        # answer without the LP, which then only serves a refusal.
        exact = problem.exact_b4_interval(goal.theta0)
        if exact is not None:
            t_range = exact_theta0_range(problem, Interval(goal.theta0, goal.theta0))
            centre = (0.5 * (exact.lo + exact.hi), goal.theta0)
            return SingleStepRange(True, PlanStatus.OK, "", t_range, exact, centre)
    if window is not None:
        # the window's map in closed form (solver.window_scan); the LP answers its odd cases (q1 is no
        # part of either: its rows are the NLP's, solver.q1_slots)
        quick = window_map(problem, window)
        if quick is not None:
            return quick
    pm = polygon_map(settings.grid)
    pm.load(problem, settings.margin, window if window is not None else AttitudeWindow.free())
    status = pm.solve(fixed=False)
    if status is not LPStatus.OPTIMAL:
        if status is LPStatus.EMPTY:
            empty = SingleStepRange(
                False, PlanStatus.NO_SINGLE_STEP_SOLUTION, "the polygon of single steps is empty"
            )
            return _limited(problem, window, settings, empty)
        return SingleStepRange(False, PlanStatus.SOLVER_FAILED, "the feasibility LP failed")
    # The LP's range lies inside by its margin; its ends start the exact ones (solver/theta_range.py).
    clip = None if window is None else Interval(window.lo, window.hi)
    t_range = exact_theta0_range(problem, pm.theta_range(), clip)
    if window is not None:
        return SingleStepRange(True, PlanStatus.OK, "", t_range, None, pm.centre(fixed=False))
    outside = SingleStepRange(
        False,
        PlanStatus.NO_SINGLE_STEP_SOLUTION,
        f"θ0_fin = {math.degrees(goal.theta0):.6g}° lies outside the single-step range "
        f"[{math.degrees(t_range.lo):.6g}°, {math.degrees(t_range.hi):.6g}°]",
        t_range,
    )
    return _limited(problem, window, settings, outside)


def _limited(
    problem: SingleStepProblem,
    window: AttitudeWindow | None,
    settings: SolverSettings,
    refusal: SingleStepRange,
) -> SingleStepRange:
    """``refusal`` as LIMITS_INFEASIBLE when the band of the limits is what leaves no single step: the
    same request without them has one. The miss is that of the unlimited step nearest the band
    (:func:`_least_excess`)."""
    limits = problem.limits
    if limits is None or problem.band.is_full:
        return refusal
    unlimited = SingleStepProblem(problem.system, problem.start, problem.goal)
    theta0 = problem.goal.theta0
    if window is None:  # θ0_fin fixed: the map without the limits is the exact b4 interval
        if unlimited.exact_b4_interval(theta0) is None:
            return refusal
        thetas = Interval(theta0, theta0)
    else:
        plain = single_step_range(problem.system, problem.start, problem.goal, window, settings)
        if not plain.feasible or plain.theta0_final_range is None:
            return refusal
        thetas = plain.theta0_final_range
    b4, theta = _least_excess(problem, unlimited, thetas)
    miss = problem.band_detail(problem.certificate(b4, theta))
    return SingleStepRange(
        False,
        PlanStatus.LIMITS_INFEASIBLE,
        f"no single step keeps {band_names(problem.system, limits)} ({refusal.detail}); "
        f"the best single step without them: {miss}",
        refusal.theta0_final_range,
    )


def _least_excess(
    problem: SingleStepProblem, unlimited: SingleStepProblem, thetas: Interval
) -> tuple[float, float]:
    """(b4, θ0_fin) of the step with |x| < 1 and θ0_fin in ``thetas`` that leaves the band least.

    x is affine in (b4, θ0_fin) (docs/method.md fact 1), so the band excess, a maximum of affine
    functions and 0, is jointly convex, and so is its minimum over b4 as a function of θ0_fin: two
    nested bounded scalar searches (b4 over the exact interval of ``unlimited`` at each θ0_fin) find it."""

    def best_b4(theta: float) -> tuple[float, float]:
        interval = unlimited.exact_b4_interval(theta)
        if interval is None:
            return math.inf, 0.0
        found = minimize_scalar(
            lambda b: problem.certificate(b, theta).band_excess,
            bounds=(interval.lo, interval.hi),
            method="bounded",
            options={"xatol": 1e-12 * max(1.0, abs(interval.lo), abs(interval.hi))},
        )
        return float(found.fun), float(found.x)

    theta = thetas.lo
    if thetas.width > 0.0:
        found = minimize_scalar(
            lambda t: best_b4(t)[0],
            bounds=(thetas.lo, thetas.hi),
            method="bounded",
            options={"xatol": 1e-10 * max(1.0, abs(thetas.lo), abs(thetas.hi))},
        )
        theta = float(found.x)
    return best_b4(theta)[1], theta


@dataclass(frozen=True)
class FeasibilityReport:
    """Answer to "can this request be flown, and how?" (radians).

    ``delta_theta0`` is None when the final attitude is free or a window. ``cycles`` says what
    multi-cycle manoeuvres do (None when they are not allowed).
    """

    start: JointConfig
    goal: JointConfig
    window: AttitudeWindow | None
    delta_theta0: float | None
    bounds: BaseRotationBounds
    within_bounds: bool
    bound_check: BoundCheck | None
    single_step: SingleStepRange
    three_step_feasible: bool
    verdict: Verdict
    reason: str
    cycles: CycleReport | None = None

    @property
    def delta_theta1(self) -> float:
        """Δθ1 [rad]."""
        return self.bounds.delta_theta1

    @property
    def delta_q2(self) -> float:
        """Δq2 [rad]."""
        return self.bounds.delta_q2


def feasibility(
    system: System,
    start: Configuration,
    goal: Configuration,
    goal_attitude: AttitudeWindow | None = None,
    settings: SolverSettings | None = None,
    *,
    allow_cycles: bool = True,
    max_sweep: float = math.pi,
    attitude: Attitude = Attitude.ANGLE,
    limits: Limits | None = None,
) -> FeasibilityReport:
    """Bounds (paper and tight), the single-step θ0_fin range and b4 interval, and a verdict.

    ``limits``: their q2 range and keep-out disc apply to the bounds and the single-step map
    (docs/method.md fact 8; validated first, :func:`~solver.validation.check_ranges`); the reason
    names them when they are what makes the request infeasible. Their q1 range is validated at the
    endpoints only: it is nonlinear, not part of the bounds nor of the map.

    ``goal_attitude`` frees the final attitude within a window (``AttitudeWindow.free()``: entirely);
    None asks for the goal's θ0 exactly (the single-step map: :func:`single_step_range`).
    Unreachable attitudes are answers (verdict ``infeasible``), not errors; invalid input raises
    :class:`~solver.errors.InputError`. Beyond the tight bounds, the verdict
    is ``multi_step`` when ``allow_cycles`` and some count of cycles (sweeps <= ``max_sweep`` [rad])
    reaches the goal; ``attitude`` ORIENTATION reports on the cheapest equivalent θ0 (θ0 + 2πm).
    """
    settings = settings if settings is not None else SolverSettings()
    limits = limits if limits is not None else Limits()
    check_types(system, limits, goal_attitude, settings, allow_cycles, attitude)
    s, g = resolve_endpoints(system, start, goal)
    fixed = goal_attitude is None and attitude is Attitude.ANGLE
    check_ranges(system, limits, s, g, goal_theta0=fixed)
    band = x_band(system, limits)
    rng = CycleRange.for_limits(system, s, limits, check_max_sweep(max_sweep))
    if attitude is Attitude.ORIENTATION and goal_attitude is None:
        g = JointConfig(orientation_target(system, s, g, rng, settings, limits), g.theta1, g.theta2)
    cycles: CycleReport | None = None
    if allow_cycles:
        aim = g
        if goal_attitude is not None:
            aim = JointConfig(
                window_target(goal_attitude.lo, goal_attitude.hi, s, g, system, rng), g.theta1, g.theta2
            )
        cycles = cycle_report(system, s, aim, rng)
    bounds = base_rotation_bounds(system, s, g, band)
    check = bounds.check(g.theta0 - s.theta0) if goal_attitude is None else None
    d_theta0 = g.theta0 - s.theta0 if goal_attitude is None else None
    refusal = bound_refusal(system, limits, s, g, goal_attitude, bounds)
    if refusal is not None:
        status, reason = refusal
        single = SingleStepRange(False, status, reason)
        verdict = Verdict.INFEASIBLE
        if cycles is not None and cycles.feasible:
            verdict = Verdict.MULTI_STEP
            per = math.degrees(cycles.per_cycle)
            reason = f"{reason}; {cycles.cycles} cycle(s) reach it (each turns the base at most {per:.6g}°)"
        elif cycles is not None:
            reason = f"{reason}; cycles cannot help: {cycles.detail}"
        return FeasibilityReport(
            s, g, goal_attitude, d_theta0, bounds, False, check, single, False, verdict, reason, cycles
        )
    single = single_step_range(system, s, g, goal_attitude, settings, limits)
    if single.feasible:
        keeps = "" if band.is_full else f" and keeps {band_names(system, limits)}"
        verdict, reason = Verdict.SINGLE_STEP, f"one smooth step satisfies |x(w)| <= 1{keeps}"
    else:
        verdict, reason = (
            Verdict.THREE_STEP,
            f"no single step: {single.detail}; a three-step manoeuvre reaches it",
        )
    return FeasibilityReport(
        s, g, goal_attitude, d_theta0, bounds, True, check, single, True, verdict, reason, cycles
    )


def _beyond(
    bounds: BaseRotationBounds, start: JointConfig, goal: JointConfig, window: AttitudeWindow | None
) -> str | None:
    """Why the goal's Δθ0 (or every θ0_fin of ``window``) lies beyond the tight ``bounds``, by how
    much; None if within."""
    if window is None:
        check = bounds.check(goal.theta0 - start.theta0)
        return None if check.within else check.describe()
    lo, hi = start.theta0 + bounds.tight.lo, start.theta0 + bounds.tight.hi
    if window.lo <= hi + BOUND_TOL and window.hi >= lo - BOUND_TOL:
        return None
    d = math.degrees
    return (
        f"the θ0_fin window [{d(window.lo):.6g}°, {d(window.hi):.6g}°] lies "
        f"{d(window.lo - hi) if window.lo > hi else d(lo - window.hi):.6g}° beyond the reachable "
        f"attitudes [{d(lo):.6g}°, {d(hi):.6g}°] (tight bounds)"
    )


def bound_refusal(
    system: System,
    limits: Limits,
    start: JointConfig,
    goal: JointConfig,
    window: AttitudeWindow | None,
    bounds: BaseRotationBounds,
) -> tuple[PlanStatus, str] | None:
    """The prefilter: None if the request lies within the tight ``bounds`` (those of the limits' band,
    docs/method.md fact 8), else OUTSIDE_BOUNDS with the miss, or LIMITS_INFEASIBLE naming the q2
    range / keep-out disc when the bounds without them contain it."""
    reason = _beyond(bounds, start, goal, window)
    if reason is None:
        return None
    if not x_band(system, limits).is_full:
        plain = base_rotation_bounds(system, start, goal)
        if _beyond(plain, start, goal, window) is None:
            names = band_names(system, limits)
            return PlanStatus.LIMITS_INFEASIBLE, f"{names} {narrowing(plain, bounds)}: {reason}"
    return PlanStatus.OUTSIDE_BOUNDS, reason


def orientation_target(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    rng: CycleRange,
    settings: SolverSettings,
    limits: Limits | None = None,
) -> float:
    """The θ0_fin [rad] equivalent to the goal's (θ0 + 2πm) that is cheapest to reach: the first, nearest
    the middle of the tight bounds, that one smooth step reaches (within ``limits``' band); else the
    nearest within the bounds (three steps); else the one that needs the fewest cycles."""
    inside, fewest = orientation_targets(system, start, goal, rng)
    for theta in inside:
        if single_step_range(
            system, start, JointConfig(theta, goal.theta1, goal.theta2), None, settings, limits
        ).feasible:
            return theta
    return inside[0] if inside else fewest
