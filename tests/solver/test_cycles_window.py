"""A multi-cycle manoeuvre into a θ0_fin window whose first attitude breaks a limit tries the window's
other attitudes (QA round 3 of issue 9).

The request (Table 1, min_time, ``method: multi_step``, a window, torque, joint-rate and q1 limits): the
cycles to the window's point nearest the reach left the q1 range by 14.19° and the request was refused,
although the cycles to θ0_fin = −92.05°, inside the window, keep every limit.
"""

from __future__ import annotations

import numpy as np

import solver
from solver import AttitudeWindow, JointConfig, Limits, Method, Objective, PlanStatus

START = JointConfig(-0.7291424972474263, 1.3776518390771288, 2.058901636164714)
GOAL = JointConfig(-1.5234996176695705, 3.0089736152861386, 3.8114668644983603)
WINDOW = AttitudeWindow(-1.9416480151009567, -1.026183308085003)
LIMITS = Limits(
    torque=(76.49490689134275, 30.994207651270134),
    joint_rate=(1.2736808660012062, 1.8619018361948894),
    q1=(2.1026876283155107, 4.855018500899044),
)


def test_cycles_into_a_window_keep_a_q1_range_at_another_attitude_of_it() -> None:
    result = solver.plan(
        START, GOAL, duration=5.302690490724919, objective=Objective.MIN_TIME, method=Method.MULTI_STEP,
        limits=LIMITS, goal_attitude=WINDOW,
    )  # fmt: skip
    assert result.status is PlanStatus.OK, result.message
    plan = result.plan
    assert plan is not None and plan.method is Method.MULTI_STEP
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert WINDOW.lo <= float(m.theta0[-1]) <= WINDOW.hi
    for name, want in (("theta1", GOAL.theta1), ("theta2", GOAL.theta2), ("theta0", plan.goal.theta0)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    q1 = m.theta1 - m.theta0
    assert LIMITS.q1 is not None and LIMITS.torque is not None and LIMITS.joint_rate is not None
    assert LIMITS.q1[0] - 1e-9 <= float(np.min(q1)) and float(np.max(q1)) <= LIMITS.q1[1] + 1e-9
    for values, limit in ((m.tau1, LIMITS.torque[0]), (m.tau2, LIMITS.torque[1]),
                          (m.d_q1, LIMITS.joint_rate[0]), (m.d_q2, LIMITS.joint_rate[1])):  # fmt: skip
        assert float(np.max(np.abs(values))) <= limit * (1 + 1e-6)
