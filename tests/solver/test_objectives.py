"""Objectives as objects (solver/objectives.py): each one's dense cost is what the plan reports, and its
three-step split is optimal for it (checked against perturbed splits)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import Limits, Method, Objective
from solver.objectives import criterion
from solver.three_step import ThreeStepManoeuvre
from tests.paper_cases import CASES, TABLE1

LIMITS = {Objective.MIN_TIME: Limits(torque=(2.0, 1.0))}


@pytest.mark.parametrize(
    "objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED, Objective.MIN_TIME]
)
def test_dense_cost_is_what_the_plan_reports(objective: Objective) -> None:
    limits = LIMITS.get(objective, Limits())
    result = solver.plan(*CASES["A"], objective=objective, limits=limits, samples=11)
    assert result.plan is not None, result.message
    cost = criterion(objective).dense_cost(result.plan.trajectory, limits)
    expected = {
        Objective.MIN_PEAK_TORQUE: max(result.plan.peak_torque),
        Objective.MIN_TORQUE_SQUARED: result.plan.effort,
        Objective.MIN_TIME: result.plan.duration,
    }[objective]
    assert cost == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED])
def test_three_step_split_is_optimal_for_its_objective(objective: Objective) -> None:
    """The split sums to the total and no random perturbation of it (same total) does better."""
    start, goal = solver.resolve_endpoints(TABLE1, *CASES["A"])
    three = solver.plan(start, goal, method=Method.THREE_STEP, objective=objective, samples=11)
    assert three.plan is not None
    q2_star = three.plan.trajectory.segments[1].q2_start
    man = ThreeStepManoeuvre(TABLE1, start, three.plan.goal, q2_star)
    crit = criterion(objective)
    split = crit.split(man.stats, 10.0, Limits())
    assert sum(split) == pytest.approx(10.0, rel=1e-12)
    best = crit.step_cost(man.stats, split, Limits())
    rng = np.random.default_rng(3)
    for _ in range(50):
        trial = np.asarray(split) * np.exp(rng.normal(0.0, 0.05, len(split)))
        trial *= 10.0 / trial.sum()
        assert crit.step_cost(man.stats, list(trial), Limits()) >= best * (1.0 - 1e-12)
    assert math.isfinite(best)
