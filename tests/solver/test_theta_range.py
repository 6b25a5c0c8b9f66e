"""The exact single-step θ0_fin range (solver/theta_range.py) through solver.feasibility.

Each end is checked by the test's own code: 1e-8 rad inside it, a dense w grid (the quartic solved as a
4x4 system, tests/solver/independent.py) leaves a b4 interval whose midpoint the exact certificate
accepts; 1e-8 rad outside, the grid leaves no b4 at all, which proves that no step exists there (the
grid is a subset of the segment).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import AttitudeWindow, JointConfig, Limits, SingleStepProblem, resolve_endpoints
from solver.bounds import Interval
from solver.feasibility import single_step_range
from solver.joint_limits import XBand, x_band
from solver.theta_range import EndKind, _bisected, theta0_range_ends
from tests.paper_cases import CASES, TABLE1
from tests.solver.independent import TABLE1 as TABLE1_PARAMS
from tests.solver.independent import b4_interval_on_grid, reference_coefficients

REF = reference_coefficients(TABLE1_PARAMS)
#: The w grid of the test's own b4 scan (odd: it holds the segment's midpoint).
GRID = 400_001
#: How far inside / outside each end the scan looks [rad].
STEP = 1e-8


def _random_requests(n: int, seed: int) -> list[tuple[JointConfig, JointConfig]]:
    """Seeded random endpoints on the Table 1 system (q2 keeps its sign, away from 0 and π)."""
    rng = np.random.default_rng(seed)
    out: list[tuple[JointConfig, JointConfig]] = []
    while len(out) < n:
        sign = 1.0 if rng.random() < 0.5 else -1.0
        t1, d1 = float(rng.uniform(-2.0, 2.0)), float(rng.uniform(-2.5, 2.5))
        if abs(d1) < 0.2:
            continue
        start = JointConfig(float(rng.uniform(-1.0, 1.0)), t1, t1 + sign * float(rng.uniform(0.1, 3.0)))
        goal = JointConfig(0.0, t1 + d1, t1 + d1 + sign * float(rng.uniform(0.1, 3.0)))
        out.append((start, goal))
    return out


def _free_range(start: JointConfig, goal: JointConfig) -> Interval | None:
    report = solver.feasibility(TABLE1, start, goal, goal_attitude=AttitudeWindow.free())
    return report.single_step.theta0_final_range if report.single_step.feasible else None


def _assert_end(
    start: JointConfig, goal: JointConfig, end: float, direction: float, band: XBand | None = None
) -> None:
    """Inside ``end`` a b4 of the scan passes the exact certificate (its extremes of x within ``band``);
    outside, the scan finds none."""
    s, g = resolve_endpoints(TABLE1, start, goal)
    band = band if band is not None else XBand()
    problem = SingleStepProblem(TABLE1, s, g, band)
    edges = (band.lo, band.hi)
    inside = end - direction * STEP
    lo, hi = b4_interval_on_grid(REF, s, g.theta1, g.theta2, inside, n=GRID, band=edges)
    assert lo < hi, f"no b4 on the grid {STEP} rad inside the end {end}"
    cert = problem.certificate(0.5 * (lo + hi), inside)
    assert cert.satisfied and band.lo <= cert.x_min and cert.x_max <= band.hi
    lo, hi = b4_interval_on_grid(REF, s, g.theta1, g.theta2, end + direction * STEP, n=GRID, band=edges)
    assert lo > hi, f"b4 in [{lo}, {hi}] works {STEP} rad beyond the end {end}"


def test_example_a_matches_the_issue() -> None:
    # Issue #12: the exact range of example A, where the exact b4 interval shrinks to a point, is
    # [−19.066°, 29.187°] (computed independently; the LP with its margin gave [−19.04°, 29.16°]).
    rng = _free_range(*CASES["A"])
    assert rng is not None
    assert math.degrees(rng.lo) == pytest.approx(-19.066, abs=1e-3)
    assert math.degrees(rng.hi) == pytest.approx(29.187, abs=1e-3)


@pytest.mark.parametrize("name", ["A", "B"])
def test_paper_ends_are_exact(name: str) -> None:
    rng = _free_range(*CASES[name])
    assert rng is not None
    _assert_end(*CASES[name], rng.lo, -1.0)
    _assert_end(*CASES[name], rng.hi, 1.0)


@pytest.mark.parametrize("index", range(6))
def test_random_ends_are_exact(index: int) -> None:
    start, goal = _random_requests(6, seed=12)[index]
    rng = _free_range(start, goal)
    if rng is None:
        s, g = resolve_endpoints(TABLE1, start, goal)
        # No single step: the scan confirms at the goal's θ0 and across a sweep of θ0_fin.
        for theta in np.linspace(-3.0, 3.0, 61):
            lo, hi = b4_interval_on_grid(REF, s, g.theta1, g.theta2, float(theta), n=4001)
            assert lo > hi
        return
    _assert_end(start, goal, rng.lo, -1.0)
    _assert_end(start, goal, rng.hi, 1.0)


def test_ends_are_the_strip_in_closed_form() -> None:
    # The ends are where x(h/2), which b4 leaves alone, reaches ±1 (solver/theta_range.py): closed
    # form, each confirmed by the exact certificate, no bisection.
    for name in ("A", "B"):
        s, g = resolve_endpoints(TABLE1, *CASES[name])
        lp = single_step_range(TABLE1, s, g, AttitudeWindow.free(), solver.SolverSettings())
        assert lp.theta0_final_range is not None
        ends = theta0_range_ends(SingleStepProblem(TABLE1, s, g), lp.theta0_final_range)
        assert [e.kind for e in ends] == [EndKind.STRIP, EndKind.STRIP]


@pytest.mark.parametrize("name", ["A", "B"])
def test_bisection_fallback_agrees_with_the_closed_form(name: str) -> None:
    # The fallback (bisection on the exact b4 interval, from the LP's inner end) finds the same ends.
    s, g = resolve_endpoints(TABLE1, *CASES[name])
    problem = SingleStepProblem(TABLE1, s, g)
    lp = single_step_range(TABLE1, s, g, AttitudeWindow.free(), solver.SolverSettings())
    assert lp.theta0_final_range is not None
    inner = Interval(lp.theta0_final_range.lo + 1e-3, lp.theta0_final_range.hi - 1e-3)
    lo, hi = theta0_range_ends(problem, inner)
    bis_lo, bis_hi = _bisected(problem, inner.lo, None, -1.0), _bisected(problem, inner.hi, None, 1.0)
    assert bis_lo.kind is EndKind.BISECTION and bis_hi.kind is EndKind.BISECTION
    assert bis_lo.theta0_final == pytest.approx(lo.theta0_final, abs=1e-10)
    assert bis_hi.theta0_final == pytest.approx(hi.theta0_final, abs=1e-10)


@pytest.mark.parametrize(
    ("name", "limits"),
    [
        ("A", Limits(q2=(math.radians(20.0), math.radians(100.0)))),
        ("A", Limits(q2=(math.radians(25.0), math.radians(120.0)), keep_out_radius=1.2)),
        ("B", Limits(q2=(math.radians(-175.0), math.radians(-5.0)))),
    ],
)
def test_ends_with_joint_ranges_are_exact(name: str, limits: Limits) -> None:
    # The band of the q2 range and the keep-out disc (docs/method.md fact 8) narrows the strip (the
    # second case: the disc, x >= −0.28, binds rather than cos 120° = −0.5).
    s, g = resolve_endpoints(TABLE1, *CASES[name])
    band = x_band(TABLE1, limits)
    problem = SingleStepProblem(TABLE1, s, g, band)
    plain = _free_range(*CASES[name])
    assert plain is not None
    lo, hi = theta0_range_ends(problem, plain)
    assert plain.lo <= lo.theta0_final < hi.theta0_final <= plain.hi
    assert (lo.kind, hi.kind) == (EndKind.STRIP, EndKind.STRIP)
    _assert_end(*CASES[name], lo.theta0_final, -1.0, band)
    _assert_end(*CASES[name], hi.theta0_final, 1.0, band)


def test_window_clips_the_exact_range() -> None:
    exact = _free_range(*CASES["A"])
    assert exact is not None
    inside = AttitudeWindow(math.radians(5.0), math.radians(8.0))
    report = solver.feasibility(TABLE1, *CASES["A"], goal_attitude=inside)
    assert report.single_step.theta0_final_range == Interval(inside.lo, inside.hi)
    # A window across the upper end: the range runs from the window's edge to the exact end.
    across = AttitudeWindow(math.radians(20.0), math.radians(40.0))
    report = solver.feasibility(TABLE1, *CASES["A"], goal_attitude=across)
    rng = report.single_step.theta0_final_range
    assert rng is not None
    assert rng.lo == across.lo
    assert rng.hi == pytest.approx(exact.hi, abs=1e-12)


def test_fixed_goal_reports_the_exact_range() -> None:
    # θ0_fin fixed: the report's range is the exact one too, and a goal just beyond it is refused with it.
    exact = _free_range(*CASES["A"])
    assert exact is not None
    start, goal = CASES["A"]
    report = solver.feasibility(TABLE1, start, goal)
    assert report.single_step.theta0_final_range == exact
    beyond = JointConfig(exact.hi + 1e-7, goal.theta1, goal.theta2)
    refused = solver.feasibility(TABLE1, start, beyond)
    assert not refused.single_step.feasible
    assert refused.single_step.theta0_final_range == exact


def test_free_attitude_plan_lies_in_the_exact_range() -> None:
    exact = _free_range(*CASES["A"])
    assert exact is not None
    result = solver.plan(*CASES["A"], goal_attitude=AttitudeWindow.free())
    assert result.success and result.plan is not None
    assert exact.lo <= result.plan.theta0_final <= exact.hi


def test_degenerate_and_singular_endpoints_unchanged() -> None:
    # Example C holds q2 at 0: one θ0_fin only, the locked one; a singular start has no range.
    report = solver.feasibility(TABLE1, *CASES["C"], goal_attitude=AttitudeWindow.free())
    rng = report.single_step.theta0_final_range
    assert rng is not None and rng.lo == rng.hi
    start = JointConfig(0.0, 0.0, 0.0)
    goal = JointConfig(0.0, math.radians(40.0), math.radians(100.0))
    report = solver.feasibility(TABLE1, start, goal, goal_attitude=AttitudeWindow.free())
    assert report.single_step.theta0_final_range is None
