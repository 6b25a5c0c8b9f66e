"""Seeded random single-step requests on Table 1, shared by the active-set NLP's tests."""

from __future__ import annotations

import math

import numpy as np

import solver
from solver import JointConfig
from tests.paper_cases import TABLE1

__all__ = ["random_steps"]


def random_steps(n: int, seed: int) -> list[tuple[JointConfig, JointConfig]]:
    """Seeded random single-step requests on Table 1 (q2 away from 0 and π, on one elbow branch; θ0_fin
    inside the single-step range, at 30-70% of it)."""
    rng = np.random.default_rng(seed)
    out: list[tuple[JointConfig, JointConfig]] = []
    while len(out) < n:
        theta0, t1, t1g = rng.uniform(-1.0, 1.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0)
        q2, q2g = np.copysign(rng.uniform(0.2, 2.9, size=2), rng.choice([-1.0, 1.0]))
        start, goal = JointConfig(theta0, t1, t1 + q2), JointConfig(0.0, t1g, t1g + q2g)
        free = solver.AttitudeWindow.free()
        reach = solver.feasibility(TABLE1, start, goal, goal_attitude=free).single_step.theta0_final_range
        if abs(t1g - t1) < 0.2 or reach is None or not math.isfinite(reach.lo) or reach.hi - reach.lo < 1e-3:
            continue
        theta = reach.lo + float(rng.uniform(0.3, 0.7)) * (reach.hi - reach.lo)
        out.append((start, JointConfig(theta, goal.theta1, goal.theta2)))
    return out
