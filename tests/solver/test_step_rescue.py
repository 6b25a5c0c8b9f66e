"""A single step IPOPT gives up on, or whose optimum falls between the NLP's grid points, is still
planned when the exact b4 interval says one exists (solver/step_rescue.py): found by the random limits
test (tests/solver/test_joint_limits_random.py) on small unit systems."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import solver
from solver import JointConfig, Limits, Method, Objective, PlanStatus
from solver.nlp import Nlp, Solve
from tests.solver.checks import assert_momentum_quadrature, ok_plan
from tests.solver.independent import make_system, reference_coefficients
from tests.solver.limit_checks import band_of, feasible_b4s

#: Unit masses, inertias and lengths; IPOPT reports Infeasible_Problem_Detected for min_torque_squared
#: from the exact interval's centre, a feasible start.
UNIT = ((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0))
START = JointConfig(0.0, 0.0, -2.25)
GOAL = JointConfig(3.0078336433147657, -1.0, -1.5625)


@pytest.mark.parametrize("objective", [Objective.MIN_TORQUE_SQUARED, Objective.MIN_PEAK_TORQUE])
@pytest.mark.parametrize("radius", [None, 0.0, 0.8623530335973323])
def test_a_step_the_nlp_gives_up_on_is_planned(objective: Objective, radius: float | None) -> None:
    system = make_system(UNIT)
    limits = Limits(keep_out_radius=radius)
    result = solver.plan(START, GOAL, system=system, objective=objective, limits=limits,
                         method=Method.SINGLE_STEP)  # fmt: skip
    assert result.status is PlanStatus.OK, result.message
    plan = ok_plan(result)
    ref = reference_coefficients(UNIT)
    # the test's own brute force: the plan's b4 lies among the b4 that keep the band
    found = feasible_b4s(ref, START, GOAL, band_of(UNIT, None, radius))
    assert plan.b4 is not None and found.size > 0 and found[0] <= plan.b4 <= found[-1]
    final = plan.trajectory.evaluate(np.array([plan.duration]))
    assert abs(float(final.theta0[0]) - GOAL.theta0) <= 1e-9
    assert_momentum_quadrature(plan, ref, tol=1e-6)


def _gives_up(self: Nlp, deadline: float | None = None, **args: Any) -> Solve:
    """IPOPT giving up on its own at its starting point (as it did on the case above before the exact
    b4 box, with Infeasible_Problem_Detected)."""
    return Solve(np.asarray(args["x0"], dtype=float), np.nan, "Restoration_Failed", 3, 0.0)


@pytest.mark.parametrize("gives_up", [False, True])
def test_the_optimum_is_not_worse_than_a_dense_scan(gives_up: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    """The bounded scalar search answers (its statistics say ``bounded_scalar``) when IPOPT gives up,
    and when IPOPT's optimum in the exact b4 box is no optimum: here the torques spike near the singular
    elbow between the NLP's quadrature nodes, so its ∫τ² disagrees with the dense one. Its ∫τ² is within
    1e-6 of the best of 2001 b4 over the feasible interval (found by the test's brute force, 5% inside
    its ends)."""
    system = make_system(UNIT)
    if gives_up:
        monkeypatch.setattr(Nlp, "solve", _gives_up)
    result = solver.plan(START, GOAL, system=system, objective=Objective.MIN_TORQUE_SQUARED,
                         method=Method.SINGLE_STEP)  # fmt: skip
    monkeypatch.undo()
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    best = np.inf
    found = feasible_b4s(reference_coefficients(UNIT), START, GOAL, (-1.0, 1.0))  # the test's own
    lo, hi = float(found[0]), float(found[-1])
    pad = 0.05 * (hi - lo)
    for b4 in np.linspace(lo + pad, hi - pad, 2001):
        trial = solver.plan(START, GOAL, system=system, objective=Objective.FIXED_B4, b4=float(b4),
                            method=Method.SINGLE_STEP, samples=2)  # fmt: skip
        if trial.plan is not None:
            best = min(best, trial.plan.effort)
    assert plan.effort <= best * (1.0 + 1e-6)


def _scan(objective_of: Any, limits: Limits | None = None, n: int = 1001) -> float:
    """The least ``objective_of(plan)`` over n fixed-b4 plans of the exact interval, 5% inside its ends
    (the test's own brute force; with ``limits``, among the plans that keep them)."""
    system = make_system(UNIT)
    found = feasible_b4s(reference_coefficients(UNIT), START, GOAL, (-1.0, 1.0))
    lo, hi = float(found[0]), float(found[-1])
    pad = 0.05 * (hi - lo)
    best = np.inf
    for b4 in np.linspace(lo + pad, hi - pad, n):
        trial = solver.plan(START, GOAL, system=system, objective=Objective.FIXED_B4, b4=float(b4),
                            method=Method.SINGLE_STEP, samples=2, limits=limits)  # fmt: skip
        if trial.plan is not None:
            best = min(best, float(objective_of(trial.plan)))
    return best


def test_the_rescue_keeps_a_torque_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    """Under a torque limit that the unlimited ∫τ² optimum breaks (halfway between its peak and the
    least peak of a min_peak_torque plan), the rescue's b4 keeps the limit (dense check here, 20001
    instants) and its ∫τ² is no more than that of the best b4 of the test's scan that keeps it."""
    system = make_system(UNIT)
    least = ok_plan(solver.plan(START, GOAL, system=system, method=Method.SINGLE_STEP))
    monkeypatch.setattr(Nlp, "solve", _gives_up)
    free = ok_plan(solver.plan(START, GOAL, system=system, objective=Objective.MIN_TORQUE_SQUARED,
                               method=Method.SINGLE_STEP))  # fmt: skip
    top, low = max(free.peak_torque), max(least.peak_torque)
    assert low < top * (1.0 - 1e-3)  # the limit binds
    limit = 0.5 * (top + low)
    limits = Limits(torque=(limit, limit))
    result = solver.plan(START, GOAL, system=system, objective=Objective.MIN_TORQUE_SQUARED, limits=limits,
                         method=Method.SINGLE_STEP)  # fmt: skip
    monkeypatch.undo()
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    # within the nominal limit, not on the planner's 1e-6 tolerance
    assert max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2)))) <= limit
    assert plan.effort <= _scan(lambda p: p.effort, limits) * (1.0 + 1e-6)
    assert plan.effort > free.effort  # the limit costs effort


def test_the_rescue_of_min_time_is_the_shortest_step(monkeypatch: pytest.MonkeyPatch) -> None:
    """min_time (|τ| <= 1 N m): the rescue's duration is no longer than the shortest over the test's scan,
    each b4's shortest duration from its 10 s plan's peaks by the scaling τ ∝ 1/T² (docs/method.md
    fact 5): T* = 10 s · √(max_j peak_j / 1 N m)."""
    system = make_system(UNIT)
    monkeypatch.setattr(Nlp, "solve", _gives_up)
    result = solver.plan(START, GOAL, system=system, objective=Objective.MIN_TIME,
                         limits=Limits(torque=(1.0, 1.0)), method=Method.SINGLE_STEP)  # fmt: skip
    monkeypatch.undo()
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    shortest = _scan(lambda p: p.duration * np.sqrt(max(p.peak_torque)))
    assert plan.duration <= shortest * (1.0 + 1e-6)
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2)))) <= 1.0 + 1e-6


def _rescued(objective: Objective, limits: Limits, monkeypatch: pytest.MonkeyPatch) -> solver.PlanResult:
    """The request with IPOPT giving up (the rescue answers)."""
    monkeypatch.setattr(Nlp, "solve", _gives_up)
    result = solver.plan(START, GOAL, system=make_system(UNIT), objective=objective, limits=limits,
                         method=Method.SINGLE_STEP)  # fmt: skip
    monkeypatch.undo()
    return result


def test_the_rescue_keeps_a_limit_at_its_plain_optimum(monkeypatch: pytest.MonkeyPatch) -> None:
    """min_peak_torque under a torque limit 2e-6 above the least peak: the plain search's b4 (the least
    peak) keeps it, though none of the limit scan's points does (review of d062b53: it was refused)."""
    least = ok_plan(_rescued(Objective.MIN_PEAK_TORQUE, Limits(), monkeypatch))
    limit = 1.000002 * max(least.peak_torque)
    result = _rescued(Objective.MIN_PEAK_TORQUE, Limits(torque=(limit, limit)), monkeypatch)
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert max(float(np.max(np.abs(m.tau1))), float(np.max(np.abs(m.tau2)))) <= limit


def test_the_rescue_finds_a_narrow_window_of_a_rate_limit(monkeypatch: pytest.MonkeyPatch) -> None:
    """min ∫τ² under a joint-rate limit 3e-5 above the least peak rate of the test's scan (1001 b4):
    the b4 that keep it form a window narrower than the limit scan's spacing, which the search for the
    least excess finds; the plan keeps the limit on 20001 instants and its ∫τ² is no more than that of
    the scan's best b4 within the limit."""
    least_rate = _scan(lambda p: max(p.peak_joint_rate))
    limit = 1.00003 * least_rate
    limits = Limits(joint_rate=(limit, limit))
    result = _rescued(Objective.MIN_TORQUE_SQUARED, limits, monkeypatch)
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert max(float(np.max(np.abs(m.d_q1))), float(np.max(np.abs(m.d_q2)))) <= limit
    assert plan.effort <= _scan(lambda p: p.effort, limits) * (1.0 + 1e-6)


def test_a_q1_range_gets_the_rescue_where_the_quadrature_doubts_the_optimum() -> None:
    """min ∫τ² under q1 <= 1.05 rad (review of this session's commits): the q1 rows' optimum, which the
    quadrature check doubts (a torque spike near the singular elbow), went to the time-grid NLP, which
    answered b4 = 2.4027 near the interval's end with ∫τ² = 113; the bounded search keeps the q1 range
    too and answers b4 = 2.716 with 15.7, no more than the test's best scanned b4 within the range."""
    limits = Limits(q1=(-5.0, 1.05))
    result = solver.plan(START, GOAL, system=make_system(UNIT), objective=Objective.MIN_TORQUE_SQUARED,
                         limits=limits, method=Method.SINGLE_STEP)  # fmt: skip
    plan = ok_plan(result)
    assert result.solver.name == "bounded_scalar"
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 20001))
    assert float(np.max(m.theta1 - m.theta0)) <= 1.05 and float(np.min(m.theta1 - m.theta0)) >= -5.0
    assert plan.effort <= _scan(lambda p: p.effort, limits) * (1.0 + 1e-6)
