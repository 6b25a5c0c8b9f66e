"""The time split of a manoeuvre of several steps keeps the torque and rate limits where a split can
(QA round 3 of issue 9).

The three-step and multi-step durations were split by the objective alone (T_i ∝ E_i^¼ for ∫τ², ∝ √P_i
for the peak torque) and the plan refused when that split broke a limit, although another split of the
same steps keeps it: ∫τ² under torque limits (the min-peak plan of the same request keeps them), and
either objective under joint-rate limits, which neither split looked at. Each step now gets at least
its shortest duration under the limits (and the others share the rest as before).
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import Body, JointConfig, Limits, Method, Objective, System

#: A random system and request of that QA run (its single step keeps the limits; three steps did not).
SYSTEM = System(
    (
        Body(319.8877180078299, 80.17216512730283, 0.8634696029042266, 0.0),
        Body(50.89611137050112, 4.843862077709182, 0.7178990647191053, 0.5260246342768019),
        Body(31.81148328809156, 4.056053129473311, 0.7050973655016298, 0.30143832697653405),
    )
)
START = JointConfig(-1.536908772709123, 0.5239506611509359, 2.3317567574380424)
GOAL = JointConfig(-1.5460929043307545, 0.4879502297821081, 3.3519869545558416)
TORQUE = (0.49260774402986274, 0.30541554232103113)
DURATION = 30.954682971283358


def _dense(plan: solver.Plan) -> tuple[tuple[float, float], tuple[float, float]]:
    """Peak |τ1|, |τ2| and |q̇1|, |q̇2| at 20001 instants of the trajectory (not the plan's own peaks)."""
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    tau = (float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2))))
    return tau, (float(np.max(np.abs(m.d_q1))), float(np.max(np.abs(m.d_q2))))


def _keeps(plan: solver.Plan, limits: Limits) -> None:
    tau, rate = _dense(plan)
    for peaks, limit in ((tau, limits.torque), (rate, limits.joint_rate)):
        if limit is not None:
            assert peaks[0] <= limit[0] * (1 + 1e-6) and peaks[1] <= limit[1] * (1 + 1e-6), (peaks, limit)
    ends = plan.trajectory.evaluate(np.array([0.0, plan.duration]))
    assert abs(float(ends.theta0[1]) - plan.goal.theta0) <= 1e-9


@pytest.mark.parametrize("method", [Method.THREE_STEP, Method.MULTI_STEP])
def test_torque_squared_steps_keep_the_torque_limits_the_min_peak_split_keeps(method: Method) -> None:
    limits = Limits(torque=TORQUE)

    def plan(objective: Objective) -> solver.Plan:
        result = solver.plan(
            START, GOAL, system=SYSTEM, duration=DURATION, objective=objective, method=method, limits=limits
        )
        assert result.success and result.plan is not None, result.message
        return result.plan

    peak, squared = plan(Objective.MIN_PEAK_TORQUE), plan(Objective.MIN_TORQUE_SQUARED)
    _keeps(squared, limits)
    assert squared.duration == pytest.approx(DURATION, rel=1e-12)
    assert abs(float(squared.goal.theta0) - GOAL.theta0) <= 1e-9
    assert squared.effort < peak.effort  # the least ∫τ² under the limits, not the min-peak plan's


@pytest.mark.parametrize(
    ("objective", "start", "goal", "duration", "rate"),
    [
        (Objective.MIN_PEAK_TORQUE, (2.432463478087638, -1.705604826678059, -3.133288821401834),
         (-0.20371225794583303, 1.6383266622805577, -0.9526217634058471), 16.588615270006414,
         (0.9571270106224208, 0.5894123285810471)),
        (Objective.MIN_TORQUE_SQUARED, (0.5983504022311443, 2.488954241104971, 0.19374424491898345),
         (0.8934194819992638, 1.936565646653989, -0.31405132402225266), 18.880564257602877,
         (0.14943622569463041, 0.11252253106450703)),
    ],
)  # fmt: skip
def test_three_steps_keep_joint_rate_limits_a_split_can_keep(
    objective: Objective,
    start: tuple[float, float, float],
    goal: tuple[float, float, float],
    duration: float,
    rate: tuple[float, float],
) -> None:
    """Table 1; the objective's own split broke |q̇2| by 20% / 10%."""
    limits = Limits(joint_rate=rate)
    result = solver.plan(
        JointConfig(*start), JointConfig(*goal), duration=duration, objective=objective,
        method=Method.THREE_STEP, limits=limits,
    )  # fmt: skip
    assert result.success and result.plan is not None, result.message
    _keeps(result.plan, limits)
    assert result.plan.duration == pytest.approx(duration, rel=1e-12)
    assert abs(result.plan.goal.theta0 - goal[0]) <= 1e-9


def test_a_split_that_no_limit_binds_is_the_objectives_own() -> None:
    """Limits the objective's split keeps leave the plan as without them (same durations)."""
    free = solver.plan(START, GOAL, system=SYSTEM, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED,
                       method=Method.THREE_STEP)  # fmt: skip
    assert free.success and free.plan is not None
    tau, rate = _dense(free.plan)
    limits = Limits(torque=(2 * tau[0], 2 * tau[1]), joint_rate=(2 * rate[0], 2 * rate[1]))
    kept = solver.plan(START, GOAL, system=SYSTEM, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED,
                       method=Method.THREE_STEP, limits=limits)  # fmt: skip
    assert kept.success and kept.plan is not None
    assert [s.duration for s in kept.plan.trajectory.segments] == [
        s.duration for s in free.plan.trajectory.segments
    ]


def test_the_cycles_remainder_is_searched_among_splits_that_keep_the_rate_limits() -> None:
    """A random system of that QA run, min peak torque, one cycle: the remainder sweep of the least peak
    lay just where no split of its steps keeps the joint-rate limits any more (their least durations
    4e-3 s over the total), so the plan broke |q̇1| by 34%; the search now prices such splits out."""
    system = System(
        (
            Body(607.3123155333572, 168.26952097074007, 0.3591250089271403, 0.0),
            Body(71.9949075645995, 3.0093571899140223, 0.8516853755334417, 0.7202789595260684),
            Body(35.973890444117785, 1.3727819593309438, 0.41609338190102263, 0.6916190574916774),
        )
    )
    start = JointConfig(-1.1664860037561375, -0.34543515985397644, 1.4216456616608368)
    goal = JointConfig(-0.4265949026764977, -1.6185746510906076, 0.6546674307171336)
    limits = Limits(
        joint_rate=(0.29587933774942005, 0.4225295991874723), q2=(1.7292512836449985, 2.4277887267062073)
    )
    result = solver.plan(
        start, goal, system=system, duration=23.40072659327602, method=Method.MULTI_STEP, limits=limits
    )
    assert result.success and result.plan is not None, result.message
    assert result.plan.cycles == 1
    _keeps(result.plan, limits)
    m = result.plan.trajectory.evaluate(np.linspace(0.0, result.plan.duration, 20001))
    q2 = m.theta2 - m.theta1
    assert limits.q2 is not None
    assert limits.q2[0] - 1e-9 <= float(np.min(q2)) and float(np.max(q2)) <= limits.q2[1] + 1e-9
    assert abs(float(m.theta0[-1]) - goal.theta0) <= 1e-9


def test_three_steps_into_a_window_choose_an_attitude_whose_split_keeps_the_torque_limits() -> None:
    """Table 1, min ∫τ², θ0_fin in a window with torque, q2 and keep-out limits: the ∫τ²-best attitude
    of the window needs steps whose least durations under the torque limit exceed the total, so its plan
    broke |τ2| by 47%; the window's edge (where the min-peak plan sits) keeps every limit."""
    start = JointConfig(3.0570821848652328, 0.5098186091810115, -2.4374499676133445)
    goal = JointConfig(2.2988104765062127, 2.1030992012659864, -0.001205947119502948)
    window = solver.AttitudeWindow(2.287477436055171, 2.4014743272080246)
    limits = Limits(
        torque=(0.6443172876601089, 0.3457711014661132),
        q2=(-3.1292047136619, -1.9223690115179453),
        keep_out_radius=0.193824451114274,
    )
    result = solver.plan(
        start, goal, duration=36.204958025385736, objective=Objective.MIN_TORQUE_SQUARED,
        method=Method.THREE_STEP, limits=limits, goal_attitude=window,
    )  # fmt: skip
    assert result.success and result.plan is not None, result.message
    _keeps(result.plan, limits)
    m = result.plan.trajectory.evaluate(np.linspace(0.0, result.plan.duration, 20001))
    assert window.lo <= float(m.theta0[-1]) <= window.hi
    q2 = m.theta2 - m.theta1
    assert (
        limits.q2 is not None
        and limits.q2[0] - 1e-9 <= float(np.min(q2)) <= float(np.max(q2)) <= limits.q2[1] + 1e-9
    )
    for name, want in (("theta1", goal.theta1), ("theta2", goal.theta2)):
        assert abs(float(getattr(m, name)[-1]) - want) <= 1e-9, name


@pytest.mark.parametrize(
    ("objective", "method", "b4"),
    [
        (Objective.MIN_PEAK_TORQUE, Method.THREE_STEP, None),
        (Objective.FIXED_B4, Method.AUTO, -1.1701299798859623),
    ],
)
def test_three_steps_choose_the_q2_star_sign_whose_split_keeps_the_rate_limits(
    objective: Objective, method: Method, b4: float | None
) -> None:
    """Table 1 with joint-rate and keep-out limits (a QA round 3 request; ``fixed_b4``: its b4 breaks
    |x| <= 1, so ``auto`` plans three steps): the sign of q2* with the least peak needs steps whose least
    durations under the rate limits exceed the total (|q̇1| 5.61 > 3.76 rad/s); the other sign keeps
    them."""
    start = JointConfig(-1.0313456612641443, 1.5481236878527342, -1.2779032420645997)
    goal = JointConfig(3.587955110959195, -3.0841385483352406, -3.839497283647976)
    limits = Limits(joint_rate=(3.7640130393656066, 4.03843601267315), keep_out_radius=0.3139437370869134)
    result = solver.plan(
        start, goal, duration=5.912337646991734, objective=objective, method=method, b4=b4, limits=limits
    )
    assert result.success and result.plan is not None, result.message
    assert result.plan.method is Method.THREE_STEP
    _keeps(result.plan, limits)
    assert abs(result.plan.goal.theta0 - goal.theta0) <= 1e-9
