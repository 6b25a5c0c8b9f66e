"""solver.feasibility's cycle report with joint limits: the count and the largest rotation per cycle over
the x band (docs/method.md facts 7 and 8), the same as the planner's."""

from __future__ import annotations

import math

import pytest

import solver
from solver import System
from solver.feasibility import Verdict
from tests.solver.independent import TABLE1, deg, reference_coefficients
from tests.solver.test_cycles import START_A, goal_a
from tests.solver.test_cycles_limits import BANDS, band_least

SYS = System.table1()
REF = reference_coefficients(TABLE1)


@pytest.mark.parametrize("which", list(BANDS))
@pytest.mark.parametrize("theta0_deg", [120.0, 180.0, 300.0])
def test_feasibility_reports_the_band_count_and_rotation(which: str, theta0_deg: float) -> None:
    """Beyond the limit-aware bounds the verdict is multi_step with the band formula's count and the
    largest rotation per cycle (2 α3/α0)(x_hi − x_lo)·180°; the planner uses that count."""
    limits, band = BANDS[which]
    goal = goal_a(theta0_deg)
    report = solver.feasibility(SYS, START_A, goal, limits=limits)
    assert report.verdict is Verdict.MULTI_STEP
    assert report.cycles is not None and report.cycles.feasible
    assert report.cycles.cycles == band_least(START_A, goal, *band, math.pi)
    per_cycle = 2.0 * REF.alpha3 / REF.alpha0 * (band[1] - band[0]) * math.pi
    assert report.cycles.per_cycle == pytest.approx(per_cycle, rel=1e-12)
    plan = solver.plan(START_A, goal, limits=limits, samples=11).plan
    assert plan is not None and plan.cycles == report.cycles.cycles


def test_feasibility_window_aims_at_the_band_middle() -> None:
    """A θ0_fin window beyond the limit-aware bounds: the cycle report aims at the window's point nearest
    the middle of those bounds, and counts over the band."""
    limits, band = BANDS["q2 [20°, 100°]"]
    window = solver.AttitudeWindow(deg(200.0), deg(250.0))
    report = solver.feasibility(SYS, START_A, goal_a(0.0), goal_attitude=window, limits=limits)
    assert report.cycles is not None and report.cycles.target == pytest.approx(deg(200.0), abs=1e-12)
    assert report.cycles.cycles == band_least(START_A, goal_a(200.0), *band, math.pi)
