"""A q1 range in the active-set NLP (solver/q1_slots.py): rows at q1's extremes, the goal's q1 a bound on
θ0_fin, the start's scans aware of the range, and the time-grid NLP when that optimum fails.

References: the core's motion (q1 = θ1 − θ0 of ``Segment.evaluate``) at 20001 instants, and the time-grid
NLP the q1 plans took before (``optimise_single_step(..., time_grid=True)``), run on the same requests.
"""

from __future__ import annotations

import functools
import math
from typing import Any

import numpy as np
import pytest

import solver
import solver.optimise
import solver.planner
from solver import AttitudeWindow, JointConfig, Limits, Method, Objective, PlanResult, SingleStepProblem
from solver.joint_limits import path_q1
from solver.nlp_step import q1_window
from solver.objectives import criterion
from solver.polynomial import quintic
from solver.q1_slots import Q1_TOL, Q1Pencil, Q1Slots, goal_bounds
from solver.step_slots import SLOT_TOL
from tests.paper_cases import CASES, TABLE1
from tests.solver.step_requests import random_steps

r = math.radians
DENSE = 20001
MARGIN = solver.SolverSettings().margin
WINDOW_A = AttitudeWindow(r(-10.0), r(10.0))
Q1_A = (r(-65.0), r(90.0))


def _q1(result: PlanResult) -> np.ndarray:
    assert result.plan is not None, result.message
    trajectory = result.plan.trajectory
    m = trajectory.evaluate(np.linspace(0.0, trajectory.duration, DENSE))
    return np.asarray(m.theta1 - m.theta0)


def _cost(result: PlanResult, objective: Objective) -> float:
    assert result.plan is not None, result.message
    return criterion(objective).dense_cost(result.plan.trajectory, Limits())


ORIGINAL = solver.optimise.optimise_single_step


class TimeGrid:
    """A context in which solver.plan's single steps take the time-grid NLP (the q1 plans' before)."""

    def __init__(self) -> None:
        self.patch = pytest.MonkeyPatch()

    def __enter__(self) -> None:
        forced = functools.partial(ORIGINAL, time_grid=True)
        self.patch.setattr(solver.planner, "optimise_single_step", forced)

    def __exit__(self, *exc: object) -> None:
        self.patch.undo()


@pytest.fixture
def time_grid() -> TimeGrid:
    """:class:`TimeGrid`."""
    return TimeGrid()


@pytest.fixture
def fallbacks(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """Counts the single steps that fell back to the time-grid NLP."""
    seen: list[int] = []

    def counting(*args: Any, **kwargs: Any) -> Any:
        if kwargs.get("time_grid"):
            seen.append(1)
        return ORIGINAL(*args, **kwargs)

    monkeypatch.setattr(solver.optimise, "optimise_single_step", counting)
    monkeypatch.setattr(solver.planner, "optimise_single_step", counting)
    return seen


def test_path_q1_is_the_motions_q1() -> None:
    result = solver.plan(*CASES["A"], method=Method.SINGLE_STEP)
    assert result.plan is not None
    seg = result.plan.trajectory.segments[0]
    assert isinstance(seg, solver.segments.QuarticSegment)
    t = np.linspace(0.0, seg.duration, 2001)
    omega = seg.path.h * quintic(t / seg.duration)[0]
    assert np.max(np.abs(path_q1(seg.k, seg.sigma, seg.path, omega) - seg.evaluate(t).q1)) < 1e-12


def test_q1_pencil_is_each_steps_q1() -> None:
    # u and x are affine in (b4, θ0_fin): the pencil's q1 of many steps is each step's own
    problem = SingleStepProblem(TABLE1, *CASES["A"])
    base, along_b4, along_theta = (problem.path(b, t) for b, t in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0)))
    window = (r(-75.0), r(85.0))
    pencil = Q1Pencil(problem.k, problem.sigma, base, (along_b4, along_theta), window)
    points = np.asarray([[-15.0, 0.0], [3.0, r(10.0)], [-30.0, r(-5.0)]])
    excess = pencil.excess(points)
    xi = np.linspace(0.0, 1.0, 41)
    for (b4, theta), got in zip(points, excess, strict=True):
        path = problem.path(float(b4), float(theta))
        q1 = path_q1(problem.k, problem.sigma, path, path.h * xi)
        want = max(window[0] - float(np.min(q1)), float(np.max(q1)) - window[1]) - Q1_TOL
        assert got == pytest.approx(want, abs=1e-12)


def test_goal_bounds_are_the_goal_q1_window() -> None:
    lo, hi = goal_bounds(r(-60.0), (r(-65.0), r(90.0)))
    assert (lo, hi) == pytest.approx((r(-150.0), r(5.0)), abs=1e-15)


def test_example_a_window_with_q1_takes_the_active_set_and_beats_the_time_grid(
    fallbacks: list[int], time_grid: TimeGrid
) -> None:
    # the bench's row: the goal's q1 = -60° − θ0_fin binds, θ0_fin <= 5° less the margin
    fast = solver.plan(*CASES["A"], goal_attitude=WINDOW_A, limits=Limits(q1=Q1_A))
    assert fast.status is solver.PlanStatus.OK and not fallbacks
    q1 = _q1(fast)
    assert Q1_A[0] <= q1.min() and q1.max() <= Q1_A[1]
    assert fast.plan is not None and fast.plan.margins.q1 == pytest.approx(MARGIN, abs=1e-9)
    assert fast.plan.goal.theta0 == pytest.approx(r(5.0) - MARGIN, abs=1e-9)
    with time_grid:
        old = solver.plan(*CASES["A"], goal_attitude=WINDOW_A, limits=Limits(q1=Q1_A))
    peak = _cost(fast, Objective.MIN_PEAK_TORQUE)
    assert peak <= _cost(old, Objective.MIN_PEAK_TORQUE) * (1.0 + 1e-9)
    # the scan starts on the goal's bound (a point on it is inside the window): one solve, about as
    # many iterations as without the range (5), where the time grid takes 18
    free = solver.plan(*CASES["A"], goal_attitude=WINDOW_A)
    assert fast.solver.iterations <= free.solver.iterations + 1 < old.solver.iterations


def _dips(n: int, objective: Objective) -> list[tuple[JointConfig, JointConfig, tuple[float, float]]]:
    """Random requests whose step (for ``objective``) has a q1 that dips below both ends (or rises
    above) by more than 0.1°, each with a q1 range cutting the dip in half."""
    out = []
    for start, goal in random_steps(60, seed=11):
        free = solver.plan(start, goal, method=Method.SINGLE_STEP, objective=objective)
        if free.plan is None:
            continue
        q1 = _q1(free)
        ends = (start.theta1 - start.theta0, goal.theta1 - goal.theta0)
        lo, hi = min(ends) - 0.5, max(ends) + 0.5
        if q1.min() < min(ends) - r(0.1):
            lo = 0.5 * (float(q1.min()) + min(ends))
        elif q1.max() > max(ends) + r(0.1):
            hi = 0.5 * (float(q1.max()) + max(ends))
        else:
            continue
        out.append((start, goal, (lo, hi)))
        if len(out) == n:
            break
    return out


@pytest.mark.parametrize("objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TORQUE_SQUARED])
def test_binding_interior_q1_is_kept_densely_and_as_well_as_the_time_grid_keeps_it(
    objective: Objective, fallbacks: list[int], time_grid: TimeGrid
) -> None:
    # the rows at q1's extremes keep the margin exactly; the time-grid NLP may enter it between its
    # nodes, so it is compared with the fast NLP given the q1 window the time-grid plan kept (to the
    # active set's peak tolerance, as in tests/solver/test_step_slots.py)
    requests = _dips(4, objective)
    assert len(requests) == 4
    for start, goal, q1_range in requests:
        fast = solver.plan(
            start, goal, method=Method.SINGLE_STEP, objective=objective, limits=Limits(q1=q1_range)
        )
        q1 = _q1(fast)
        lo, hi = q1_window(SingleStepProblem(TABLE1, start, goal), q1_range, MARGIN, goal_fixed=True)
        assert lo - 1e-8 <= q1.min() and q1.max() <= hi + 1e-8  # the margin inside the range (capped)
        free = solver.plan(start, goal, method=Method.SINGLE_STEP, objective=objective)
        assert _cost(fast, objective) > _cost(free, objective) * (1.0 + 1e-6)  # it binds
        with time_grid:
            old = solver.plan(
                start, goal, method=Method.SINGLE_STEP, objective=objective, limits=Limits(q1=q1_range)
            )
        kept = _q1(old)
        same = (min(q1_range[0], float(kept.min()) - MARGIN), max(q1_range[1], float(kept.max()) + MARGIN))
        fair = solver.plan(
            start, goal, method=Method.SINGLE_STEP, objective=objective, limits=Limits(q1=same)
        )
        assert _cost(fair, objective) <= _cost(old, objective) * (1.0 + SLOT_TOL)
    assert not fallbacks


def test_a_fast_optimum_that_breaks_q1_falls_back_to_the_time_grid(
    monkeypatch: pytest.MonkeyPatch, fallbacks: list[int]
) -> None:
    # rows that never see q1's dip (slots on the coarse grid, never moved): the optimum breaks the
    # range, the planner's q1 check sees it, and the time-grid NLP answers with a plan that keeps it
    start, goal, q1_range = _dips(1, Objective.MIN_PEAK_TORQUE)[0]

    def blind(self: Q1Slots, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.asarray([0.02, 0.04]), np.zeros(4)

    monkeypatch.setattr(Q1Slots, "at", blind)
    monkeypatch.setattr(Q1Slots, "missed", lambda self, z, slots: False)
    monkeypatch.setattr("solver.step_slots.Q1Slots", Q1Slots)
    result = solver.plan(start, goal, method=Method.SINGLE_STEP, limits=Limits(q1=q1_range))
    assert fallbacks == [1]
    q1 = _q1(result)
    assert q1_range[0] - 1e-9 <= q1.min() and q1.max() <= q1_range[1] + 1e-9
