"""Multi-cycle manoeuvres: any base attitude, by rectangle cycles in (θ1, q2) and a final approach.

A cycle sweeps θ1 by +Δ with q2 held where cos q2 is smallest, moves the elbow alone to where it is
largest, sweeps back by −Δ and so turns the base by g·Δ (:mod:`solver.cycle_bounds`; docs/method.md fact 7;
run the other way round for the other sign). After the cycles, θ1 is back at its start; a three-step
final approach (elbow to q2*, θ1 to the goal with q2 ≡ q2*, elbow to the goal) reaches the goal exactly,
cos q2* solved in closed form. Every step is a rest-to-rest quintic in time (the segments of
:mod:`solver.segments`), so every step check applies, and nothing here runs a numerical solver.

The count is the least (:func:`~solver.cycle_bounds.least_cycles`). Peaks of a locked-elbow sweep grow
like Δ and its shortest time like √Δ, so for every objective the cheapest way to share the rotation
among the cycles is full sweeps (``max_sweep``) and one remainder; the remainder, which also sets how
much the final approach turns the base, is chosen by a bounded scalar search on the objective. Step
durations follow the objective as for the three-step manoeuvre: for ``min_time`` each step takes its own
shortest time under the limits; for the torque objectives the steps share the given duration
(:meth:`solver.objectives.Criterion.split`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from solver.bounds import BaseRotationBounds
from solver.certificate import Certificate
from solver.cycle_bounds import CycleRange, cycle_capacity, least_cycles, orientation_targets
from solver.cycle_search import SearchSpec, best_choice, split_breaks, step_stats
from solver.kinematics import JointConfig
from solver.model import System
from solver.objectives import criterion
from solver.problem import Limits, Objective
from solver.result import Method, Plan, PlanResult, PlanStatus
from solver.segments import ElbowSegment, LockedElbowSegment, Segment, Trajectory
from solver.single_step import exact_cos_range
from solver.three_step import StepStats, three_unit_steps
from solver.three_step_split import STEP_TOL

__all__ = [
    "CycleDesign",
    "design_cycles",
    "plan_multi_step",
    "plan_orientation",
    "refine_intervals",
    "refined_multi_step",
]

#: How close [rad] the final attitude must come to the target for the plan to be returned.
REACH_TOL = 1e-9
#: The most cycles one plan may hold (a request needing more is refused, not planned slowly).
MAX_CYCLES = 100
#: cos q2* this close [dimensionless] to an end of its range is taken as that end.
SNAP_TOL = 1e-12


@dataclass(frozen=True)
class CycleDesign:
    """A multi-cycle manoeuvre at unit step durations: its ``steps``, the base rotation of each cycle
    (``rotations`` [rad], the closed loop's ∮ f1 dθ1) and the sweep of each (``sweeps`` [rad])."""

    steps: tuple[Segment, ...]
    rotations: tuple[float, ...]
    sweeps: tuple[float, ...]

    @property
    def theta0_end(self) -> float:
        """θ0 at the end of the last step [rad]."""
        return self.steps[-1].theta0_end


def design_cycles(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    sweeps: Sequence[float],
    rng: CycleRange,
    plus_first: bool = True,
) -> CycleDesign | None:
    """Cycles of the given sweeps [rad] (each > 0; the sign of the wanted rotation decides their
    direction), each sweeping θ1 forward first (``plus_first``) or back first, followed by the three-step
    final approach to ``goal`` (whose θ0 is the target). None when the final approach cannot absorb what
    the cycles leave (cos q2* outside the range)."""
    k = system.coefficients
    cap = cycle_capacity(system, rng)
    d1 = goal.theta1 - start.theta1
    d02 = k.delta_theta02(start.q2, goal.q2)
    excess = cap.excess(goal.theta0 - start.theta0, d02, d1)
    sign = 1.0 if excess >= 0.0 else -1.0
    # The elbow angle held while θ1 sweeps forward (+) and back (−): the + sweep at the smallest cos q2
    # turns the base positively.
    q_plus, q_minus = (rng.q2_cos_min, rng.q2_cos_max) if sign > 0 else (rng.q2_cos_max, rng.q2_cos_min)
    order = ((q_plus, 1.0), (q_minus, -1.0)) if plus_first else ((q_minus, -1.0), (q_plus, 1.0))
    steps: list[Segment] = []
    theta0, theta1, q2 = start.theta0, start.theta1, start.q2
    rotations = []

    def elbow(q_to: float) -> None:
        nonlocal theta0, q2
        if abs(q_to - q2) > STEP_TOL:
            steps.append(ElbowSegment(k, theta0, theta1, q2, q_to, 1.0))
            theta0, q2 = steps[-1].theta0_end, q_to

    for delta in sweeps:
        if delta <= 0.0:
            continue
        loop = 0.0
        for i, (q_held, direction) in enumerate(order):
            elbow(q_held)
            sweep = LockedElbowSegment(k, theta0, theta1, direction * delta, q_held, 1.0)
            loop += sweep.theta0_end - theta0
            steps.append(sweep)
            theta0 = sweep.theta0_end
            # back where the cycle began exactly (no drift of θ1 over many cycles)
            theta1 = theta1 + direction * delta if i == 0 else start.theta1
        rotations.append(loop)
    final = _final_approach(system, JointConfig(theta0, start.theta1, start.theta1 + q2), q2, goal, rng)
    if final is None:
        return None
    steps.extend(final)
    if not steps:  # start and goal coincide: hold still
        steps.append(ElbowSegment(k, theta0, start.theta1, q2, q2, 1.0))
    return CycleDesign(tuple(steps), tuple(rotations), tuple(d for d in sweeps if d > 0.0))


def _final_approach(
    system: System, mid: JointConfig, q2_mid: float, goal: JointConfig, rng: CycleRange
) -> list[Segment] | None:
    """Elbow q2_mid → q2*, θ1 to the goal's with q2 ≡ q2*, elbow q2* → the goal's q2 (θ0 to the goal's).

    ``q2_mid`` is passed apart from ``mid`` because θ2 − θ1 loses its branch at ±π in floating point."""
    k = system.coefficients
    d1 = goal.theta1 - mid.theta1
    q2_goal = goal.q2
    rest = goal.theta0 - mid.theta0 - k.delta_theta02(q2_mid, q2_goal)
    c_min, c_max = rng.cos_range
    if abs(d1) <= STEP_TOL:
        if abs(rest) > REACH_TOL:
            return None
        q_star = q2_mid
    else:
        c = (-k.alpha0 * rest / d1 - k.alpha1 - k.alpha2) / (2.0 * k.alpha3)
        # rounding in ``rest`` is amplified by 1/d1: allow what half the reach tolerance of θ0 gives
        reach = 0.5 * REACH_TOL * max(1.0, abs(goal.theta0)) * k.alpha0 / (2.0 * k.alpha3 * abs(d1))
        slack = max(1e-9 * max(1.0, abs(c)), reach)
        if not c_min - slack <= c <= c_max + slack:
            return None
        # acos is ill-conditioned at ±1 (a rounding error of 1e-16 in c moves q2 by 1e-8): at an extreme,
        # hold the extreme's q2 itself, so that no needless sliver of an elbow step appears.
        if c <= c_min + SNAP_TOL:
            cands = [rng.q2_cos_min]
        elif c >= c_max - SNAP_TOL:
            cands = [rng.q2_cos_max]
        else:
            mag = math.acos(c)
            cands = [q for q in {mag, -mag} if rng.q2_lo - 1e-12 <= q <= rng.q2_hi + 1e-12]
        q_star = min(cands, key=lambda q: abs(q - q2_mid) + abs(q2_goal - q))
    return three_unit_steps(k, mid.theta0, (mid.theta1, goal.theta1), q2_mid, q_star, q2_goal)


def plan_multi_step(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    *,
    rng: CycleRange,
    objective: Objective,
    limits: Limits,
    duration: float,
    samples: int,
) -> PlanResult:
    """The multi-cycle manoeuvre from ``start`` to ``goal`` (joint form; the goal's θ0 is the target)
    with the least number of cycles, the remainder sweep and the step durations chosen by ``objective``.
    """
    k = system.coefficients
    cap = cycle_capacity(system, rng)
    d1 = goal.theta1 - start.theta1
    excess = cap.excess(goal.theta0 - start.theta0, k.delta_theta02(start.q2, goal.q2), d1)
    n = least_cycles(cap, excess, d1)
    if n is None:
        d = math.degrees
        return PlanResult(
            PlanStatus.OUTSIDE_BOUNDS,
            f"{PlanStatus.OUTSIDE_BOUNDS.message}; cycles cannot help: the final approach turns θ1 by "
            f"{d(d1):.6g}°, more than max_sweep = {d(rng.max_sweep):.6g}°"
            if abs(d1) > rng.max_sweep
            else f"{PlanStatus.OUTSIDE_BOUNDS.message}; the elbow range allows no cycle",
            bounds,
        )
    if n > MAX_CYCLES:
        return PlanResult(
            PlanStatus.OUTSIDE_BOUNDS,
            f"{PlanStatus.OUTSIDE_BOUNDS.message}; cycles would reach it, but {n} of them (each turning the "
            f"base by at most {math.degrees(cap.per_cycle):.6g}°) are more than the {MAX_CYCLES} one plan "
            "may hold",
            bounds,
        )
    cache: dict[tuple[object, ...], StepStats] = {}

    def build(sweeps: Sequence[float], plus_first: bool) -> Sequence[Segment] | None:
        design = design_cycles(system, start, goal, sweeps, rng, plus_first)
        return None if design is None else design.steps

    spec = SearchSpec(cap, excess, d1, objective, limits, duration, MAX_CYCLES)
    choice = best_choice(build, spec, n, cache)
    if split_breaks(build, choice, spec, cache):  # again, splits that break the limits priced out
        choice = best_choice(build, dataclasses.replace(spec, penalise=True), n, cache)
    design = design_cycles(system, start, goal, choice.sweeps, rng, choice.plus_first)
    if design is None or abs(design.theta0_end - goal.theta0) > REACH_TOL * max(1.0, abs(goal.theta0)):
        return PlanResult(PlanStatus.SOLVER_FAILED, "the multi-cycle manoeuvre misses the goal", bounds)
    durations = criterion(objective).split([step_stats(s, cache) for s in design.steps], duration, limits)
    return build_multi_step(design, start, goal, durations, samples, bounds)


def build_multi_step(
    design: CycleDesign,
    start: JointConfig,
    goal: JointConfig,
    durations: Sequence[float],
    samples: int,
    bounds: BaseRotationBounds,
) -> PlanResult:
    """The plan result of ``design`` with the given step durations [s]."""
    trajectory = Trajectory(
        tuple(
            dataclasses.replace(seg, duration=d)  # type: ignore[type-var]
            for seg, d in zip(design.steps, durations, strict=True)
        )
    )
    peak_torque, peak_rate = trajectory.peaks()
    lo, hi = 1.0, -1.0
    for seg in design.steps:
        c_min, c_max = exact_cos_range(seg.q2_start, seg.q2_end)
        lo, hi = min(lo, c_min), max(hi, c_max)
    # No step inverts the transform (every one holds θ1 or q2), so the restriction is always satisfied.
    cert = Certificate(lo, hi, start.theta1, start.theta1, True, True, 1.0 - max(abs(lo), abs(hi)))
    plan = Plan(
        method=Method.MULTI_STEP,
        start=start,
        goal=JointConfig(design.theta0_end, goal.theta1, goal.theta2),
        trajectory=trajectory,
        samples=trajectory.sample(samples),
        certificate=cert,
        peak_torque=peak_torque,
        peak_joint_rate=peak_rate,
        cycle_rotations=design.rotations,
    )
    return PlanResult(PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert)


def plan_orientation(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    rng: CycleRange,
    method: Method,
    solve_for: Callable[[float, Method], PlanResult],
) -> PlanResult:
    """Plan to the cheapest attitude equivalent to the goal's θ0 (θ0 + 2πm): one smooth step where one
    reaches an equivalent within the tight bounds (nearest their middle first), else the three-step
    manoeuvre there, else the fewest cycles. ``solve_for(θ0_fin, method)`` plans one target."""
    inside, fewest = orientation_targets(system, start, goal, rng)
    if method in (Method.AUTO, Method.SINGLE_STEP):
        first: PlanResult | None = None
        for theta in inside:
            result = solve_for(theta, Method.SINGLE_STEP)
            if result.success:
                return result
            first = first or result
        if method is Method.SINGLE_STEP:
            return first if first is not None else solve_for(fewest, method)
    target = inside[0] if inside and method is not Method.MULTI_STEP else fewest
    return solve_for(target, method)


def refine_intervals(steps: int) -> int:
    """Collocation intervals for refining a manoeuvre of ``steps`` steps: the single step's 20, and 7 per
    step for longer manoeuvres (at most 80)."""
    return max(20, min(80, 7 * steps))


def refined_multi_step(refined: PlanResult, warm: Plan) -> PlanResult:
    """The refinement of the multi-step plan ``warm``: it keeps the warm start's cycles (the count and
    rotations of the stop-and-go manoeuvre it smooths) and its message says what the one continuous motion
    saves in ∫τ² and peak torque."""
    if not refined.success or refined.plan is None:
        return refined
    before, after = warm.effort, refined.plan.effort
    peak_before, peak_after = max(warm.peak_torque), max(refined.plan.peak_torque)
    message = (
        f"{refined.message}; refined from the stop-and-go manoeuvre: ∫τ² {before:.6g} → {after:.6g} N² m² s "
        f"({100.0 * (1.0 - after / before):.3g}% less), peak |τ| {peak_before:.6g} → {peak_after:.6g} N m"
    )
    plan = dataclasses.replace(refined.plan, cycle_rotations=warm.cycle_rotations)
    return dataclasses.replace(refined, message=message, plan=plan)
