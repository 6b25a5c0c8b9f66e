"""The requests the benchmarks run: the paper's examples A and B, and seeded random requests."""

from __future__ import annotations

import math

import numpy as np

import solver
from solver import AttitudeWindow, JointConfig

TABLE1 = solver.System.table1()
r = math.radians

#: The paper's examples A and B in joint form (docs/method.md).
EXAMPLES = {
    "A": (JointConfig(r(-50), r(30), r(60)), JointConfig(0.0, r(-60), r(30))),
    "B": (JointConfig(0.0, r(50), r(40)), JointConfig(0.0, r(80), r(-90))),
}


def random_requests(n: int, seed: int) -> list[tuple[JointConfig, JointConfig]]:
    """n seeded random requests on the Table 1 system: q2 keeps its sign and stays over 0.2 rad from 0
    and π, |Δθ1| >= 0.2 rad, and θ0_fin lies at 30-70% of the single-step range (LP), so that every
    objective has a single-step answer."""
    rng = np.random.default_rng(seed)
    out: list[tuple[JointConfig, JointConfig]] = []
    while len(out) < n:
        sign = 1.0 if rng.random() < 0.5 else -1.0
        t1 = float(rng.uniform(-2.0, 2.0))
        start = JointConfig(float(rng.uniform(-1.0, 1.0)), t1, t1 + sign * float(rng.uniform(0.2, 2.9)))
        d1 = float(rng.uniform(-2.0, 2.0))
        if abs(d1) < 0.2:
            continue
        g1 = t1 + d1
        goal = JointConfig(0.0, g1, g1 + sign * float(rng.uniform(0.2, 2.9)))
        report = solver.feasibility(TABLE1, start, goal, goal_attitude=AttitudeWindow.free())
        window = report.single_step.theta0_final_range
        if not report.single_step.feasible or window is None or window.hi - window.lo < 1e-3:
            continue
        theta = window.lo + float(rng.uniform(0.3, 0.7)) * (window.hi - window.lo)
        out.append((start, JointConfig(theta, goal.theta1, goal.theta2)))
    return out
