"""The three-step manoeuvre (paper section 3, generalised by docs/method.md fact 4).

(i) q2: q2_in → q2* with θ1 held, (ii) θ1: θ1_in → θ1_fin with q2 ≡ q2*, (iii) q2: q2* → q2_fin with
θ1 held. The base turns by Δθ02 (fact 3, path independent) plus f1(cos q2*)·Δθ1, so choosing
cos q2* = c* reaches every Δθ0 in the tight bounds exactly. Each step is a rest-to-rest quintic.

With joint limits (docs/method.md fact 8) c* lies in the x band of the q2 range and the keep-out disc, so
the reachable Δθ0 are the limit-aware tight bounds. The elbow steps move q2 monotonically between values
in the range (on its branch), or, with a keep-out disc alone, through q2 = 0 (x = 1, the arm stretched)
when the elbow changes sign, never through π: x stays in the band. A shoulder range q1 is kept where the
path has freedom (the sign of q2*, the split of θ1's rotation between two held elbow angles,
:mod:`solver.three_step_split`, the attitude within a window); the planner checks it densely.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson
from scipy.optimize import minimize_scalar

from solver.bounds import BOUND_TOL, BaseRotationBounds, Interval, base_rotation_bounds
from solver.certificate import Certificate
from solver.joint_limits import LIMIT_TOL, XBand, x_band
from solver.kinematics import JointConfig
from solver.model import Coefficients, System
from solver.objectives import criterion, penalised, split_durations
from solver.problem import AttitudeWindow, Limits, Objective
from solver.result import Method, Plan, PlanResult, PlanStatus
from solver.segments import (
    PEAK_GRID,
    ElbowSegment,
    LockedElbowSegment,
    Segment,
    Trajectory,
    peak_of,
    q1_extent,
)
from solver.single_step import ROTATION_TOL, exact_cos_range
from solver.three_step_split import STEP_TOL, split_candidates, split_steps

__all__ = [
    "ThreeStepManoeuvre",
    "best_three_step",
    "plan_three_step_optimised",
    "q1_excess",
    "q2_star_candidates",
    "split_durations",
]


def cos_q2_star(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    band: XBand | None = None,
) -> float:
    """c* = cos q2* such that Δθ02 + f1(c*) Δθ1 = Δθ0, clipped to the x ``band`` (default [−1, 1]): the
    caller keeps Δθ0 within the tight bounds over that band, so the clip only removes rounding."""
    band = band if band is not None else XBand()
    k = system.coefficients
    d_theta0 = goal.theta0 - start.theta0
    c = (-k.alpha0 * (d_theta0 - bounds.delta_theta02) / bounds.delta_theta1 - k.alpha1 - k.alpha2) / (
        2.0 * k.alpha3
    )
    return min(band.hi, max(band.lo, c))


def q2_star_candidates(
    start: JointConfig,
    goal: JointConfig,
    c_star: float,
    q2_range: tuple[float, float] | None = None,
) -> list[float]:
    """The q2* with cos q2* = c*: both signs (one if q2* is 0), the shorter total elbow travel first.
    With a ``q2_range`` [rad] (on one branch) only the q2* on that branch, clamped into the range."""
    q2_in, q2_fin = start.q2, goal.q2
    mag = math.acos(c_star)
    if q2_range is not None:
        lo, hi = q2_range
        return [min(hi, max(lo, mag if lo >= 0.0 else -mag))]
    cands = [mag] if mag == 0.0 else [mag, -mag]
    return sorted(cands, key=lambda q: (abs(q - q2_in) + abs(q2_fin - q), -q * (q2_in + q2_fin)))


def q1_excess(steps: Sequence[Segment], q1_range: tuple[float, float] | None) -> float:
    """How far [rad] the shoulder angle q1 of ``steps`` leaves ``q1_range`` (0: inside, or no range),
    from the exact extent of each step (:func:`solver.segments.q1_extent`)."""
    if q1_range is None:
        return 0.0
    worst = 0.0
    for seg in steps:
        lo, hi = q1_extent(seg)
        worst = max(worst, q1_range[0] - lo, hi - q1_range[1])
    return worst


def three_unit_steps(
    k: Coefficients,
    theta0: float,
    theta1: tuple[float, float],
    q2_start: float,
    q2_star: float,
    q2_end: float,
) -> list[Segment]:
    """Elbow q2_start → q2*, θ1 from ``theta1[0]`` to ``theta1[1]`` with q2 ≡ q2*, elbow q2* → q2_end,
    each at unit duration from base attitude ``theta0``; steps that would not move are left out."""
    steps: list[Segment] = []
    if abs(q2_star - q2_start) > STEP_TOL:
        steps.append(ElbowSegment(k, theta0, theta1[0], q2_start, q2_star, 1.0))
        theta0 = steps[-1].theta0_end
    if abs(theta1[1] - theta1[0]) > STEP_TOL:
        steps.append(LockedElbowSegment(k, theta0, theta1[0], theta1[1] - theta1[0], q2_star, 1.0))
        theta0 = steps[-1].theta0_end
    if abs(q2_end - q2_star) > STEP_TOL:
        steps.append(ElbowSegment(k, theta0, theta1[1], q2_star, q2_end, 1.0))
    return steps


@dataclass(frozen=True)
class StepStats:
    """A step's peaks at unit duration: |τ1|, |τ2| [N m], |q̇1|, |q̇2| [rad/s], and ∫(τ1² + τ2²) dt."""

    tau: tuple[float, float]
    rate: tuple[float, float]
    energy: float


class ThreeStepManoeuvre:
    """The three steps for one q2*, with unit durations; :meth:`trajectory` scales them to a total.
    ``steps`` (unit durations) replaces them, e.g. by the split variant of :func:`split_steps`."""

    def __init__(
        self,
        system: System,
        start: JointConfig,
        goal: JointConfig,
        q2_star: float,
        steps: Sequence[Segment] | None = None,
    ) -> None:
        self.system = system
        self.start = start
        self.goal = goal
        self.q2_star = q2_star
        k = system.coefficients
        q2_in = start.q2
        if steps is None:
            steps = three_unit_steps(k, start.theta0, (start.theta1, goal.theta1), q2_in, q2_star, goal.q2)
        steps = list(steps)
        if not steps:  # start and goal coincide: hold still
            steps.append(ElbowSegment(k, start.theta0, start.theta1, q2_in, q2_in, 1.0))
        self.unit_steps = tuple(steps)
        self.stats = tuple(_unit_stats(seg) for seg in self.unit_steps)

    def durations(self, objective: Objective, total: float, limits: Limits) -> list[float]:
        """Step durations for ``objective`` (:meth:`solver.objectives.Criterion.split`): for torque
        objectives they sum to ``total``; for ``min_time`` each step takes its own shortest time."""
        return criterion(objective).split(self.stats, total, limits)

    def cost(self, objective: Objective, durations: Sequence[float], limits: Limits) -> float:
        """The objective's value for the given step durations."""
        return criterion(objective).step_cost(self.stats, durations, limits)

    def trajectory(self, durations: Sequence[float]) -> Trajectory:
        """The steps with the given durations [s]."""
        return Trajectory(
            tuple(_with_duration(seg, d) for seg, d in zip(self.unit_steps, durations, strict=True))
        )

    def certificate(self) -> Certificate:
        """Exact range of cos q2 over the three steps (no transform is inverted, so always satisfied)."""
        lo, hi = 1.0, -1.0
        for seg in self.unit_steps:
            c_min, c_max = exact_cos_range(seg.q2_start, seg.q2_end)
            lo, hi = min(lo, c_min), max(hi, c_max)
        w_lo = w_hi = self.start.theta1
        return Certificate(lo, hi, w_lo, w_hi, True, True, 1.0 - max(abs(lo), abs(hi)))


def _unit_stats(seg: Segment) -> StepStats:
    m = seg.evaluate(np.linspace(0.0, 1.0, PEAK_GRID))
    energy = float(simpson(m.tau1**2 + m.tau2**2, x=m.t))
    return StepStats((peak_of(m.tau1), peak_of(m.tau2)), (peak_of(m.d_q1), peak_of(m.d_q2)), energy)


def _with_duration(seg: Segment, duration: float) -> Segment:
    return dataclasses.replace(seg, duration=duration)  # type: ignore[type-var]


def best_three_step(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    duration: float,
    objective: Objective = Objective.MIN_PEAK_TORQUE,
    limits: Limits | None = None,
) -> tuple[ThreeStepManoeuvre, list[float], float]:
    """The q2* sign and time split of least cost for the goal's θ0: (manoeuvre, durations, cost).

    With ``limits``, cos q2* lies in their x band and q2* on the q2 range's branch; among the q2* signs,
    one that keeps the q1 range comes first (then one whose split keeps the torque and rate limits, then
    the cost), else the one that misses it least."""
    limits = limits or Limits()
    c_star = 1.0
    if abs(bounds.delta_theta1) <= ROTATION_TOL:
        cands = [start.q2]
    else:
        c_star = cos_q2_star(system, start, goal, bounds, x_band(system, limits))
        cands = q2_star_candidates(start, goal, c_star, limits.q2)
    best: tuple[float, bool, float, ThreeStepManoeuvre, list[float]] | None = None
    for q2_star in cands:
        man = ThreeStepManoeuvre(system, start, goal, q2_star)
        miss = q1_excess(man.unit_steps, limits.q1)
        miss = miss if miss > LIMIT_TOL else 0.0
        durations = man.durations(objective, duration, limits)
        value = man.cost(objective, durations, limits)
        broken = penalised(value, man.stats, durations, limits) != value  # its split breaks τ or q̇ limits
        if best is None or (miss, broken, value) < best[:3]:
            best = (miss, broken, value, man, durations)
    assert best is not None
    if limits.q1 is not None and best[0] > 0.0 and abs(bounds.delta_theta1) > ROTATION_TOL:
        splits = []
        for held, share in split_candidates(start, goal, c_star, x_band(system, limits), limits.q2):
            steps = split_steps(system, start, goal, held, share)
            miss = q1_excess(steps, limits.q1)
            splits.append((miss if miss > LIMIT_TOL else 0.0, held, steps))
        least = min((m for m, _, _ in splits), default=math.inf)
        for miss, held, steps in splits:  # the peaks and the cost only of those that miss q1 least
            if miss > least or miss > best[0]:
                continue
            man = ThreeStepManoeuvre(system, start, goal, held[0], steps)
            durations = man.durations(objective, duration, limits)
            value = man.cost(objective, durations, limits)
            broken = penalised(value, man.stats, durations, limits) != value
            if (miss, broken, value) < best[:3]:
                best = (miss, broken, value, man, durations)
    return best[3], best[4], best[2]


def plan_three_step_optimised(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    *,
    window: AttitudeWindow | None,
    objective: Objective,
    limits: Limits,
    duration: float,
    samples: int,
) -> PlanResult:
    """The three-step manoeuvre for resolved endpoints within the tight bounds, q2* and the split chosen
    by ``objective``. With a θ0_fin window, θ0_fin is chosen in it (bounded scalar minimisation; with a
    q1 range, an attitude whose manoeuvre keeps it is preferred). ``limits`` confine q2* to their x band:
    a target outside the limit-aware tight bounds is refused (``limits_infeasible``)."""
    band = x_band(system, limits)
    reach = base_rotation_bounds(system, start, goal, band).tight if not band.is_full else bounds.tight
    if window is None or abs(bounds.delta_theta1) <= ROTATION_TOL:
        target = goal.theta0 if window is None else start.theta0 + reach.lo
        if window is None and not reach.contains(target - start.theta0, BOUND_TOL):
            return _out_of_band(target - start.theta0, reach, bounds)
        g = JointConfig(target, goal.theta1, goal.theta2)
        man, durations, _ = best_three_step(system, start, g, bounds, duration, objective, limits)
        return build_three_step(man, durations, samples, bounds)
    lo = max(window.lo, start.theta0 + reach.lo)
    hi = min(window.hi, start.theta0 + reach.hi)
    if lo > hi + BOUND_TOL:
        nearest = window.lo if window.lo > hi else window.hi
        return _out_of_band(nearest - start.theta0, reach, bounds)

    def best_at(theta: float) -> tuple[ThreeStepManoeuvre, list[float], float]:
        return best_three_step(system, start, JointConfig(theta, goal.theta1, goal.theta2), bounds, duration,
                               objective, limits)  # fmt: skip

    def cost(theta: float) -> float:
        return best_at(theta)[2]

    if hi - lo <= 1e-9:
        theta = 0.5 * (lo + hi)
    else:
        res = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-6, "maxiter": 60})
        theta = float(res.x)
        for edge in (lo, hi):  # the optimum may sit on the window's edge
            if cost(edge) < cost(theta):
                theta = edge
        if limits.q1 is not None or limits.torque is not None or limits.joint_rate is not None:
            theta = _keep_limits(theta, lo, hi, best_at, limits)
    g = JointConfig(theta, goal.theta1, goal.theta2)
    man, durations, _ = best_three_step(system, start, g, bounds, duration, objective, limits)
    return build_three_step(man, durations, samples, bounds)


#: Attitudes of a θ0_fin window scanned for one whose manoeuvre keeps the q1 range and whose time split
#: keeps the torque and rate limits.
Q1_SCAN = 41


def _keep_limits(
    theta: float,
    lo: float,
    hi: float,
    best_at: Callable[[float], tuple[ThreeStepManoeuvre, list[float], float]],
    limits: Limits,
) -> float:
    """``theta`` if its manoeuvre keeps the q1 range and its split the torque and rate limits (no step
    shorter than its least duration, :func:`~solver.objectives.penalised`); else, of :data:`Q1_SCAN`
    attitudes in [lo, hi], the cheapest that keeps them, or the one that misses q1 least (the split's
    limits next)."""

    def key(t: float) -> tuple[float, bool, float]:
        man, durations, value = best_at(t)
        miss = q1_excess(man.unit_steps, limits.q1) if limits.q1 is not None else 0.0
        broken = penalised(value, man.stats, durations, limits) != value
        return (miss if miss > LIMIT_TOL else 0.0, broken, value)

    if key(theta)[:2] == (0.0, False):
        return theta
    return min((float(t) for t in np.linspace(lo, hi, Q1_SCAN)), key=key)


def _out_of_band(d_theta0: float, reach: Interval, bounds: BaseRotationBounds) -> PlanResult:
    """The refusal of a Δθ0 the x band of the limits puts out of reach of the three-step manoeuvre."""
    d = math.degrees
    miss = reach.lo - d_theta0 if d_theta0 < reach.lo else d_theta0 - reach.hi
    status = PlanStatus.LIMITS_INFEASIBLE
    return PlanResult(
        status,
        f"{status.message}: with the q2 range and keep-out radius, three steps reach Δθ0 in "
        f"[{d(reach.lo):.6g}°, {d(reach.hi):.6g}°]; Δθ0 = {d(d_theta0):.6g}° misses it by {d(miss):.6g}°",
        bounds,
    )


def build_three_step(
    man: ThreeStepManoeuvre, durations: Sequence[float], samples: int, bounds: BaseRotationBounds
) -> PlanResult:
    """The plan result of a three-step manoeuvre with the given step durations."""
    trajectory = man.trajectory(durations)
    peak_torque, peak_rate = trajectory.peaks()
    cert = man.certificate()
    final = trajectory.segments[-1].theta0_end
    plan = Plan(
        method=Method.THREE_STEP,
        start=man.start,
        goal=JointConfig(final, man.goal.theta1, man.goal.theta2),
        trajectory=trajectory,
        samples=trajectory.sample(samples),
        certificate=cert,
        peak_torque=peak_torque,
        peak_joint_rate=peak_rate,
    )
    return PlanResult(PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert)
