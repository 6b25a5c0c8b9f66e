"""Independent checks of the joint ranges and the keep-out disc (docs/method.md fact 8), written here
from the geometry and the paper's quartic, not from solver/joint_limits.py: the joint angles and the
elbow's and end effector's distances from the base CM along a planned motion (from the sampled absolute
angles and the parameter table's link lengths, not from the code's q1, q2 or margins), and a
brute-force search for single steps that keep x = cos q2 within [x_lo, x_hi]."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from solver import JointConfig, Plan
from tests.solver.independent import FloatArray, Ref, SystemParams, quartic_coefficients, x_of_w

#: Instants at which a plan is checked against the ranges (the issue's 20001).
DENSE = 20001
#: A plan may touch a limit within this much (rad, m), as the issue allows.
TOL = 1e-9


def link_lengths_of(params: SystemParams) -> tuple[float, float]:
    """(L1, L2): joint 1 to joint 2 is l1 + r1, joint 2 to the end effector l2 + r2 (the links' bodies)."""
    (_, _, l1, r1), (_, _, l2, r2) = params[1], params[2]
    return l1 + r1, l2 + r2


@dataclass(frozen=True)
class Extent:
    """What a plan visits at :data:`DENSE` instants: the q1 and q2 ranges [rad] and the least distance [m]
    of the elbow and of the end effector from the base CM."""

    q1: tuple[float, float]
    q2: tuple[float, float]
    elbow: float
    end_effector: float

    def q2_margin(self, rng: tuple[float, float]) -> float:
        """Smallest distance of q2 to the nearer end of ``rng`` (negative: outside)."""
        return min(self.q2[0] - rng[0], rng[1] - self.q2[1])

    def clearance(self, radius: float) -> float:
        """Least distance of the elbow and the end effector from the base CM, minus ``radius``."""
        return min(self.elbow, self.end_effector) - radius


def extent(plan: Plan, params: SystemParams, n: int = DENSE) -> Extent:
    """The :class:`Extent` of ``plan`` at ``n`` instants, ends included, from the sampled θ0, θ1, θ2:
    q1 = θ1 − θ0, q2 = θ2 − θ1 (wrapped into (−π, π]), the elbow at r0 e(θ0) + L1 e(θ1) and the end
    effector at r0 e(θ0) + L1 e(θ1) + L2 e(θ2) from the base CM."""
    r0 = params[0][3]
    big1, big2 = link_lengths_of(params)
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, n))
    q1 = m.theta1 - m.theta0
    q2 = np.remainder(m.theta2 - m.theta1 + math.pi, 2.0 * math.pi) - math.pi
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
    q2: tuple[float, float] | None = None,
    radius: float | None = None,
    *,
    q1: tuple[float, float] | None = None,
    tol: float = TOL,
) -> Extent:
    """The plan stays within the given ranges [rad] and out of the disc of ``radius`` [m] at every one of
    :data:`DENSE` instants (within ``tol``); returns its :class:`Extent`."""
    e = extent(plan, params)
    for name, rng, seen in (("q1", q1, e.q1), ("q2", q2, e.q2)):
        if rng is not None:
            assert rng[0] - tol <= seen[0] and seen[1] <= rng[1] + tol, f"{name} leaves {rng}: {seen}"
    if radius is not None:
        assert e.clearance(radius) >= -tol, f"the arm comes {-e.clearance(radius)} m inside {radius} m"
    return e


def band_of(
    params: SystemParams, q2: tuple[float, float] | None, radius: float | None
) -> tuple[float, float]:
    """[x_lo, x_hi] of x = cos q2 that a q2 range on one branch and a keep-out radius allow: cos is
    monotonic on each branch; |L1 e1 + L2 e2|² = L1² + L2² + 2 L1 L2 cos q2 >= ρ²."""
    lo, hi = -1.0, 1.0
    if q2 is not None:
        c = sorted((math.cos(q2[0]), math.cos(q2[1])))
        lo, hi = c[0], c[1]
    if radius is not None:
        big_l1, big_l2 = link_lengths_of(params)
        lo = max(lo, (radius**2 - big_l1**2 - big_l2**2) / (2.0 * big_l1 * big_l2))
    return lo, hi


def feasible_b4s(
    ref: Ref,
    start: JointConfig,
    goal: JointConfig,
    band: tuple[float, float],
    n_w: int = 4001,
    n_b4: int = 4001,
) -> FloatArray:
    """The b4 of a dense grid whose quartic steps to the goal (θ0 included) keep x within ``band`` at
    ``n_w`` interior w.

    x is affine in b4 at each w (docs/method.md fact 1), so the b4 keeping it in the band at every grid
    point form an interval, found here per point; the grid of ``n_b4`` values spans it (the interval's
    ends included), and each is checked on the w grid directly. The grid is a subset of the segment, so
    an empty answer proves that no single step exists."""
    w = np.linspace(start.theta1, goal.theta1, n_w)[1:-1]
    coef = [quartic_coefficients(ref, start, goal.theta1, goal.theta2, goal.theta0, b) for b in (0.0, 1.0)]
    base = x_of_w(ref, coef[0], w)
    slope = x_of_w(ref, coef[1], w) - base
    lo_x, hi_x = band
    flat = np.abs(slope) <= 1e-14 * max(1.0, float(np.max(np.abs(slope))))
    if np.any((base[flat] < lo_x) | (base[flat] > hi_x)):
        return np.zeros(0)
    s, b = slope[~flat], base[~flat]
    ends = np.stack([(lo_x - b) / s, (hi_x - b) / s])
    b_lo, b_hi = float(np.max(np.min(ends, axis=0))), float(np.min(np.max(ends, axis=0)))
    if b_lo > b_hi:
        return np.zeros(0)
    b4s = np.linspace(b_lo, b_hi, n_b4)
    x = b4s[:, None] * slope[None, :] + base[None, :]
    ok = np.all((x >= lo_x - 1e-12) & (x <= hi_x + 1e-12), axis=1)
    return np.asarray(b4s[ok], dtype=float)
