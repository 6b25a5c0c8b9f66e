"""The feasibility map of single steps, and the feasibility report of a request.

For each w, x(w) is affine in (b4, θ0_fin) (docs/method.md fact 1), so on a w grid the single steps that
keep |x| <= 1 − margin form a polygon. Linear programs over it (cvxpy, Clarabel) give the reachable
θ0_fin range, the feasible b4 interval for a fixed θ0_fin and a robust interior point (the Chebyshev
centre). Each LP is built once per grid size with cvxpy Parameters (DPP) and re-solved per request.
"""

from __future__ import annotations

import math
import threading
from dataclasses import dataclass
from enum import Enum

import cvxpy as cp
import numpy as np
import numpy.typing as npt

from solver.bounds import BOUND_TOL, BaseRotationBounds, BoundCheck, Interval, base_rotation_bounds
from solver.cycle_bounds import (
    Attitude,
    CycleRange,
    CycleReport,
    check_max_sweep,
    cycle_report,
    orientation_targets,
    window_target,
)
from solver.kinematics import Configuration, JointConfig, resolve_endpoints
from solver.model import System
from solver.problem import AttitudeWindow, SolverSettings
from solver.result import PlanStatus
from solver.single_step import SingleStepProblem
from solver.theta_range import exact_theta0_range

__all__ = [
    "FeasibilityReport",
    "LPStatus",
    "PolygonMap",
    "SingleStepRange",
    "Verdict",
    "feasibility",
    "single_step_range",
]

FloatArray = npt.NDArray[np.float64]

#: Finite stand-in [rad] for an unbounded θ0_fin window inside the LPs (Parameters must be finite).
_THETA_BIG = 1e4


class LPStatus(Enum):
    """Outcome of one feasibility LP."""

    OPTIMAL = "optimal"
    EMPTY = "empty"
    SOLVER_ERROR = "solver_error"


class Verdict(Enum):
    """How a request can be flown."""

    SINGLE_STEP = "single_step"
    THREE_STEP = "three_step"
    MULTI_STEP = "multi_step"
    INFEASIBLE = "infeasible"


class PolygonMap:
    """LPs over the polygon {(b4, θ0_fin): |A_j b4 + B_j θ + C_j| <= 1 − m, lo <= θ <= hi}.

    Variables are scaled (β = b4·sA, ϑ = θ·sB) so that the constraint rows are of order one. The
    questions asked of the polygon are independent blocks of one LP (a separable objective), so that a
    request costs one solve: ``window_lp`` gives min θ, max θ and the Chebyshev centre; ``fixed_lp``
    adds, for the goal's θ0_fin, min b4, max b4 and the centre of that interval (on the grid: the
    reports use the exact interval of :meth:`SingleStepProblem.exact_b4_interval`, and the tests check
    the two against each other). Not thread-safe by itself: :func:`polygon_map` hands each thread its
    own instance.
    """

    def __init__(self, grid: int) -> None:
        self.grid = grid
        # Two Parameters (fewer value assignments per request): the rows, and the θ window.
        # rows: A, B (scaled), 1 − m − C, −1 + m − C, the same minus B θ_fix, ‖(A, B)‖, |A|.
        self.rows = cp.Parameter((8, grid))
        self.window = cp.Parameter(2)
        a, b, upper, lower = self.rows[0], self.rows[1], self.rows[2], self.rows[3]
        upper_fixed, lower_fixed, norm, abs_a = self.rows[4], self.rows[5], self.rows[6], self.rows[7]
        t_lo, t_hi = self.window[0], self.window[1]
        self.beta = cp.Variable(6)
        self.theta = cp.Variable(3)
        self.radius = cp.Variable(2)
        beta, theta, radius = self.beta, self.theta, self.radius
        window_cons: list[cp.Constraint] = [radius >= 0.0]
        for i in range(3):  # blocks 0, 1: min / max θ; block 2: Chebyshev centre of the polygon
            x = cp.multiply(a, beta[i]) + cp.multiply(b, theta[i])
            pad = cp.multiply(norm, radius[0]) if i == 2 else 0.0
            r = radius[0] if i == 2 else 0.0
            window_cons += [x + pad <= upper, x - pad >= lower, theta[i] + r <= t_hi, theta[i] - r >= t_lo]
        fixed_cons: list[cp.Constraint] = []
        for i in range(3, 6):  # blocks 3, 4: min / max b4 at θ_fix; block 5: centre of that interval
            x = cp.multiply(a, beta[i])
            pad = cp.multiply(abs_a, radius[1]) if i == 5 else 0.0
            fixed_cons += [x + pad <= upper_fixed, x - pad >= lower_fixed]
        self.window_lp = cp.Problem(cp.Minimize(theta[0] - theta[1] - radius[0]), window_cons)
        self.fixed_lp = cp.Problem(
            cp.Minimize(theta[0] - theta[1] - radius[0] + beta[3] - beta[4] - radius[1]),
            window_cons + fixed_cons,
        )
        self.scale_a = 1.0
        self.scale_b = 1.0
        self.theta_fix = 0.0
        self.solver = "CLARABEL"

    def load(self, problem: SingleStepProblem, margin: float, window: AttitudeWindow) -> None:
        """Set the Parameters for ``problem``: θ0_fin within ``window``; θ_fix is the goal's θ0."""
        n = self.grid
        omega = problem.h * np.arange(1, n + 1) / (n + 1)
        a, b, c = problem.x_affine(omega)
        ends = max(abs(math.cos(problem.q2_in)), abs(math.cos(problem.q2_fin)))
        m = min(margin, 0.5 * (1.0 - ends))
        self.scale_a = float(np.max(np.abs(a))) or 1.0
        self.scale_b = float(np.max(np.abs(b))) or 1.0
        an, bn = a / self.scale_a, b / self.scale_b
        self.theta_fix = problem.goal.theta0
        fix = b * self.theta_fix
        self.rows.value = np.vstack(
            (
                an,
                bn,
                1.0 - m - c,
                -1.0 + m - c,
                1.0 - m - c - fix,
                -1.0 + m - c - fix,
                np.hypot(an, bn),
                np.abs(an),
            )
        )
        lo, hi = max(window.lo, -_THETA_BIG), min(window.hi, _THETA_BIG)
        self.window.value = np.array([lo * self.scale_b, hi * self.scale_b])

    def solve(self, fixed: bool) -> LPStatus:
        """Solve the window or the fixed LP; an empty polygon or a solver failure is a status."""
        problem = self.fixed_lp if fixed else self.window_lp
        try:
            value = problem.solve(solver=self.solver)
        except cp.error.SolverError:
            return LPStatus.SOLVER_ERROR
        if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return LPStatus.EMPTY
        if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or value is None:
            return LPStatus.SOLVER_ERROR
        return LPStatus.OPTIMAL

    def theta_range(self) -> Interval:
        """min and max θ0_fin over the polygon [rad] (after a successful solve)."""
        t = np.asarray(self.theta.value, dtype=float) / self.scale_b
        return Interval(float(t[0]), float(t[1]))

    def b4_range(self) -> Interval:
        """min and max b4 at θ_fix (after a successful fixed solve)."""
        b = np.asarray(self.beta.value, dtype=float) / self.scale_a
        return Interval(float(b[3]), float(b[4]))

    def centre(self, fixed: bool) -> tuple[float, float]:
        """(b4, θ0_fin) of the Chebyshev centre (scaled variables); at θ_fix when ``fixed``."""
        b = np.asarray(self.beta.value, dtype=float) / self.scale_a
        if fixed:
            return float(b[5]), self.theta_fix
        return float(b[2]), float(np.asarray(self.theta.value)[2]) / self.scale_b


_local = threading.local()


def polygon_map(grid: int) -> PolygonMap:
    """This thread's :class:`PolygonMap` for ``grid`` points (built once per thread and grid size)."""
    cache: dict[int, PolygonMap] | None = getattr(_local, "maps", None)
    if cache is None:
        cache = {}
        _local.maps = cache
    if grid not in cache:
        cache[grid] = PolygonMap(grid)
    return cache[grid]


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


def single_step_range(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    window: AttitudeWindow | None,
    settings: SolverSettings,
) -> SingleStepRange:
    """The feasibility map of single steps for resolved endpoints; ``window`` None fixes θ0_fin.

    The reachable θ0_fin range is exact (:func:`~solver.theta_range.exact_theta0_range`, closed form).
    With a window, one LP (the window blocks of :class:`PolygonMap`) gives the Chebyshev centre of the
    polygon. With θ0_fin fixed, the map is the b4 interval, computed exactly
    (:meth:`SingleStepProblem.exact_b4_interval`), and its midpoint is the centre; the LP is solved only
    when that interval is empty."""
    problem = SingleStepProblem(system, start, goal)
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
    pm = polygon_map(settings.grid)
    pm.load(problem, settings.margin, window if window is not None else AttitudeWindow.free())
    status = pm.solve(fixed=False)
    if status is not LPStatus.OPTIMAL:
        if status is LPStatus.EMPTY:
            return SingleStepRange(
                False, PlanStatus.NO_SINGLE_STEP_SOLUTION, "the polygon of single steps is empty"
            )
        return SingleStepRange(False, PlanStatus.SOLVER_FAILED, "the feasibility LP failed")
    # The LP's range lies inside by its margin; its ends start the exact ones (solver/theta_range.py).
    clip = None if window is None else Interval(window.lo, window.hi)
    t_range = exact_theta0_range(problem, pm.theta_range(), clip)
    if window is not None:
        return SingleStepRange(True, PlanStatus.OK, "", t_range, None, pm.centre(fixed=False))
    return SingleStepRange(
        False,
        PlanStatus.NO_SINGLE_STEP_SOLUTION,
        f"θ0_fin = {math.degrees(goal.theta0):.6g}° lies outside the single-step range "
        f"[{math.degrees(t_range.lo):.6g}°, {math.degrees(t_range.hi):.6g}°]",
        t_range,
    )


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
) -> FeasibilityReport:
    """Bounds (paper and tight), the single-step θ0_fin range and b4 interval, and a verdict.

    ``goal_attitude`` frees the final attitude within a window (``AttitudeWindow.free()``: entirely);
    None asks for the goal's θ0 exactly. Unreachable attitudes are answers (verdict ``infeasible``), not
    errors; invalid input raises :class:`~solver.errors.InputError`. Beyond the tight bounds, the verdict
    is ``multi_step`` when ``allow_cycles`` and some count of cycles (sweeps <= ``max_sweep`` [rad])
    reaches the goal; ``attitude`` ORIENTATION reports on the cheapest equivalent θ0 (θ0 + 2πm).
    """
    settings = settings or SolverSettings()
    s, g = resolve_endpoints(system, start, goal)
    rng = CycleRange.for_start(s, check_max_sweep(max_sweep))
    if attitude is Attitude.ORIENTATION and goal_attitude is None:
        g = JointConfig(orientation_target(system, s, g, rng, settings), g.theta1, g.theta2)
    cycles: CycleReport | None = None
    if allow_cycles:
        aim = g
        if goal_attitude is not None:
            aim = JointConfig(
                window_target(goal_attitude.lo, goal_attitude.hi, s, g, system), g.theta1, g.theta2
            )
        cycles = cycle_report(system, s, aim, rng)
    bounds = base_rotation_bounds(system, s, g)
    if goal_attitude is None:
        check: BoundCheck | None = bounds.check(g.theta0 - s.theta0)
        assert check is not None
        within = check.within
        d_theta0: float | None = g.theta0 - s.theta0
    else:
        check = None
        d_theta0 = None
        tight_abs = Interval(s.theta0 + bounds.tight.lo, s.theta0 + bounds.tight.hi)
        within = goal_attitude.lo <= tight_abs.hi + BOUND_TOL and goal_attitude.hi >= tight_abs.lo - BOUND_TOL
    if not within:
        reason = (
            check.describe()
            if check is not None
            else "the θ0_fin window does not meet the reachable attitudes "
            f"[{math.degrees(s.theta0 + bounds.tight.lo):.6g}°, "
            f"{math.degrees(s.theta0 + bounds.tight.hi):.6g}°]"
        )
        single = SingleStepRange(False, PlanStatus.OUTSIDE_BOUNDS, reason)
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
    single = single_step_range(system, s, g, goal_attitude, settings)
    if single.feasible:
        verdict, reason = Verdict.SINGLE_STEP, "one smooth step satisfies |x(w)| <= 1"
    else:
        verdict, reason = (
            Verdict.THREE_STEP,
            f"no single step: {single.detail}; a three-step manoeuvre reaches it",
        )
    return FeasibilityReport(
        s, g, goal_attitude, d_theta0, bounds, True, check, single, True, verdict, reason, cycles
    )


def orientation_target(
    system: System, start: JointConfig, goal: JointConfig, rng: CycleRange, settings: SolverSettings
) -> float:
    """The θ0_fin [rad] equivalent to the goal's (θ0 + 2πm) that is cheapest to reach: the first, nearest
    the middle of the tight bounds, that one smooth step reaches; else the nearest within the bounds
    (three steps); else the one that needs the fewest cycles."""
    inside, fewest = orientation_targets(system, start, goal, rng)
    for theta in inside:
        if single_step_range(
            system, start, JointConfig(theta, goal.theta1, goal.theta2), None, settings
        ).feasible:
            return theta
    return inside[0] if inside else fewest
