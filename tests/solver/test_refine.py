"""Free-form refinement by direct collocation (issue 6, "What must be shown", part 2).

For examples A and B: the refinement's cost is within 1% of the reference optimum (the same collocation
on a fine mesh, tight tolerance; ``tests/solver/reference_optimum.py``), its plan passes an independent
momentum integration (scipy solve_ivp), and its torques, integrated through the forward dynamics of the
free-floating system (written here from the kinetic energy, not taken from the core), reach the goal
within 1e-3 rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import solver
from solver import InputError, JointConfig, Limits, PlanStatus, resolve_endpoints
from solver.refine import (
    CollocationSegment,
    RefineOutcome,
    RefineSettings,
    build_refined_plan,
    refine,
    refine_solver_builds,
)
from solver.segments import Trajectory
from tests.paper_cases import CASES, TABLE1
from tests.solver.reference_optimum import FINER, reference_optimum

DURATION = 10.0
K = TABLE1.coefficients


def _family(start: JointConfig, goal: JointConfig, u_degree: int, w_extra: int) -> solver.PlanResult:
    """The min ∫τ² single step of the family (u_degree, w_extra), planned by solver.plan."""
    return solver.plan(
        start, goal, objective=solver.Objective.MIN_TORQUE_SQUARED, u_degree=u_degree, w_extra=w_extra
    )


@dataclass(frozen=True)
class Case:
    start: JointConfig
    goal: JointConfig
    paper: Trajectory
    family: Trajectory
    refined: RefineOutcome
    reference: RefineOutcome


@pytest.fixture(scope="module")
def cases() -> dict[str, Case]:
    out = {}
    for name in "AB":
        start, goal = resolve_endpoints(TABLE1, *CASES[name])
        paper = solver.plan(start, goal, objective=solver.Objective.MIN_TORQUE_SQUARED)
        family = _family(start, goal, 8, 4)
        assert paper.plan is not None and family.plan is not None
        refined = refine(TABLE1, start, goal, family.plan.trajectory, duration=DURATION)
        reference = reference_optimum(TABLE1, start, goal, family.plan.trajectory, duration=DURATION)
        assert refined.success, refined.detail
        assert reference.success, reference.detail
        out[name] = Case(start, goal, paper.plan.trajectory, family.plan.trajectory, refined, reference)
    return out


def _segment(outcome: RefineOutcome) -> CollocationSegment:
    assert outcome.segment is not None
    return outcome.segment


def forward_dynamics(segment: CollocationSegment, start: JointConfig) -> np.ndarray:
    """The free-floating system under the segment's torques, from rest at ``start``: the Lagrange equations
    of T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos q2 θ̇1 θ̇2) with Q = (−τ1, τ1 − τ2, τ2), solved for θ̈.
    Returns the final state (θ0, θ1, θ2, θ̇0, θ̇1, θ̇2)."""

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        _, th1, th2, _, w1, w2 = y
        m = segment.evaluate(np.array([t]))
        tau1, tau2 = float(m.tau1[0]), float(m.tau2[0])
        c, s = math.cos(th2 - th1), math.sin(th2 - th1)
        mass = np.array([[K.alpha0, 0.0, 0.0], [0.0, K.alpha1, K.alpha3 * c], [0.0, K.alpha3 * c, K.alpha2]])
        # ∂T/∂θ1 = α3 sin q2 θ̇1 θ̇2, ∂T/∂θ2 = −α3 sin q2 θ̇1 θ̇2, d/dt of cos q2 = −sin q2 (θ̇2 − θ̇1)
        forces = np.array([-tau1, tau1 - tau2 + K.alpha3 * s * w2 * w2, tau2 - K.alpha3 * s * w1 * w1])
        acc = np.linalg.solve(mass, forces)
        return np.concatenate((y[3:], acc))

    y0 = [start.theta0, start.theta1, start.theta2, 0.0, 0.0, 0.0]
    sol = solve_ivp(rhs, (0.0, segment.duration), y0, method="DOP853", rtol=1e-10, atol=1e-12)
    assert sol.success, sol.message
    return np.asarray(sol.y[:, -1])


def momentum_ivp_error(trajectory: Trajectory, theta0_start: float) -> float:
    """Largest |θ0 of the plan − θ0 integrated (solve_ivp) from the momentum equation driven by θ1, θ2 and
    their rates| over 201 instants."""

    def rate(t: float, y: np.ndarray) -> list[float]:
        m = trajectory.evaluate(np.array([t]))
        c2 = math.cos(m.theta2[0] - m.theta1[0])
        return [
            -((K.alpha1 + K.alpha3 * c2) * m.d_theta1[0] + (K.alpha2 + K.alpha3 * c2) * m.d_theta2[0])
            / K.alpha0
        ]

    t = np.linspace(0.0, trajectory.duration, 201)
    sol = solve_ivp(rate, (0.0, trajectory.duration), [theta0_start], method="DOP853", rtol=1e-11, atol=1e-12,
                    t_eval=t)  # fmt: skip
    assert sol.success
    return float(np.max(np.abs(sol.y[0] - trajectory.evaluate(t).theta0)))


# --------------------------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["A", "B"])
def test_refinement_is_within_one_percent_of_the_reference_optimum(name: str, cases: dict[str, Case]) -> None:
    case = cases[name]
    refined = Trajectory((_segment(case.refined),))
    optimum = case.reference.cost
    assert case.refined.cost <= optimum * 1.01
    assert refined.effort() <= optimum * 1.01  # the evaluable plan, measured on the core's dense grid
    assert abs(refined.effort() - optimum) <= 1e-4 * optimum  # in fact much closer
    assert Trajectory((_segment(case.reference),)).effort() == pytest.approx(optimum, rel=1e-8)
    # the free-form optimum is well below the polynomial families
    assert optimum < case.family.effort() < case.paper.effort()
    assert optimum < 0.9 * case.family.effort() if name == "B" else optimum < 0.95 * case.family.effort()


def test_reference_optimum_is_mesh_converged(cases: dict[str, Case]) -> None:
    case = cases["A"]
    finer = reference_optimum(TABLE1, case.start, case.goal, case.family, settings=FINER)
    assert finer.success
    assert finer.cost == pytest.approx(case.reference.cost, rel=1e-8)


@pytest.mark.parametrize("name", ["A", "B"])
def test_refined_plan_is_rest_to_rest_and_passes_the_momentum_integration(
    name: str, cases: dict[str, Case]
) -> None:
    case = cases[name]
    seg = _segment(case.refined)
    m = seg.evaluate(np.array([0.0, DURATION]))
    for field, want in (("theta0", (case.start.theta0, case.goal.theta0)), ("theta1", (case.start.theta1,
                        case.goal.theta1)), ("theta2", (case.start.theta2, case.goal.theta2))):  # fmt: skip
        assert getattr(m, field) == pytest.approx(want, abs=1e-12)
    for field in ("d_theta0", "d_theta1", "d_theta2"):
        assert np.all(np.abs(getattr(m, field)) <= 1e-12)
    cert = case.refined.certificate
    assert cert is not None and cert.satisfied
    assert cert.relative_residual <= 1e-4 and cert.theta0_drift <= 1e-6
    assert max(cert.start_error, cert.goal_error) <= 1e-12
    assert momentum_ivp_error(Trajectory((seg,)), case.start.theta0) <= 1e-6


@pytest.mark.parametrize("name", ["A", "B"])
def test_torques_reach_the_goal_through_the_forward_dynamics(name: str, cases: dict[str, Case]) -> None:
    case = cases[name]
    final = forward_dynamics(_segment(case.refined), case.start)
    goal = np.array([case.goal.theta0, case.goal.theta1, case.goal.theta2])
    assert np.max(np.abs(final[:3] - goal)) < 1e-3
    assert np.max(np.abs(final[3:])) < 1e-3
    assert np.max(np.abs(final[:3] - goal)) < 1e-5  # what it actually achieves


def test_torque_limits_hold() -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES["A"])
    family = _family(start, goal, 6, 2)
    assert family.plan is not None
    free = refine(TABLE1, start, goal, family.plan.trajectory)
    (t1, t2), _ = Trajectory((_segment(free),)).peaks()
    limits = Limits(torque=(0.8 * t1, 0.8 * t2))
    limited = refine(TABLE1, start, goal, family.plan.trajectory, limits=limits)
    assert limited.success, limited.detail
    bounds = solver.base_rotation_bounds(TABLE1, start, goal)
    result = build_refined_plan(limited, start, goal, 101, bounds)
    assert result.plan is not None
    assert result.plan.peak_torque[0] <= limits.torque[0] * (1 + 1e-6)  # type: ignore[index]
    assert result.plan.peak_torque[1] <= limits.torque[1] * (1 + 1e-6)  # type: ignore[index]
    assert limited.cost > free.cost
    final = forward_dynamics(_segment(limited), start)
    assert np.max(np.abs(final[:3] - [goal.theta0, goal.theta1, goal.theta2])) < 1e-3


def test_window_and_duration() -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES["B"])
    family = _family(start, goal, 5, 1)
    assert family.plan is not None
    fixed = refine(TABLE1, start, goal, family.plan.trajectory)
    window = solver.AttitudeWindow(goal.theta0 - 0.1, goal.theta0 + 0.1)
    free = refine(TABLE1, start, goal, family.plan.trajectory, window=window)
    assert free.success and fixed.success
    assert window.lo <= _segment(free).theta0_end <= window.hi
    assert free.cost <= fixed.cost * (1 + 1e-9)
    # a longer manoeuvre from the 10 s warm start (its time axis is stretched): cheaper
    longer = refine(TABLE1, start, goal, family.plan.trajectory, duration=14.0)
    assert longer.success and _segment(longer).duration == 14.0
    assert longer.cost < fixed.cost


def test_warm_start_from_a_three_step_plan() -> None:
    """No single step exists (the elbow changes sign): the refinement starts from the three-step plan."""
    r = math.radians
    start, goal = resolve_endpoints(TABLE1, JointConfig(0.0, r(10), r(40)), JointConfig(r(-5), r(60), r(20)))
    goal = JointConfig(goal.theta0, goal.theta1, goal.theta1 - r(30))
    three = solver.plan(start, goal, objective=solver.Objective.MIN_TORQUE_SQUARED)
    assert three.plan is not None and three.plan.method is solver.Method.THREE_STEP, three.message
    out = refine(TABLE1, start, goal, three.plan.trajectory, duration=three.plan.duration)
    assert out.success, out.detail
    assert out.cost < three.plan.trajectory.effort()
    final = forward_dynamics(_segment(out), start)
    assert np.max(np.abs(final[:3] - [goal.theta0, goal.theta1, goal.theta2])) < 1e-3


def test_plan_result_holds_the_collocation_segment(cases: dict[str, Case]) -> None:
    case = cases["A"]
    bounds = solver.base_rotation_bounds(TABLE1, case.start, case.goal)
    result = build_refined_plan(case.refined, case.start, case.goal, 51, bounds)
    assert result.status is PlanStatus.OK and result.plan is not None
    plan = result.plan
    seg = _segment(case.refined)
    assert plan.trajectory.segments == (seg,)
    assert seg.kind in tuple(solver.segments.SegmentKind)
    assert len(plan.samples) == 51 and plan.coefficients == () and plan.b4 is None
    assert not plan.certificate.exact and plan.certificate.satisfied
    assert plan.goal.theta0 == pytest.approx(case.goal.theta0, abs=1e-12)
    # at the Radau points the torques are the NLP's controls; at the nodes the states are its states
    m = seg.evaluate(seg.node_times)
    assert m.tau1[1:] == pytest.approx(seg.controls[0], rel=1e-9, abs=1e-9)
    assert m.tau2[1:] == pytest.approx(seg.controls[1], rel=1e-9, abs=1e-9)
    assert m.theta1 == pytest.approx(seg.nodes[1], abs=1e-12)
    assert m.d_theta2 == pytest.approx(seg.nodes[5], abs=1e-12)
    # rates are consistent with the angles (finite differences, away from the interval joints)
    t = np.linspace(0.3, 9.7, 50)
    h = 1e-6
    fd = (seg.evaluate(t + h).theta1 - seg.evaluate(t - h).theta1) / (2 * h)
    assert fd == pytest.approx(seg.evaluate(t).d_theta1, abs=1e-6)


def test_limits_statuses_and_cache() -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES["B"])
    family = _family(start, goal, 5, 0)
    assert family.plan is not None
    refine(TABLE1, start, goal, family.plan.trajectory)
    builds = refine_solver_builds()
    again = refine(TABLE1, start, goal, family.plan.trajectory)
    assert again.success and refine_solver_builds() == builds
    stopped = refine(TABLE1, start, goal, family.plan.trajectory, settings=RefineSettings(max_iter=1))
    # the iteration limit is a failure, not a timeout (issue 11 item 3), and says IPOPT's status
    assert stopped.status is PlanStatus.SOLVER_FAILED and stopped.segment is None
    assert stopped.stats.status == "Maximum_Iterations_Exceeded" and "Maximum_Iterations" in stopped.detail
    bounds = solver.base_rotation_bounds(TABLE1, start, goal)
    refused = build_refined_plan(stopped, start, goal, 11, bounds)
    assert refused.status is PlanStatus.SOLVER_FAILED and refused.plan is None
    impossible = refine(TABLE1, start, goal, family.plan.trajectory, limits=Limits(torque=(0.01, 0.01)))
    assert impossible.status in (
        PlanStatus.LIMITS_INFEASIBLE,
        PlanStatus.SOLVER_FAILED,
        PlanStatus.SOLVER_TIMEOUT,
    )
    assert impossible.segment is None


@pytest.mark.parametrize(
    ("field", "value"),
    [("intervals", 1), ("intervals", 2.5), ("degree", 0), ("max_iter", 0), ("max_cpu_time", -1.0),
     ("tol", math.nan), ("check_samples", 1)],
)  # fmt: skip
def test_settings_are_validated(field: str, value: object) -> None:
    with pytest.raises(InputError) as err:
        RefineSettings(**{field: value})  # type: ignore[arg-type]
    assert err.value.field.endswith(field)


def test_peaks_include_the_torque_jumps_between_intervals() -> None:
    """A collocation step's accelerations, hence its torques, jump between its intervals; a peak at a
    jump is a one-sided limit no interior sample reaches. Fuzzing (qa) found a refined multi-step plan
    (a slow 1e6 s base turn of 3.6°) whose peak |τ1| sits at the end of interval 52 of 70: reported
    3.136e-9 N m, 5% under the 3.30e-9 N m of the motion it returns."""
    result = solver.plan(
        JointConfig(1.198851747836756e-09, -7.297169687177081e-10, 1.4038837410654537),
        JointConfig(0.0, -7.297169687177081e-10, 1.4038837410654537),
        duration=1e6,
        objective=solver.Objective.MIN_TORQUE_SQUARED,
        method=solver.Method.MULTI_STEP,
        goal_attitude=solver.AttitudeWindow(-0.03532573929401835, -0.03532573929401835),
        samples=11,
        refine=True,
    )
    assert result.status is PlanStatus.OK and result.plan is not None, result.message
    (seg,) = result.plan.trajectory.segments
    assert isinstance(seg, CollocationSegment)
    step = seg.duration / seg.intervals
    inner = np.arange(1, seg.intervals) * step
    t = np.concatenate([np.linspace(0.0, seg.duration, 200_001), inner, inner + 1e-6 * step])
    m = seg.evaluate(t)
    for got, samples in zip(result.plan.peak_torque, (m.tau1, m.tau2), strict=True):
        assert got == pytest.approx(float(np.max(np.abs(samples))), rel=1e-6)


def test_a_refined_plans_peak_rate_is_the_top_of_its_narrow_lobe() -> None:
    """Table 1, the (6, 0) family refined into one collocation step (70 intervals of degree 5): the
    |q̇2| lobe at t/T = 0.095 spans a few of the 1001 peak instants, and the parabola through the three
    largest put its top 3.4e-6 relative below the motion's."""
    start = JointConfig(1.6459805043832132, -1.4480097860679753, 1.3445875366398095)
    goal = JointConfig(3.8866609258784077, -1.3571157940330205, 0.08878773118742322)
    result = solver.plan(
        start,
        goal,
        duration=10.0,
        objective=solver.Objective.MIN_TORQUE_SQUARED,
        u_degree=6,
        limits=Limits(q1=(-7.415991853209821, -2.1622926427046316)),
        refine=True,
    )
    assert result.status is PlanStatus.OK and result.plan is not None
    assert result.refinement is not None and result.refinement.converged
    plan = result.plan
    m = plan.trajectory.evaluate(np.linspace(0.0, plan.duration, 200_001))
    dense = (float(np.max(np.abs(m.d_q1))), float(np.max(np.abs(m.d_q2))))
    for j in range(2):
        assert plan.peak_joint_rate[j] >= dense[j] * (1.0 - 1e-9)


def test_a_window_whose_end_binds_keeps_theta0_final_inside_it() -> None:
    """A refinement whose θ0_fin ends on its window's edge (a random request of QA round 2, Table 1,
    30 s, window ±0.1 rad about the goal's θ0): IPOPT relaxes bounds by 1e-8 × |bound|, which left θ0_fin
    1.74e-8 rad outside and failed the certificate's 1e-8 boundary tolerance (three meshes, 4.7 s, then
    the unrefined plan). The window is imposed that much inside: the refinement converges, θ0_fin lies
    in the window and the goal error is that of the joints only."""
    start = JointConfig(1.8911616113693697, 1.651570116429486, -0.5484613980143198)
    goal = JointConfig(1.6421278733960967, 1.5015631164689154, -0.09139992516428275)
    window = solver.AttitudeWindow(goal.theta0 - 0.1, goal.theta0 + 0.1)
    result = solver.plan(start, goal, objective=solver.Objective.MIN_TORQUE_SQUARED, duration=30.0,
                         refine=True, goal_attitude=window)  # fmt: skip
    assert result.refinement is not None and result.refinement.converged, result.refinement
    assert result.plan is not None
    end = result.plan.trajectory.evaluate(np.array([result.plan.duration]))
    assert window.lo <= float(end.theta0[0]) <= window.hi
    assert abs(float(end.theta0[0]) - window.hi) <= 1e-6  # the window binds (its upper end)


@pytest.mark.parametrize(
    ("lo", "hi", "want"),
    [
        (-0.5, 2.0, (-0.5 + 1e-8, 2.0 - 2e-8)),
        (-math.inf, 3.0, (-math.inf, 3.0 - 3e-8)),
        (1.0, 1.0, (1.0, 1.0)),
    ],
)
def test_window_inset(lo: float, hi: float, want: tuple[float, float]) -> None:
    """AttitudeWindow.inset moves each finite end by ``by`` × max(1, |end|), to the middle if narrower."""
    got = solver.AttitudeWindow(lo, hi).inset(1e-8)
    assert got == pytest.approx(want, rel=1e-15, abs=1e-15)
