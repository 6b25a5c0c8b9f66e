"""Independent checks of the joint ranges and the keep-out disc (docs/method.md fact 8), written here
from the geometry and the paper's quartic, not from solver/joint_limits.py: the elbow angle and the end
effector's distance from the base CM along a planned motion, and a brute-force search for single steps
that keep x = cos q2 within [x_lo, x_hi]."""

from __future__ import annotations

import math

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


def dense_arm(plan: Plan, params: SystemParams, n: int = DENSE) -> tuple[FloatArray, FloatArray]:
    """q2 = θ2 − θ1 [rad] and the end effector's distance from the base CM [m] at ``n`` instants.

    The shoulder is at the base CM (r0 = 0), so the end effector sits at L1 e(θ1) + L2 e(θ2) from it."""
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, n))
    big_l1, big_l2 = link_lengths_of(params)
    px = big_l1 * np.cos(m.theta1) + big_l2 * np.cos(m.theta2)
    py = big_l1 * np.sin(m.theta1) + big_l2 * np.sin(m.theta2)
    q2 = np.angle(np.exp(1j * (m.theta2 - m.theta1)))
    return np.asarray(q2, dtype=float), np.asarray(np.hypot(px, py), dtype=float)


def assert_keeps(
    plan: Plan, params: SystemParams, q2: tuple[float, float] | None, radius: float | None
) -> tuple[float, float]:
    """The plan's q2 stays in ``q2`` and its elbow and end effector at least ``radius`` from the base CM
    at :data:`DENSE` instants, within :data:`TOL`; returns (smallest q2 margin, smallest clearance)."""
    q, dist = dense_arm(plan, params)
    q_margin = clearance = math.inf
    if q2 is not None:
        q_margin = float(min(np.min(q) - q2[0], q2[1] - np.max(q)))
        assert q_margin >= -TOL, f"q2 leaves [{q2[0]}, {q2[1]}] by {-q_margin} rad"
    if radius is not None:
        clearance = float(min(np.min(dist), link_lengths_of(params)[0]) - radius)
        assert clearance >= -TOL, f"the arm comes {-clearance} m inside the radius {radius} m"
    return q_margin, clearance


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
