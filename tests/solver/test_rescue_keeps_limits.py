"""A min ∫τ² single step whose NLP optimum the quadrature check doubts is not replaced by a rescue step
that breaks the limits (QA round 3 of issue 9).

The request: a random system and request of that QA run (58.8 s, torque and joint-rate limits). IPOPT
converged, its ∫τ² disagreed with the dense one, and the bounded scalar search over the exact b4 interval
(which knows no limits) answered with a step whose |q̇2| = 0.111868 rad/s broke the 0.108803 rad/s
limit: ``limits_infeasible``, although the NLP's own optimum (and the min-peak plan) keep every limit.
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import Body, JointConfig, Limits, Method, Objective, System
from tests.solver.checks import ok_plan

SYSTEM = System(
    (
        Body(376.74406994193276, 142.25110326702304, 1.4485206259048937, 0.0),
        Body(49.514840564286736, 1.630318196628219, 0.46362120540045937, 0.6389574108378607),
        Body(38.54359581871887, 5.309250935236031, 0.4008421553142403, 0.49162588684654573),
    )
)
START = JointConfig(-1.7620161803529009, 1.1113815461353571, 4.1360727471737775)
GOAL = JointConfig(-1.931496543407433, 1.4636260669380299, 3.159674349442576)
DURATION = 58.83859070909459
TORQUE = (0.6837840119025705, 0.3109646343326914)
RATE = (0.03785240922595896, 0.10880262650317157)


@pytest.mark.parametrize("limits", [Limits(torque=TORQUE, joint_rate=RATE), Limits(joint_rate=RATE)])
@pytest.mark.parametrize("method", [Method.SINGLE_STEP, Method.AUTO])
def test_a_doubted_torque_squared_optimum_that_keeps_the_limits_is_planned(
    limits: Limits, method: Method
) -> None:
    result = solver.plan(
        START, GOAL, system=SYSTEM, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED,
        method=method, limits=limits,
    )  # fmt: skip
    plan = ok_plan(result)
    assert plan.method is Method.SINGLE_STEP
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert float(np.max(np.abs(m.d_q1))) <= RATE[0] * (1 + 1e-6)
    assert float(np.max(np.abs(m.d_q2))) <= RATE[1] * (1 + 1e-6)
    if limits.torque is not None:
        assert float(np.max(np.abs(m.tau1))) <= TORQUE[0] * (1 + 1e-6)
        assert float(np.max(np.abs(m.tau2))) <= TORQUE[1] * (1 + 1e-6)
    assert plan.duration == pytest.approx(DURATION, rel=1e-12)
    for name, want in (("theta0", GOAL.theta0), ("theta1", GOAL.theta1), ("theta2", GOAL.theta2)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    # no worse in ∫τ² than the min-peak plan of the same limits (a plan both may fly)
    peak = solver.plan(START, GOAL, system=SYSTEM, duration=DURATION, limits=limits)
    assert peak.plan is not None and plan.effort <= peak.plan.effort * (1 + 1e-6)
