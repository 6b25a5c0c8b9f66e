"""A window's single step that IPOPT gives up on is planned at attitudes of the window (QA round 3 of
issue 9: "when a warm start fails, the next candidate is still tried").

The request: a random system and request of that QA run, θ1 turning by only 1.3° (so b4 near −6e5),
min_time with θ0_fin in a window, a torque limit and a q1 range. IPOPT gave up on the window's NLP
(``Search_Direction_Becomes_Too_Small``) and ``single_step`` was refused with ``solver_failed``, although
the step to θ0_fin = 85.82° (inside the window) keeps every limit.
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import AttitudeWindow, Body, JointConfig, Limits, Method, Objective, System
from tests.solver.checks import ok_plan

SYSTEM = System(
    (
        Body(462.60187005868954, 148.4804358245971, 0.376705278040095, 0.0),
        Body(64.1563869280852, 4.910705870581712, 0.8947242900984422, 0.5983118924747518),
        Body(50.6449499348832, 4.749682903661855, 0.37969513665184257, 0.7370810693420579),
    )
)
START = JointConfig(1.5429102622719064, -0.476482719348855, -1.406013648723691)
GOAL = JointConfig(1.5424700413444492, -0.4539196914367798, -1.2870500889637484)
WINDOW = AttitudeWindow(1.4901400951167785, 1.8122422212048859)
TORQUE = (0.8115694412038671, 0.20949918068555076)
Q1 = (-2.067526938666795, -1.94889875368521)


@pytest.mark.parametrize("limits", [Limits(torque=TORQUE, q1=Q1), Limits(torque=TORQUE)])
def test_a_window_step_ipopt_gives_up_on_is_planned_at_an_attitude_of_the_window(limits: Limits) -> None:
    result = solver.plan(
        START, GOAL, system=SYSTEM, duration=6.17398200790265, objective=Objective.MIN_TIME,
        method=Method.SINGLE_STEP, limits=limits, goal_attitude=WINDOW,
    )  # fmt: skip
    plan = ok_plan(result)
    assert plan.method is Method.SINGLE_STEP
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert WINDOW.lo <= float(m.theta0[-1]) <= WINDOW.hi
    assert abs(float(m.theta0[-1]) - plan.goal.theta0) <= 1e-9
    for name, want in (("theta1", GOAL.theta1), ("theta2", GOAL.theta2), ("theta0", plan.goal.theta0)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name
    assert abs(float(m.theta0[0]) - START.theta0) <= 1e-9
    assert float(np.max(np.abs(m.tau1))) <= TORQUE[0] * (1 + 1e-6)
    assert float(np.max(np.abs(m.tau2))) <= TORQUE[1] * (1 + 1e-6)
    if limits.q1 is not None:
        q1 = m.theta1 - m.theta0
        assert Q1[0] - 1e-9 <= float(np.min(q1)) and float(np.max(q1)) <= Q1[1] + 1e-9
