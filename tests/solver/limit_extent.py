"""The tests' own dense check of joint ranges and the keep-out disc on a plan (issue #12).

Computed from the sampled absolute angles θ0, θ1, θ2 and the link lengths of the parameter table, not from
the code under test's q1, q2 or margins: q1 = θ1 − θ0, q2 = θ2 − θ1 (wrapped into (−π, π]), the elbow at
r0 e(θ0) + L1 e(θ1) and the end effector at r0 e(θ0) + L1 e(θ1) + L2 e(θ2) from the base CM
(L1 = l1 + r1, L2 = l2 + r2; docs/method.md fact 8).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver import Plan
from tests.solver.independent import SystemParams

#: Instants at which the tests check the limits (as many as the issue asks of the planner).
DENSE = 20001


@dataclass(frozen=True)
class Extent:
    """What a plan visits: q1 and q2 ranges [rad] and the least distance [m] of the elbow and of the end
    effector from the base CM."""

    q1: tuple[float, float]
    q2: tuple[float, float]
    elbow: float
    end_effector: float


def extent(plan: Plan, params: SystemParams, n: int = DENSE) -> Extent:
    """The :class:`Extent` of ``plan`` at ``n`` instants, ends included."""
    (_, _, _, r0), (_, _, l1, r1), (_, _, l2, r2) = params
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, n))
    q1 = m.theta1 - m.theta0
    q2 = np.remainder(m.theta2 - m.theta1 + math.pi, 2.0 * math.pi) - math.pi
    big1, big2 = l1 + r1, l2 + r2
    ex = r0 * np.cos(m.theta0) + big1 * np.cos(m.theta1)
    ey = r0 * np.sin(m.theta0) + big1 * np.sin(m.theta1)
    px, py = ex + big2 * np.cos(m.theta2), ey + big2 * np.sin(m.theta2)
    return Extent(
        (float(q1.min()), float(q1.max())),
        (float(q2.min()), float(q2.max())),
        float(np.hypot(ex, ey).min()),
        float(np.hypot(px, py).min()),
    )


def assert_keeps(
    plan: Plan,
    params: SystemParams,
    *,
    q1: tuple[float, float] | None = None,
    q2: tuple[float, float] | None = None,
    radius: float | None = None,
    tol: float = 1e-9,
) -> Extent:
    """The plan stays within the given ranges [rad] and out of the disc of ``radius`` [m] at every one of
    :data:`DENSE` instants (within ``tol``); returns the extent."""
    e = extent(plan, params)
    for name, rng, seen in (("q1", q1, e.q1), ("q2", q2, e.q2)):
        if rng is not None:
            assert rng[0] - tol <= seen[0] and seen[1] <= rng[1] + tol, (name, rng, seen)
    if radius is not None:
        assert min(e.elbow, e.end_effector) >= radius - tol, (radius, e.elbow, e.end_effector)
    return e
