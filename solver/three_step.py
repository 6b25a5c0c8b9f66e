"""The three-step manoeuvre (paper section 3, generalised by method.md fact 4).

(i) q2: q2_in → q2* with θ1 held, (ii) θ1: θ1_in → θ1_fin with q2 ≡ q2*, (iii) q2: q2* → q2_fin with
θ1 held. The base turns by Δθ02 (fact 3, path independent) plus f1(cos q2*)·Δθ1, so choosing
cos q2* = c* reaches every Δθ0 in the tight bounds exactly. Each step is a rest-to-rest quintic.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np

from solver.bounds import BaseRotationBounds, base_rotation_bounds
from solver.certificate import Certificate
from solver.kinematics import Configuration, JointConfig, resolve_endpoints
from solver.model import System
from solver.result import Method, Plan, PlanResult, PlanStatus
from solver.segments import PEAK_GRID, ElbowSegment, LockedElbowSegment, Segment, Trajectory
from solver.single_step import ROTATION_TOL, check_duration, check_samples, exact_cos_range

__all__ = ["ThreeStepManoeuvre", "plan_three_step", "q2_star_candidates", "split_durations"]

#: Steps whose q2 or θ1 change is below this [rad] are left out.
STEP_TOL = 1e-12


def cos_q2_star(system: System, start: JointConfig, goal: JointConfig, bounds: BaseRotationBounds) -> float:
    """c* = cos q2* such that Δθ02 + f1(c*) Δθ1 = Δθ0 (clipped to [−1, 1] within the tolerance)."""
    k = system.coefficients
    d_theta0 = goal.theta0 - start.theta0
    c = (-k.alpha0 * (d_theta0 - bounds.delta_theta02) / bounds.delta_theta1 - k.alpha1 - k.alpha2) / (
        2.0 * k.alpha3
    )
    return min(1.0, max(-1.0, c))


def q2_star_candidates(start: JointConfig, goal: JointConfig, c_star: float) -> list[float]:
    """The q2* with cos q2* = c*: both signs (one if q2* is 0), the shorter total elbow travel first."""
    q2_in, q2_fin = start.q2, goal.q2
    mag = math.acos(c_star)
    cands = [mag] if mag == 0.0 else [mag, -mag]
    return sorted(cands, key=lambda q: (abs(q - q2_in) + abs(q2_fin - q), -q * (q2_in + q2_fin)))


class ThreeStepManoeuvre:
    """The three steps for one q2*, with unit durations; :meth:`trajectory` scales them to a total."""

    def __init__(self, system: System, start: JointConfig, goal: JointConfig, q2_star: float) -> None:
        self.system = system
        self.start = start
        self.goal = goal
        self.q2_star = q2_star
        k = system.coefficients
        q2_in, q2_fin = start.q2, goal.q2
        d_theta1 = goal.theta1 - start.theta1
        steps: list[Segment] = []
        theta0 = start.theta0
        if abs(q2_star - q2_in) > STEP_TOL:
            steps.append(ElbowSegment(k, theta0, start.theta1, q2_in, q2_star, 1.0))
            theta0 = steps[-1].theta0_end
        if abs(d_theta1) > ROTATION_TOL:
            steps.append(LockedElbowSegment(k, theta0, start.theta1, d_theta1, q2_star, 1.0))
            theta0 = steps[-1].theta0_end
        if abs(q2_fin - q2_star) > STEP_TOL:
            steps.append(ElbowSegment(k, theta0, goal.theta1, q2_star, q2_fin, 1.0))
        if not steps:  # start and goal coincide: hold still
            steps.append(ElbowSegment(k, theta0, start.theta1, q2_in, q2_in, 1.0))
        self.unit_steps = tuple(steps)

    def unit_peaks(self, torque_ref: tuple[float, float] = (1.0, 1.0)) -> list[float]:
        """Peak of max(|τ1|/ref1, |τ2|/ref2) of each step at unit duration."""
        out = []
        for seg in self.unit_steps:
            m = seg.evaluate(np.linspace(0.0, 1.0, PEAK_GRID))
            out.append(float(max(np.max(np.abs(m.tau1)) / torque_ref[0], np.max(np.abs(m.tau2)) / torque_ref[1])))
        return out

    def trajectory(self, durations: Sequence[float]) -> Trajectory:
        """The steps with the given durations [s]."""
        return Trajectory(tuple(_with_duration(seg, d) for seg, d in zip(self.unit_steps, durations, strict=True)))

    def certificate(self) -> Certificate:
        """Exact range of cos q2 over the three steps (no transform is inverted, so always satisfied)."""
        lo, hi = 1.0, -1.0
        for seg in self.unit_steps:
            c_min, c_max = exact_cos_range(seg.q2_start, seg.q2_end)
            lo, hi = min(lo, c_min), max(hi, c_max)
        w_lo = w_hi = self.start.theta1
        return Certificate(lo, hi, w_lo, w_hi, True, True, 1.0 - max(abs(lo), abs(hi)))


def split_durations(unit_peaks: Sequence[float], total: float) -> list[float]:
    """Durations summing to ``total`` that minimise the largest step peak (peaks scale as 1/T²):
    T_i ∝ √P_i. Steps without torque share nothing unless all are torque-free (then equal shares)."""
    roots = [math.sqrt(max(p, 0.0)) for p in unit_peaks]
    s = sum(roots)
    if s <= 0.0:
        return [total / len(roots)] * len(roots)
    return [total * r / s for r in roots]


def _with_duration(seg: Segment, duration: float) -> Segment:
    import dataclasses

    return dataclasses.replace(seg, duration=duration)  # type: ignore[type-var]


def best_three_step(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    bounds: BaseRotationBounds,
    duration: float,
    cost: Callable[[ThreeStepManoeuvre, list[float]], float] | None = None,
    torque_ref: tuple[float, float] = (1.0, 1.0),
) -> tuple[ThreeStepManoeuvre, list[float]]:
    """The q2* candidate and time split of least cost (default: the largest normalised peak torque)."""
    if abs(bounds.delta_theta1) <= ROTATION_TOL:
        cands = [start.q2]
    else:
        cands = q2_star_candidates(start, goal, cos_q2_star(system, start, goal, bounds))
    best: tuple[float, ThreeStepManoeuvre, list[float]] | None = None
    for q2_star in cands:
        man = ThreeStepManoeuvre(system, start, goal, q2_star)
        peaks = man.unit_peaks(torque_ref)
        durations = split_durations(peaks, duration)
        value = (
            cost(man, durations)
            if cost is not None
            else max(p / d**2 for p, d in zip(peaks, durations, strict=True) if d > 0)
        )
        if best is None or value < best[0]:
            best = (value, man, durations)
    assert best is not None
    return best[1], best[2]


def plan_three_step(
    system: System,
    start: Configuration,
    goal: Configuration,
    *,
    duration: float = 10.0,
    samples: int = 201,
) -> PlanResult:
    """Plan the three-step manoeuvre that reaches the goal's θ0 exactly, with the time split that makes
    the peak joint torque smallest. Refuses a Δθ0 outside the tight bounds."""
    duration = check_duration(duration)
    samples = check_samples(samples)
    s, g = resolve_endpoints(system, start, goal)
    bounds = base_rotation_bounds(system, s, g)
    check = bounds.check(g.theta0 - s.theta0)
    if not check.within:
        return PlanResult(PlanStatus.OUTSIDE_BOUNDS, check.describe(), bounds)
    man, durations = best_three_step(system, s, g, bounds, duration)
    return build_three_step(man, durations, samples, bounds)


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
