"""Issue 9: a richer family is tried even when its warm start (the paper family) fails the limits.

Example A with ``u_degree`` 8, ``w_extra`` 4 and |τ| <= 3 N m: the paper family cannot meet the limit
(its least peak is about 10.4 N m), the (8, 4) family can (about 2.6 N m). The planner used to give up
after the failed warm start and answer ``limits_infeasible``.
"""

from __future__ import annotations

import numpy as np

import solver
from solver import Limits, Objective, PlanStatus
from tests.paper_cases import CASES

LIMITS = Limits(torque=(3.0, 3.0))


def test_richer_family_plans_within_limits_the_paper_family_cannot_meet() -> None:
    start, goal = CASES["A"]
    paper = solver.plan(start, goal, objective=Objective.MIN_PEAK_TORQUE, limits=LIMITS)
    assert paper.status is PlanStatus.LIMITS_INFEASIBLE  # the paper family (and three steps) cannot
    result = solver.plan(
        start, goal, objective=Objective.MIN_PEAK_TORQUE, limits=LIMITS, u_degree=8, w_extra=4
    )
    assert result.status is PlanStatus.OK, result.message
    assert result.plan is not None
    assert result.plan.certificate.satisfied
    assert max(result.plan.peak_torque) <= 3.0 * (1.0 + 1e-6)
    # independent check of the peak on a grid of 20001 instants (not the planner's own peak search)
    t = np.linspace(0.0, result.plan.duration, 20001)
    m = result.plan.trajectory.evaluate(t)
    assert float(np.max(np.abs(m.tau1))) <= 3.0 * (1.0 + 1e-6)
    assert float(np.max(np.abs(m.tau2))) <= 3.0 * (1.0 + 1e-6)
    assert abs(float(m.theta0[-1]) - goal.theta0) < 1e-8
