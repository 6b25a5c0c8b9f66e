"""A multi-cycle manoeuvre into a θ0_fin window whose first attitude breaks a limit tries the window's
other attitudes (QA round 3 of issue 9).

The request (Table 1, min_time, ``method: multi_step``, a window, torque, joint-rate and q1 limits): the
cycles to the window's point nearest the reach left the q1 range by 14.19° and the request was refused,
although the cycles to θ0_fin = −92.05°, inside the window, keep every limit.
"""

from __future__ import annotations

import numpy as np

import solver
from solver import AttitudeWindow, JointConfig, Limits, Method, Objective
from tests.solver.checks import ok_plan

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
    plan = ok_plan(result)
    assert plan.method is Method.MULTI_STEP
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


def test_cycles_into_a_window_find_a_narrow_band_of_attitudes_near_the_target() -> None:
    """A random system of that QA run (min peak torque, torque, rate, q2 and keep-out limits, a window
    open below): only attitudes near −136° to −140° keep every limit (found at −136.2° and −139.5°),
    2–6° from the window's target; attitudes spread evenly over 2π missed that band."""
    system = solver.System(
        (
            solver.Body(228.5214704471203, 198.3423112015916, 0.41023421193992166, 0.0),
            solver.Body(61.311149927589035, 5.617437862452103, 0.833506918476236, 0.4403668479592104),
            solver.Body(48.85556289218191, 4.6731299073492085, 0.792866691786089, 0.9440970697384534),
        )
    )
    start = JointConfig(-2.826886549915405, 2.8176783625137745, 1.2360370233095346)
    goal = JointConfig(-2.1023017810942664, 1.9441815685486938, -0.26702546863123455)
    window = AttitudeWindow(-np.inf, -1.7790108300375171)
    torque, rate = (2.234295216817539, 2.324714667992903), (0.208802636035953, 0.1888956245383187)
    q2 = (-2.24902542242816, -1.5785025871030143)
    limits = Limits(torque=torque, joint_rate=rate, q2=q2, keep_out_radius=1.091847506008276)
    result = solver.plan(
        start, goal, system=system, duration=24.476012192870726, method=Method.MULTI_STEP, limits=limits,
        goal_attitude=window,
    )  # fmt: skip
    plan = ok_plan(result)
    assert plan.method is Method.MULTI_STEP
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert float(m.theta0[-1]) <= window.hi
    for name, want in (("theta1", goal.theta1), ("theta2", goal.theta2), ("theta0", plan.goal.theta0)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    q2_path = m.theta2 - m.theta1
    assert q2[0] - 1e-9 <= float(np.min(q2_path)) and float(np.max(q2_path)) <= q2[1] + 1e-9
    for values, limit in ((m.tau1, torque[0]), (m.tau2, torque[1]), (m.d_q1, rate[0]), (m.d_q2, rate[1])):
        assert float(np.max(np.abs(values))) <= limit * (1 + 1e-6)
    (_, b1, b2) = system.bodies
    l1, l2 = b1.l + b1.r, b2.l + b2.r
    reach = np.hypot(
        l1 * np.cos(m.theta1) + l2 * np.cos(m.theta2), l1 * np.sin(m.theta1) + l2 * np.sin(m.theta2)
    )
    assert min(l1, float(np.min(reach))) >= 1.091847506008276 - 1e-9
