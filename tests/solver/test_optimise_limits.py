"""Joint ranges in the single-step NLPs (issue 12): the paper family and the (n, k) families plan
steps that keep a q2 range and a q1 range, through ``solver.plan``.

Every plan is checked by this file's own code: q2 = θ2 − θ1 and q1 = θ1 − θ0 at 20001 instants
(tolerance 1e-9, the issue's), and θ0 once more from an independent quadrature of the momentum
equation (tests/solver/independent.py), so q1 does not rest on the core's θ0 alone. A range binds
when the same request without it breaks it (asserted in each test).

Example A (Table 1; joint form in docs/method.md): with θ0_fin = 0 the paper family cannot keep
q2 <= 100°: a brute-force scan of b4 below (exact certificate, 8001 values) finds q2 >= 102.1° for
every flyable b4, so its tests use [20°, 105°]; the (8, 4) family and a θ0_fin window reach 100°.
"""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

import solver
from solver import AttitudeWindow, Limits, Method, Objective, PlanResult, PlanStatus, SingleStepProblem
from solver.nlp_step import edge_flags, x_window
from solver.segments import Trajectory
from tests.paper_cases import CASES, TABLE1
from tests.solver.independent import TABLE1 as TABLE1_PARAMS
from tests.solver.independent import integrate_base_quadrature, reference_coefficients

r = math.radians
DENSE = 20001
TOL = 1e-9
REF = reference_coefficients(TABLE1_PARAMS)
#: Example A's goal q2 is 90°, so [20°, 90°] puts the goal on the range's end.
Q2_PAPER = (r(20.0), r(105.0))
Q2_ISSUE = (r(20.0), r(100.0))
WINDOW = AttitudeWindow(r(-10.0), r(10.0))


def _ranges(trajectory: Trajectory) -> tuple[float, float, float, float]:
    """(min q1, max q1, min q2, max q2) [rad] at DENSE instants, and θ0 confirmed independently."""
    t = np.linspace(0.0, trajectory.duration, DENSE)
    m = trajectory.evaluate(t)
    q1, q2 = m.theta1 - m.theta0, m.theta2 - m.theta1
    times, theta0 = integrate_base_quadrature(REF, trajectory, float(m.theta0[0]))
    at = trajectory.evaluate(times)
    assert np.max(np.abs(at.theta0 - theta0)) < 1e-7  # the core's θ0 is the momentum equation's
    q1_indep = at.theta1 - theta0
    lo, hi = (
        min(float(np.min(q1)), float(np.min(q1_indep)) + 1e-7),
        max(float(np.max(q1)), float(np.max(q1_indep)) - 1e-7),
    )
    return lo, hi, float(np.min(q2)), float(np.max(q2))


def _plan(case: str, **kwargs: object) -> PlanResult:
    return solver.plan(*CASES[case], method=Method.SINGLE_STEP, **kwargs)  # type: ignore[arg-type]


def _keeps(result: PlanResult, limits: Limits) -> tuple[float, float, float, float]:
    assert result.status is PlanStatus.OK, result.message
    assert result.plan is not None and result.plan.margins is not None
    q1_lo, q1_hi, q2_lo, q2_hi = _ranges(result.plan.trajectory)
    if limits.q2 is not None:
        assert limits.q2[0] - TOL <= q2_lo and q2_hi <= limits.q2[1] + TOL, (q2_lo, q2_hi)
    if limits.q1 is not None:
        assert limits.q1[0] - TOL <= q1_lo and q1_hi <= limits.q1[1] + TOL, (q1_lo, q1_hi)
    return q1_lo, q1_hi, q2_lo, q2_hi


FAMILY_8_4: dict[str, object] = {"u_degree": 8, "w_extra": 4}
CASES_Q2 = [
    ("min_peak_torque", {"objective": Objective.MIN_PEAK_TORQUE}, Q2_PAPER, None),
    ("min_torque_squared", {"objective": Objective.MIN_TORQUE_SQUARED}, Q2_PAPER, None),
    ("min_time", {"objective": Objective.MIN_TIME}, Q2_PAPER, (5.0, 5.0)),
    ("window", {"goal_attitude": WINDOW}, (r(20.0), r(90.0)), None),
    ("family_8_4", FAMILY_8_4, Q2_ISSUE, None),
    (
        "family_8_4_sq",
        {"u_degree": 8, "w_extra": 4, "objective": Objective.MIN_TORQUE_SQUARED},
        Q2_ISSUE,
        None,
    ),
]


@pytest.mark.parametrize(("name", "kwargs", "q2", "torque"), CASES_Q2, ids=[c[0] for c in CASES_Q2])
def test_binding_q2_range_is_kept(
    name: str, kwargs: dict[str, object], q2: tuple[float, float], torque: tuple[float, float] | None
) -> None:
    free = _plan("A", limits=Limits(torque=torque), **kwargs)
    assert free.plan is not None
    assert _ranges(free.plan.trajectory)[3] > q2[1] + 1e-3  # without the range the plan breaks it
    limits = Limits(torque=torque, q2=q2)
    result = _plan("A", limits=limits, **kwargs)
    _, _, _, q2_hi = _keeps(result, limits)
    assert q2_hi > q2[1] - r(0.5)  # it binds: the plan goes up to the range's end
    assert result.plan is not None and result.plan.margins is not None
    assert result.plan.margins.q2 is not None and result.plan.margins.q2 >= -TOL
    if torque is not None:
        assert max(result.plan.peak_torque) <= torque[0] * (1.0 + 1e-6)


def test_paper_family_cannot_keep_q2_below_100_deg_and_says_by_how_much() -> None:
    problem = SingleStepProblem(TABLE1, *CASES["A"])
    best = math.inf
    for b4 in np.linspace(-45.0, 25.0, 8001):  # the whole flyable b4 range is [-42.9, 21.7]
        cert = problem.certificate(float(b4), 0.0)
        if cert.satisfied:
            best = min(best, math.degrees(math.acos(max(-1.0, cert.x_min))))
    assert 102.0 < best < 102.2
    result = _plan("A", limits=Limits(q2=Q2_ISSUE))
    assert result.status is PlanStatus.LIMITS_INFEASIBLE
    miss = re.search(r"q2 leaves its range \[20°, 100°\] by ([0-9.e-]+)°", result.message)
    assert miss is not None, result.message
    assert best - 100.0 - 0.05 <= float(miss.group(1)) <= best - 100.0 + 0.05
    # through auto, the three-step manoeuvre may still answer, but never a step that breaks the range
    auto = solver.plan(*CASES["A"], limits=Limits(q2=Q2_ISSUE))
    if auto.success:
        _keeps(auto, Limits(q2=Q2_ISSUE))


def test_binding_interior_q1_range_is_kept_densely() -> None:
    # example B's min ∫τ² step dips below its start's q1 = 50° (to 49.994°): a range from 49.999° binds
    free = _plan("B", objective=Objective.MIN_TORQUE_SQUARED)
    assert free.plan is not None
    assert _ranges(free.plan.trajectory)[0] < r(49.999) - 1e-5
    for lo in (49.999, 50.0):  # 50°: the start lies on the range's end
        limits = Limits(q1=(r(lo), r(85.0)))
        _keeps(_plan("B", objective=Objective.MIN_TORQUE_SQUARED, limits=limits), limits)


@pytest.mark.parametrize(
    ("objective", "q1_lo_deg"), [(Objective.MIN_PEAK_TORQUE, -65.0), (Objective.MIN_TORQUE_SQUARED, -61.0)]
)
def test_binding_q1_range_with_a_window(objective: Objective, q1_lo_deg: float) -> None:
    # example A with θ0_fin in [-10°, 10°]: today's plans end at q1 = -60° − θ0_fin, -70° for
    # min_peak_torque and -61.6° for min ∫τ²; a range a little above that binds
    free = _plan("A", objective=objective, goal_attitude=WINDOW)
    assert free.plan is not None
    assert _ranges(free.plan.trajectory)[0] < r(q1_lo_deg) - 1e-3
    limits = Limits(q1=(r(q1_lo_deg), r(90.0)))
    q1_lo, _, _, _ = _keeps(_plan("A", objective=objective, goal_attitude=WINDOW, limits=limits), limits)
    assert q1_lo < r(q1_lo_deg + 0.5)  # the paper family's optimum moves onto the range's end
    # a richer family keeps it too (its optimum may lie elsewhere in the window)
    rich = {"u_degree": 6, "w_extra": 2}
    _keeps(_plan("A", objective=objective, goal_attitude=WINDOW, limits=limits, **rich), limits)


def test_impossible_q1_range_is_refused_naming_q1_and_the_miss() -> None:
    # θ0_fin >= 5° gives q1 = -60° − θ0_fin <= -65° at the goal: a range from -62° misses by >= 3°
    limits = Limits(q1=(r(-62.0), r(90.0)))
    window = AttitudeWindow(r(5.0), r(10.0))
    for method in (Method.SINGLE_STEP, Method.AUTO):
        result = solver.plan(*CASES["A"], goal_attitude=window, limits=limits, method=method)
        assert result.status is PlanStatus.LIMITS_INFEASIBLE
        miss = re.search(r"q1 leaves its range \[-62°, 90°\] by ([0-9.e-]+)°", result.message)
        assert miss is not None, result.message
        assert float(miss.group(1)) >= 3.0 - 1e-6


def test_ranges_that_never_bind_leave_the_optimum() -> None:
    # wide ranges add rows that are never active: the optimum stays where it is without them (the
    # bounds below are the time-grid NLP's, 2e-4 in b4 and 1e-5 in the peak; the active set's q1 rows
    # are closer, tests/solver/test_q1_slots.py)
    free = _plan("A")
    wide = _plan("A", limits=Limits(q1=(r(-170.0), r(170.0)), q2=(r(1.0), r(179.0))))
    assert free.plan is not None and wide.plan is not None
    assert free.plan.b4 is not None and wide.plan.b4 is not None
    assert abs(wide.plan.b4 - free.plan.b4) <= 2e-4 * max(1.0, abs(free.plan.b4))
    peak, wide_peak = max(free.plan.peak_torque), max(wide.plan.peak_torque)
    assert peak * (1.0 - 1e-9) <= wide_peak <= peak * (1.0 + 1e-5)


REFINE_CASES = [
    ("q2", "A", Limits(q2=Q2_ISSUE), None),
    ("q1_end", "A", Limits(q1=(r(-48.0), r(90.0))), AttitudeWindow(r(-30.0), r(10.0))),
    ("q1_start_on_end", "B", Limits(q1=(r(50.0), r(85.0))), None),
]


@pytest.mark.parametrize(("name", "case", "limits", "window"), REFINE_CASES, ids=[c[0] for c in REFINE_CASES])
def test_refinement_keeps_the_ranges(
    name: str, case: str, limits: Limits, window: AttitudeWindow | None
) -> None:
    # the collocation refinement (min ∫τ², refine=True) with the ranges at its nodes and midpoints;
    # the planner's dense check judges the refined plan
    free = solver.plan(
        *CASES[case], objective=Objective.MIN_TORQUE_SQUARED, refine=True, goal_attitude=window
    )
    assert free.plan is not None and free.refinement is not None and free.refinement.converged
    result = solver.plan(
        *CASES[case], objective=Objective.MIN_TORQUE_SQUARED, refine=True, goal_attitude=window, limits=limits
    )
    assert result.refinement is not None and result.refinement.converged, result.refinement
    assert result.plan is not None
    assert result.plan.trajectory.segments[0].kind.value == "collocation"
    q1_lo, _, _, q2_hi = _keeps(result, limits)
    f1_lo, _, _, f2_hi = _ranges(free.plan.trajectory)
    if limits.q2 is not None:  # binding: the free refinement breaks it, the limited one touches it
        assert f2_hi > limits.q2[1] + r(1.0) and q2_hi > limits.q2[1] - r(0.01)
    if limits.q1 is not None and name == "q1_end":
        assert f1_lo < limits.q1[0] - r(1.0) and q1_lo < limits.q1[0] + r(0.01)


#: Example A's arm with q2 = 60° at both ends: its unlimited steps fold the elbow to 150° in between
#: (the end effector comes to 0.52 m of the base CM), while the ends keep 1.73 m.
FOLD = (solver.JointConfig(r(-50.0), r(30.0), r(90.0)), solver.JointConfig(0.0, r(-60.0), r(0.0)))


def _closest(trajectory: Trajectory) -> float:
    """The least distance [m] of the elbow and the end effector from the base CM (the shoulder, a = 0)
    at DENSE instants: |L1 e^{iθ1}| = L1 and |L1 e^{iθ1} + L2 e^{iθ2}| with L1 = L2 = 1 m (Table 1)."""
    m = trajectory.evaluate(np.linspace(0.0, trajectory.duration, DENSE))
    x = np.cos(m.theta1) + np.cos(m.theta2)
    y = np.sin(m.theta1) + np.sin(m.theta2)
    return min(1.0, float(np.min(np.hypot(x, y))))


def test_binding_keep_out_disc() -> None:
    radius = 0.99
    rich = {"u_degree": 8, "w_extra": 4}
    free = solver.plan(*FOLD, method=Method.SINGLE_STEP, **rich)  # type: ignore[arg-type]
    assert free.plan is not None and _closest(free.plan.trajectory) < 0.7
    limits = Limits(keep_out_radius=radius)
    kept = solver.plan(*FOLD, method=Method.SINGLE_STEP, limits=limits, **rich)  # type: ignore[arg-type]
    assert kept.status is PlanStatus.OK, kept.message
    assert kept.plan is not None
    assert radius - TOL <= _closest(kept.plan.trajectory) < radius + 0.01
    # the paper family cannot: refused, naming the disc and how far its best attempt came inside
    paper = solver.plan(*FOLD, method=Method.SINGLE_STEP, limits=limits)
    assert paper.status is PlanStatus.LIMITS_INFEASIBLE
    inside = re.search(r"comes ([0-9.e-]+) m inside the keep-out radius 0.99 m", paper.message)
    assert inside is not None, paper.message
    assert 0.0 < float(inside.group(1)) < radius


def test_the_x_window_without_limits_is_the_old_symmetric_bound() -> None:
    # unlimited requests keep today's NLP: |x| <= 1 − min(margin, (1 − max |cos q2| at the ends)/2),
    # bit for bit; with a band the window shrinks by the same capped margin from its ends
    for name in ("A", "B"):
        problem = SingleStepProblem(TABLE1, *CASES[name])
        ends = max(abs(math.cos(problem.q2_in)), abs(math.cos(problem.q2_fin)))
        for margin in (0.0, 1e-3, 0.2, 0.49):
            upper = 1.0 - min(margin, 0.5 * (1.0 - ends))
            assert x_window(problem, margin) == (-upper, upper)
        assert edge_flags(problem, None, goal_fixed=True) == (0.0,) * 8
    band = solver.x_band(TABLE1, Limits(q2=(r(20.0), r(90.0))))  # example A's goal on the range's end
    problem = SingleStepProblem(TABLE1, *CASES["A"], band)
    assert x_window(problem, 1e-3) == (band.lo, band.hi)  # no room at the goal: no margin
    assert edge_flags(problem, None, goal_fixed=True) == (0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0)


def test_binding_q1_range_just_inside_the_start() -> None:
    # a random request whose min_peak_torque step dips 0.025° below its start's q1 right after leaving
    # it; a range halfway into the dip leaves the start 0.013° of room, less than the NLP's margin
    start = solver.JointConfig(r(23.451079661922787), r(94.22966039081696), r(-59.094557557018526))
    goal = solver.JointConfig(r(14.353113617031772), r(106.63943529967818), r(-8.606472755450328))
    free = solver.plan(start, goal, method=Method.SINGLE_STEP)
    assert free.plan is not None
    dip, _, _, _ = _ranges(free.plan.trajectory)
    q1_start = start.theta1 - start.theta0
    assert q1_start - dip > r(0.02)
    limits = Limits(q1=(0.5 * (dip + q1_start), q1_start + r(80.0)))
    _keeps(solver.plan(start, goal, method=Method.SINGLE_STEP, limits=limits), limits)
