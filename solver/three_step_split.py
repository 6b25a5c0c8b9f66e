"""The split variant of the three-step manoeuvre: the rotation of θ1 shared between two held elbow angles.

f1 is affine in cos q2 (docs/method.md fact 4), so turning θ1 by λ Δθ1 with q2 ≡ q_a and by (1 − λ) Δθ1
with q2 ≡ q_b turns the base exactly as much as the whole Δθ1 at cos q2* = λ cos q_a + (1 − λ) cos q_b.
With q_a, q_b in the x band (docs/method.md fact 8) and the elbow steps monotonic between them, x stays
in the band. The q1 = θ1 − θ0 path differs from the plain three steps': the planner's freedom to keep a
shoulder range (:func:`solver.three_step.best_three_step`).
"""

from __future__ import annotations

import math

from solver.joint_limits import XBand
from solver.kinematics import JointConfig
from solver.model import System
from solver.segments import ElbowSegment, LockedElbowSegment, Segment
from solver.single_step import ROTATION_TOL

__all__ = ["SPLIT_TOL", "STEP_TOL", "split_candidates", "split_steps"]

#: Steps whose q2 or θ1 change is below this [rad] are left out (here and in :mod:`solver.three_step`).
STEP_TOL = ROTATION_TOL

#: A split's share of the rotation this close to 0 or 1 is left to the plain three steps.
SPLIT_TOL = 1e-6


def split_candidates(
    start: JointConfig, goal: JointConfig, c_star: float, band: XBand, q2_range: tuple[float, float] | None
) -> list[tuple[tuple[float, float], float]]:
    """The split variants that reach the same Δθ0 as q2*: ((q_a, q_b), λ) with θ1 turned by λ Δθ1 at
    q2 ≡ q_a and the rest at q2 ≡ q_b, λ cos q_a + (1 − λ) cos q_b = c* (f1 is affine, so the base turns
    by f1(c*) Δθ1 in all); q_a, q_b among the band's ends (the q2 range's ends, or 0 and ±acos x_lo) and
    the endpoints' q2. Their q1 paths differ: the planner's freedom to keep a shoulder range."""
    if q2_range is not None:
        levels = [q2_range[0], q2_range[1]]
    else:
        cap = math.acos(band.lo)
        levels = [0.0, cap, -cap]
    levels = list(dict.fromkeys([*levels, start.q2, goal.q2]))
    out = []
    for qa in levels:
        for qb in levels:
            ca, cb = math.cos(qa), math.cos(qb)
            if abs(ca - cb) <= 1e-9:
                continue
            share = (c_star - cb) / (ca - cb)
            if SPLIT_TOL < share < 1.0 - SPLIT_TOL:
                out.append(((qa, qb), share))
    return out


def split_steps(
    system: System, start: JointConfig, goal: JointConfig, held: tuple[float, float], share: float
) -> list[Segment]:
    """Elbow to ``held[0]``, θ1 by ``share``·Δθ1 with q2 held there, elbow to ``held[1]``, θ1 the rest of
    the way with q2 held there, elbow to the goal's q2 (unit durations; elbow steps that would not move
    are left out)."""
    k = system.coefficients
    d1 = goal.theta1 - start.theta1
    steps: list[Segment] = []
    theta0, theta1, q2 = start.theta0, start.theta1, start.q2
    for q_held, end in ((held[0], start.theta1 + share * d1), (held[1], goal.theta1)):
        if abs(q_held - q2) > STEP_TOL:
            steps.append(ElbowSegment(k, theta0, theta1, q2, q_held, 1.0))
            theta0, q2 = steps[-1].theta0_end, q_held
        steps.append(LockedElbowSegment(k, theta0, theta1, end - theta1, q_held, 1.0))
        theta0, theta1 = steps[-1].theta0_end, end
    if abs(goal.q2 - q2) > STEP_TOL:
        steps.append(ElbowSegment(k, theta0, theta1, q2, goal.q2, 1.0))
    return steps
