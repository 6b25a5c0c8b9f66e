"""A q2 range that is a whole elbow branch ([0, π]) holds the refined plan too (QA round 3 of issue 9).

Such a range leaves cos q2 free in [−1, 1], so the collocation had no q2 rows and the last gate measured
q2 from the range of cos q2: the refined multi-step plan of this request (a random request of that QA
run, Table 1, 58.5 s, min ∫τ², refine) left [0, π] by 0.122 rad through q2 = 0 and by 0.033 rad through
q2 = π, and was returned as OK with a q2 margin of +1.2e-4 rad.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import JointConfig, Limits, Objective

START = JointConfig(2.122118791693768, 2.0341883706390593, 2.823564671802607)
GOAL = JointConfig(2.3172701576135877, -0.028358387201683044, 1.0145215973785318)
DURATION = 58.46142695029006


def _q2_hull(plan: solver.Plan) -> tuple[float, float]:
    """min and max of q2 = θ2 − θ1 at 20001 instants, from the trajectory's own angles."""
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    q2 = m.theta2 - m.theta1
    return float(np.min(q2)), float(np.max(q2))


def test_without_a_range_the_refined_plan_turns_the_elbow_past_both_ends_of_its_branch() -> None:
    """The premise: unlimited, the refinement's optimum leaves [0, π] on both sides (allowed there)."""
    result = solver.plan(START, GOAL, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED, refine=True)
    assert result.success and result.plan is not None
    lo, hi = _q2_hull(result.plan)
    assert lo < -0.1 and hi > math.pi + 0.03


@pytest.mark.parametrize("branch", [(0.0, math.pi), (1e-3, math.pi)])
def test_a_q2_range_of_a_whole_branch_holds_the_refined_plan(branch: tuple[float, float]) -> None:
    result = solver.plan(
        START, GOAL, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED, refine=True,
        limits=Limits(q2=branch),
    )  # fmt: skip
    assert result.success and result.plan is not None, result.message
    lo, hi = _q2_hull(result.plan)
    assert branch[0] - 1e-9 <= lo and hi <= branch[1] + 1e-9, (lo, hi)
    margin = result.plan.margins.q2
    assert margin is not None and margin >= -1e-9
    assert margin <= min(lo - branch[0], branch[1] - hi) + 1e-9  # the margin is the plan's own


def test_the_refinement_keeps_a_whole_branch_q2_range_itself() -> None:
    """The collocation carries the range [0, π] as q2 rows (not only a band of cos q2), so the answer
    is the refined plan, not the stop-and-go one (∫τ² about 30x lower)."""
    limits = Limits(q2=(0.0, math.pi))
    result = solver.plan(
        START, GOAL, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED, limits=limits, refine=True
    )
    assert result.refinement is not None and result.refinement.converged, result.refinement
    assert result.success and result.plan is not None
    assert [seg.kind for seg in result.plan.trajectory.segments] == [solver.SegmentKind.COLLOCATION]
    lo, hi = _q2_hull(result.plan)
    assert 0.0 <= lo and hi <= math.pi
    plain = solver.plan(START, GOAL, duration=DURATION, objective=Objective.MIN_TORQUE_SQUARED, limits=limits)
    assert plain.success and plain.plan is not None
    assert result.plan.effort < plain.plan.effort / 10.0
