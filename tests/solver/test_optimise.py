"""The optimiser against dense scans of b4 evaluated by the core (issue 3, "What must be shown").

Reference: for each example, the best of >= 2000 values of b4 spread over the exactly feasible interval
(every value checked with the exact certificate), each evaluated by the core's own sampling on a
2001-point grid; the optimiser must come within 0.5% of it, and beat the paper's hand-picked b4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest

import solver
from solver import Limits, Objective, SingleStepProblem, resolve_endpoints
from solver.optimise import solver_builds
from solver.segments import Trajectory
from tests.paper_cases import CASES, PAPER_B4, TABLE1

DURATION = 10.0


@dataclass(frozen=True)
class Scan:
    b4: np.ndarray
    peak: np.ndarray  # max over joints of peak |τ| [N m] at T = 10 s
    effort: np.ndarray  # ∫ τ1² + τ2² dt at T = 10 s


def _scan(name: str, n: int = 2000) -> Scan:
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    prob = SingleStepProblem(TABLE1, start, goal)
    # Bracket the feasible interval with the exact certificate (bisection from a feasible point).
    inside = PAPER_B4[name]
    assert prob.certificate(inside, goal.theta0).satisfied

    def edge(direction: float) -> float:
        step = 1.0
        while prob.certificate(inside + direction * step, goal.theta0).satisfied:
            step *= 2.0
        lo, hi = 0.0, step
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            if prob.certificate(inside + direction * mid, goal.theta0).satisfied:
                lo = mid
            else:
                hi = mid
        return inside + direction * lo

    b4s = np.linspace(edge(-1.0), edge(1.0), n + 2)[1:-1]
    peaks, efforts = [], []
    for b4 in b4s:
        assert prob.certificate(float(b4), goal.theta0).satisfied
        traj = Trajectory((prob.segment(float(b4), goal.theta0, DURATION),))
        tau, _ = traj.peaks()
        peaks.append(max(tau))
        efforts.append(traj.effort())
    return Scan(b4s, np.array(peaks), np.array(efforts))


@pytest.fixture(scope="module")
def scans() -> dict[str, Scan]:
    return {name: _scan(name) for name in ("A", "B")}


@pytest.mark.parametrize("name", ["A", "B"])
def test_min_peak_torque_matches_dense_scan(name: str, scans: dict[str, Scan]) -> None:
    result = solver.plan(*CASES[name], objective=Objective.MIN_PEAK_TORQUE, duration=DURATION)
    assert result.success, result.message
    assert result.plan is not None
    peak = max(result.plan.peak_torque)
    best = float(scans[name].peak.min())
    assert peak <= best * 1.005
    paper = solver.plan(*CASES[name], objective=Objective.FIXED_B4, b4=PAPER_B4[name])
    assert paper.plan is not None
    assert peak < max(paper.plan.peak_torque)
    assert result.solver.name == "ipopt"


@pytest.mark.parametrize("name", ["A", "B"])
def test_min_torque_squared_matches_dense_scan(name: str, scans: dict[str, Scan]) -> None:
    result = solver.plan(*CASES[name], objective=Objective.MIN_TORQUE_SQUARED, duration=DURATION)
    assert result.success, result.message
    assert result.plan is not None
    best = float(scans[name].effort.min())
    assert result.plan.effort <= best * 1.005
    paper = solver.plan(*CASES[name], objective=Objective.FIXED_B4, b4=PAPER_B4[name])
    assert paper.plan is not None
    assert result.plan.effort < paper.plan.effort


@pytest.mark.parametrize("name", ["A", "B"])
def test_min_time_matches_scan_and_touches_the_limit(name: str, scans: dict[str, Scan]) -> None:
    limit = (1.0, 1.0)
    result = solver.plan(*CASES[name], objective=Objective.MIN_TIME, limits=Limits(torque=limit))
    assert result.success, result.message
    assert result.plan is not None
    # Torques scale as 1/T² (docs/method.md fact 5): the shortest duration of each scanned path.
    best_t = float((DURATION * np.sqrt(scans[name].peak / 1.0)).min())
    assert abs(result.plan.duration - best_t) <= 0.005 * best_t
    assert abs(max(result.plan.peak_torque) - 1.0) <= 0.005


def test_min_time_with_rate_limits() -> None:
    """A rate limit tighter than the torque limit sets the duration: peak rate == limit."""
    torque_only = solver.plan(*CASES["A"], objective=Objective.MIN_TIME, limits=Limits(torque=(1.0, 1.0)))
    assert torque_only.plan is not None
    rate = 0.5 * max(torque_only.plan.peak_joint_rate)
    result = solver.plan(
        *CASES["A"], objective=Objective.MIN_TIME, limits=Limits(torque=(1.0, 1.0), joint_rate=(rate, rate))
    )
    assert result.success, result.message
    assert result.plan is not None
    assert result.plan.duration > torque_only.plan.duration
    assert max(result.plan.peak_joint_rate) == pytest.approx(rate, rel=5e-3)
    assert max(result.plan.peak_torque) <= 1.0 + 1e-6


def test_torque_limit_breached_by_every_plan_is_reported() -> None:
    result = solver.plan(*CASES["A"], objective=Objective.MIN_PEAK_TORQUE, limits=Limits(torque=(0.01, 0.01)))
    assert result.status is solver.PlanStatus.LIMITS_INFEASIBLE
    assert not result.success
    assert result.plan is None


def test_solvers_are_built_once_per_structure() -> None:
    solver.plan(*CASES["A"])
    solver.plan(*CASES["B"])
    before = solver_builds()
    for name in ("A", "B", "A"):
        assert solver.plan(*CASES[name]).success
    assert solver_builds() == before


def test_fixed_b4_is_the_papers_mode() -> None:
    result = solver.plan(*CASES["A"], objective=Objective.FIXED_B4, b4=-15.0)
    direct = solver.plan_single_step(TABLE1, *CASES["A"], b4=-15.0)
    assert result.plan is not None and direct.plan is not None
    assert result.plan.coefficients == pytest.approx(direct.plan.coefficients, rel=1e-12)
    assert math.isclose(result.plan.theta0_final, 0.0, abs_tol=1e-12)
