"""A richer family does not refuse a request its warm start (the paper family's plan) answers (QA round 4).

The family NLP starts from the paper family's optimum, a member of every richer family. Found by a seeded
fuzz run on Table 1: IPOPT converged to a point whose q2 left the requested range between the NLP's
nodes (the exact check then refused, ``limits_infeasible``), or stopped at its iteration limit
(``solver_failed``), while the paper family's plan for the same request keeps every limit.
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import JointConfig, Limits, Method, Objective, Plan
from tests.solver.checks import ok_plan

#: (start, goal, duration [s], limits, families): min ∫τ² requests on Table 1.
CASES = {
    "q2_range": (
        JointConfig(0.8479875775613732, 1.7308344487853642, -0.1243891811734017),
        JointConfig(3.991974632209741, -1.884411103465537, -3.202668893722006),
        15.557259330509588,
        Limits(q2=(-1.8562236299587658, -0.7297546187604271)),
        [(5, 2), (6, 2), (8, 4)],
    ),
    "iteration_limit": (
        JointConfig(0.6044053675569669, 1.4693342073696587, 2.429152608719995),
        JointConfig(3.6006092434214754, -1.4849613150885959, -1.057088364709216),
        20.04820422167424,
        Limits(torque=(5.576841313069882, 1.4048835297150675), q1=(-5.651098862241483, 1.2807774485042343)),
        [(8, 4)],
    ),
}


def _keeps(plan: Plan, limits: Limits) -> None:
    """Independent check on 20001 instants: torques, q1 = θ1 − θ0 and q2 = θ2 − θ1 within the limits."""
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    if limits.torque is not None:
        assert np.max(np.abs(m.tau1)) <= limits.torque[0] * (1.0 + 1e-9)
        assert np.max(np.abs(m.tau2)) <= limits.torque[1] * (1.0 + 1e-9)
    for rng, q in ((limits.q1, m.theta1 - m.theta0), (limits.q2, m.theta2 - m.theta1)):
        if rng is not None:
            assert rng[0] - 1e-9 <= np.min(q) and np.max(q) <= rng[1] + 1e-9


def _plan(name: str, u_degree: int = 4, w_extra: int = 0) -> Plan:
    start, goal, duration, limits, _ = CASES[name]
    result = solver.plan(
        start, goal, duration=duration, objective=Objective.MIN_TORQUE_SQUARED, method=Method.SINGLE_STEP,
        limits=limits, u_degree=u_degree, w_extra=w_extra,
    )  # fmt: skip
    plan = ok_plan(result)
    _keeps(plan, limits)
    return plan


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_richer_family_plans_what_the_paper_family_plans(name: str) -> None:
    paper = _plan(name)
    for n, k in CASES[name][4]:
        assert _plan(name, n, k).effort <= paper.effort * (1.0 + 1e-9), (n, k)
