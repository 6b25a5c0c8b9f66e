"""A richer family does not refuse a request its warm start (the paper family's plan) answers (QA round 4).

The family NLP starts from the paper family's optimum, a member of every richer family. Found by a seeded
fuzz run on Table 1: IPOPT converged to a point whose q2 left the requested range between the NLP's
nodes (the exact check then refused, ``limits_infeasible``), or stopped at its iteration limit
(``solver_failed``), while the paper family's plan for the same request keeps every limit; on a random
system with a goal attitude window, IPOPT's optimum broke a joint-rate limit between the nodes by 8e-4
(relative) and was refused. Under a q2 range the warm start was not the paper family's plan either:
the richer family's paper stage ran on the b4 interval without the ranges (1.1e-6 higher peak).
"""

from __future__ import annotations

import numpy as np
import pytest

import solver
from solver import AttitudeWindow, Body, JointConfig, Limits, Method, Objective, Plan, System
from tests.paper_cases import CASES as PAPER_CASES
from tests.solver.checks import ok_plan

#: The random system of the "rate_window" case.
SYSTEM = System(
    (
        Body(112.67710096688278, 22.13782751320281, 0.5962027610878745, 0.0),
        Body(33.75101277414079, 7.176849707271453, 0.6952517651426212, 0.7636551895551982),
        Body(12.217117368000494, 1.8740704094282614, 0.5665201198685095, 0.7394554271261917),
    )
)
RATE_GOAL = JointConfig(3.385437938779649, -0.8819877344242033, 0.019508208577707853)

#: (start, goal, duration [s], limits, families); min ∫τ² requests on Table 1 unless in OTHER.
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
    "warm_is_the_paper_plan": (
        JointConfig(-0.8588844792900698, -0.6908559275571604, -3.595052040588479),
        JointConfig(-2.2930596555114864, 1.6028440222543678, -0.43353970070882575),
        37.15290165512551,
        Limits(torque=(1.099081877707301, 0.5911170293794445), q2=(-2.9051961130313186, -1.4991000592679895)),
        [(5, 2)],
    ),
    "rate_window": (
        JointConfig(0.5030028921980771, 0.2988193205918135, 1.6546810915598547),
        RATE_GOAL,
        36.257239578405034,
        Limits(
            joint_rate=(0.36692465028825777, 0.02409478959238878),
            q1=(-4.318425673203853, -0.0597670873658582),
        ),
        [(6, 1)],
    ),
}
#: (system, objective, goal attitude window) where not Table 1, min ∫τ², the goal's θ0.
OTHER: dict[str, tuple[System, Objective, AttitudeWindow | None]] = {
    "warm_is_the_paper_plan": (solver.System.table1(), Objective.MIN_PEAK_TORQUE, None),
    "rate_window": (
        SYSTEM,
        Objective.MIN_PEAK_TORQUE,
        AttitudeWindow(RATE_GOAL.theta0 - 0.05, RATE_GOAL.theta0 + 0.05),
    ),
}


def _keeps(plan: Plan, limits: Limits) -> None:
    """Independent check on 20001 instants: torques, rates, q1 = θ1 − θ0, q2 = θ2 − θ1 within the limits."""
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    for limit, values in ((limits.torque, (m.tau1, m.tau2)), (limits.joint_rate, (m.d_q1, m.d_q2))):
        if limit is not None:
            assert np.max(np.abs(values[0])) <= limit[0] * (1.0 + 1e-9)
            assert np.max(np.abs(values[1])) <= limit[1] * (1.0 + 1e-9)
    for rng, q in ((limits.q1, m.theta1 - m.theta0), (limits.q2, m.theta2 - m.theta1)):
        if rng is not None:
            assert rng[0] - 1e-9 <= np.min(q) and np.max(q) <= rng[1] + 1e-9


def _peak(plan: Plan, limits: Limits) -> float:
    """The min_peak_torque objective: the larger peak |τj| / limit_j (limit 1 N m when none is given)."""
    ref = limits.torque if limits.torque is not None else (1.0, 1.0)
    return max(plan.peak_torque[0] / ref[0], plan.peak_torque[1] / ref[1])


def _plan(name: str, u_degree: int = 4, w_extra: int = 0) -> Plan:
    start, goal, duration, limits, _ = CASES[name]
    system, objective, window = OTHER.get(name, (solver.System.table1(), Objective.MIN_TORQUE_SQUARED, None))
    result = solver.plan(
        start, goal, system=system, duration=duration, objective=objective, method=Method.SINGLE_STEP,
        limits=limits, goal_attitude=window, u_degree=u_degree, w_extra=w_extra,
    )  # fmt: skip
    plan = ok_plan(result)
    _keeps(plan, limits)
    return plan


@pytest.mark.parametrize("name", sorted(CASES))
def test_a_richer_family_plans_what_the_paper_family_plans(name: str) -> None:
    paper = _plan(name)
    peak = name in OTHER and OTHER[name][1] is Objective.MIN_PEAK_TORQUE
    for n, k in CASES[name][4]:
        plan = _plan(name, n, k)
        if peak:
            assert _peak(plan, CASES[name][3]) <= _peak(paper, CASES[name][3]) * (1.0 + 1e-9), (n, k)
        else:
            assert plan.effort <= paper.effort * (1.0 + 1e-9), (n, k)


def test_a_richer_family_stopped_by_ipopts_own_time_limit_answers_with_the_paper_plan() -> None:
    """IPOPT's per-solve CPU limit (not the request's deadline) stopping the (8, 4) NLP is no refusal
    either (fuzzed: a min_time request under a q1 range took 400 iterations, ~3 s)."""
    settings = solver.SolverSettings(max_cpu_time=0.01)
    start, goal = PAPER_CASES["A"]
    paper, richer = (
        ok_plan(solver.plan(start, goal, settings=settings, method=Method.SINGLE_STEP, u_degree=n, w_extra=k))
        for n, k in ((4, 0), (8, 4))
    )
    assert max(richer.peak_torque) <= max(paper.peak_torque) * (1.0 + 1e-9)
