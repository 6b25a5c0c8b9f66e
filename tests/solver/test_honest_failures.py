"""Issue 11, the solver side: no overflow, statuses that say what happened, the request deadline, and
well-posed problems that converge however they are scaled. Every request goes through solver.plan."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

import solver
from solver import (
    Body,
    InputError,
    JointConfig,
    Limits,
    Method,
    Objective,
    PlanStatus,
    SolverSettings,
    System,
)
from solver.nlp import solver_builds
from tests.paper_cases import CASES, TABLE1

r = math.radians

#: The README's request: example A with the start in end-effector form.
README_START = solver.EndEffectorConfig(r(-50.0), 1.26, 1.28, 1)
README_GOAL = JointConfig(0.0, r(-60.0), r(30.0))


# item 1: arithmetic never overflows; limits outside a physical range are refused naming the field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"torque": (1e-160, 1e-160)}, "limits.torque[0]"),
        ({"torque": (1.0, 1e7)}, "limits.torque[1]"),
        ({"joint_rate": (1e-9, 1.0)}, "limits.joint_rate[0]"),
        ({"joint_rate": (1.0, 1e4)}, "limits.joint_rate[1]"),
    ],
)
def test_limits_outside_a_physical_range_are_refused(
    kwargs: dict[str, tuple[float, float]], field: str
) -> None:
    with pytest.raises(InputError) as err:
        Limits(**kwargs)  # type: ignore[arg-type]
    assert err.value.field == field
    assert "must be in [" in err.value.rule


@pytest.mark.parametrize("objective", [Objective.MIN_TIME, Objective.MIN_PEAK_TORQUE])
def test_the_smallest_allowed_limits_plan_or_fail_with_a_status(objective: Objective) -> None:
    """At 1e-6 N m (the edge of the range) min_time gives a finite (long) duration; min_peak_torque over
    10 s cannot meet it and says so. Neither raises (the old code raised OverflowError for 1e-160)."""
    result = solver.plan(*CASES["A"], objective=objective, limits=Limits(torque=(1e-6, 1e-6)), samples=11)
    if objective is Objective.MIN_TIME:
        assert result.status is PlanStatus.OK, result.message
        assert result.plan is not None and math.isfinite(result.plan.duration)
        assert max(result.plan.peak_torque) <= 1e-6 * (1 + 1e-6)
    else:
        assert result.status is PlanStatus.LIMITS_INFEASIBLE and result.plan is None


# item 3: an iteration limit is a failure, not a timeout; well-posed problems converge at any scale


def test_iteration_limit_of_the_paper_family_is_solver_failed() -> None:
    result = solver.plan(*CASES["A"], settings=SolverSettings(max_iter=2), method=Method.SINGLE_STEP)
    assert result.status is PlanStatus.SOLVER_FAILED
    assert result.solver.status == "Maximum_Iterations_Exceeded"
    assert "Maximum_Iterations_Exceeded" in result.message


def test_a_short_duration_plans_the_same_path() -> None:
    """The path does not depend on T (docs/method.md fact 5): at 0.01 s the README's request is one
    smooth step with the b4 of the 10 s plan, and torques 1e6 times larger (fact 5: as 1/T²)."""
    slow = solver.plan(README_START, README_GOAL, duration=10.0, samples=11)
    fast = solver.plan(README_START, README_GOAL, duration=0.01, samples=11)
    assert slow.plan is not None and fast.plan is not None, fast.message
    assert fast.plan.method is Method.SINGLE_STEP
    assert slow.plan.b4 is not None and fast.plan.b4 is not None
    assert fast.plan.b4 == pytest.approx(slow.plan.b4, rel=1e-6)
    for f, s in zip(fast.plan.peak_torque, slow.plan.peak_torque, strict=True):
        assert f == pytest.approx(s * 1e6, rel=1e-5)


def test_a_system_of_extreme_masses_plans_the_single_step_feasibility_promises() -> None:
    bodies = TABLE1.bodies
    masses = (1e-3, 1e7, 1e7)
    system = System(tuple(Body(m, b.inertia, b.l, b.r) for m, b in zip(masses, bodies, strict=True)))  # type: ignore[arg-type]
    start, goal = CASES["A"]
    assert solver.feasibility(system, start, goal).verdict is solver.Verdict.SINGLE_STEP
    result = solver.plan(start, goal, system=system, method=Method.SINGLE_STEP, samples=11)
    assert result.status is PlanStatus.OK, result.message
    assert result.plan is not None and result.plan.certificate.satisfied
    assert result.plan.goal.theta0 == pytest.approx(goal.theta0, abs=1e-9)


# item 4: the request's deadline


def _rich_refined(deadline: float | None) -> solver.PlanResult:
    return solver.plan(
        *CASES["B"],
        objective=Objective.MIN_TORQUE_SQUARED,
        u_degree=8,
        w_extra=4,
        refine=True,
        samples=11,
        settings=SolverSettings(deadline=deadline),
    )


def test_a_small_deadline_answers_solver_timeout_promptly() -> None:
    assert _rich_refined(None).success  # builds (and caches) every solver the request needs
    builds = solver_builds()
    budget = 0.002  # the whole request takes about 20 ms warm (2026-12-24): far more than this
    began = time.monotonic()
    result = _rich_refined(began + budget)
    elapsed = time.monotonic() - began
    assert result.status is PlanStatus.SOLVER_TIMEOUT and result.plan is None
    assert elapsed < 10 * budget + 0.1  # loose: the solve stops at the deadline, not at its own limits
    assert solver_builds() == builds  # the deadline is not part of the solvers' cache key


def test_a_deadline_already_passed_solves_nothing() -> None:
    result = solver.plan(*CASES["A"], settings=SolverSettings(deadline=time.monotonic() - 1.0))
    assert result.status is PlanStatus.SOLVER_TIMEOUT and result.solver.status == "not_run"


def test_a_generous_deadline_changes_nothing() -> None:
    free = solver.plan(*CASES["A"], samples=11)
    bounded = solver.plan(*CASES["A"], samples=11, settings=SolverSettings(deadline=time.monotonic() + 60.0))
    assert free.plan is not None and bounded.plan is not None
    assert bounded.plan.b4 == free.plan.b4


@pytest.mark.parametrize("deadline", [math.nan, math.inf, "soon"])
def test_a_deadline_must_be_a_finite_instant(deadline: object) -> None:
    with pytest.raises(InputError) as err:
        SolverSettings(deadline=deadline)  # type: ignore[arg-type]
    assert err.value.field == "settings.deadline"


# item 6: a refinement that fails leaves the polynomial plan, flagged

#: Seeded valid refine requests that used to fail the momentum certificate on the 20-interval mesh
#: (found by the search in test_seeded_refine_requests_all_refine): the mesh error between collocation
#: points of a large, fast motion; twice the intervals pass.
MESH_CASE = (
    JointConfig(-0.7597194561131462, 2.9810701727162243, 5.8565798589128155),
    JointConfig(3.0521494060551833, -2.8636440198362023, -1.216300697778987),
    5.732481267996989,
)


def _refined(start: JointConfig, goal: JointConfig, duration: float, **kwargs: object) -> solver.PlanResult:
    return solver.plan(
        start, goal, duration=duration, objective=Objective.MIN_TORQUE_SQUARED, refine=True, samples=11,
        **kwargs,  # type: ignore[arg-type]
    )  # fmt: skip


def test_a_large_fast_motion_refines_on_a_finer_mesh() -> None:
    result = _refined(*MESH_CASE)
    assert result.status is PlanStatus.OK and result.plan is not None
    assert result.refinement is not None and result.refinement.converged, result.refinement
    assert result.plan.trajectory.segments[0].kind is solver.SegmentKind.COLLOCATION
    assert result.plan.certificate.satisfied


def test_a_failed_refinement_returns_the_unrefined_plan_flagged() -> None:
    strict = solver.RefineSettings(momentum_tol=1e-14)  # no mesh reaches it
    result = _refined(*MESH_CASE, refine_settings=strict)
    unrefined = solver.plan(
        *MESH_CASE[:2], duration=MESH_CASE[2], objective=Objective.MIN_TORQUE_SQUARED, samples=11
    )
    assert result.status is PlanStatus.OK and result.plan is not None and unrefined.plan is not None
    assert result.refinement is not None and not result.refinement.converged
    assert "momentum certificate" in result.refinement.reason
    assert result.plan.coefficients == unrefined.plan.coefficients  # the polynomial plan itself
    assert solver.plan(*CASES["A"], samples=11).refinement is None  # not asked, not reported


def test_seeded_refine_requests_all_refine() -> None:
    """20 seeded random valid requests (Table 1, θ0_fin inside the tight bounds, 2..20 s) that plan
    without refine: each refines (on main, 3 of the first 40 such requests of this seed failed)."""
    rng = np.random.default_rng(11)
    done = 0
    while done < 20:
        th1a, th1b = rng.uniform(-math.pi, math.pi, 2)
        sign = rng.choice([-1, 1])
        q2a, q2b = sign * rng.uniform(0.2, 2.9, 2)
        start = JointConfig(float(rng.uniform(-1, 1)), float(th1a), float(th1a + q2a))
        bounds = solver.base_rotation_bounds(TABLE1, start, JointConfig(0.0, float(th1b), float(th1b + q2b)))
        goal = JointConfig(start.theta0 + float(rng.uniform(bounds.tight.lo, bounds.tight.hi)), float(th1b),
                           float(th1b + q2b))  # fmt: skip
        duration = float(rng.uniform(2, 20))
        if not solver.plan(
            start, goal, duration=duration, objective=Objective.MIN_TORQUE_SQUARED, samples=11
        ).success:
            continue
        done += 1
        result = _refined(start, goal, duration)
        assert result.success and result.refinement is not None, result.message
        assert result.refinement.converged, (start, goal, duration, result.refinement.reason)


# fuzzing (qa): an elbow within 1e-5 rad of straight at an end of a smooth step (not singular: the
# step must leave it) makes a torque spike within ~1e-4 of the step's duration from that end, narrower
# than the peak grid's spacing; the reported peaks and the limit check must still see it

NEAR_STRAIGHT = (
    JointConfig(2.538574608872163, -13.398297593204296, -13.398287593204296),  # q2 = 1e-5 rad
    JointConfig(-9.087849066360805, 2.1171278847416968, 2.4644198950063974),
)


def _dense_peaks(plan: solver.Plan) -> list[float]:
    """max |τ1|, |τ2|, |q̇1|, |q̇2| of the one-step ``plan``: the largest of 400001 uniform and 200001
    geometric instants (towards either end), then 100001 instants about it."""
    d = plan.duration
    near = np.geomspace(1e-12, 1e-1, 200_001) * d
    t = np.concatenate([np.linspace(0.0, d, 400_001), near, d - near])
    m = plan.trajectory.evaluate(t)
    out = []
    for name in ("tau1", "tau2", "d_q1", "d_q2"):
        j = int(np.argmax(np.abs(getattr(m, name))))
        step = max(abs(t[j] - t[j - 1]), abs(t[(j + 1) % t.size] - t[j]), 1e-3 * d / 400_000)
        fine = np.linspace(max(0.0, t[j] - 50 * step), min(d, t[j] + 50 * step), 100_001)
        out.append(float(np.max(np.abs(getattr(plan.trajectory.evaluate(fine), name)))))
    return out


@pytest.mark.parametrize(
    ("objective", "limits"),
    [
        (Objective.MIN_PEAK_TORQUE, Limits()),
        (Objective.MIN_PEAK_TORQUE, Limits(torque=(70.0, 70.0))),
        (Objective.MIN_TIME, Limits(torque=(1.0, 1.0))),
    ],
)
def test_a_spike_next_to_a_near_straight_elbow_is_in_the_peaks(objective: Objective, limits: Limits) -> None:
    """The step from q2 = 1e-5 rad peaks at |τ1| = 99.5 N m 13 ms into its 10 s (the grid of 1001
    instants saw 63.3 N m): the reported peaks are the dense ones, and a plan keeps its torque limits
    (before: OK with |τ1| = 99.5 N m under a 70 N m limit, and a min_time plan at 1.57 N m under 1).
    Within 1e-5: so near q2 = 0, 1 − cos q2 = 5e-11 carries a relative rounding of 4e-6, and so do the
    torques evaluated there."""
    free = solver.AttitudeWindow.free()
    result = solver.plan(*NEAR_STRAIGHT, objective=objective, limits=limits, goal_attitude=free, samples=11)
    if result.plan is None:
        assert result.status is PlanStatus.LIMITS_INFEASIBLE and limits.torque is not None, result.message
        return
    assert result.status is PlanStatus.OK
    dense = _dense_peaks(result.plan)
    reported = (*result.plan.peak_torque, *result.plan.peak_joint_rate)
    for got, want in zip(reported, dense, strict=True):
        assert got == pytest.approx(want, rel=1e-5)
    if limits.torque is not None:
        assert max(dense[0] / limits.torque[0], dense[1] / limits.torque[1]) <= 1.0 + 1e-5


# fuzzing (qa, schemathesis): a base that barely resists its arm (inertia 1e-6 kg m² under links of
# 1e8 kg m²) has f1 ~ 1e16, so its tight bounds hold ~1e15 attitudes equivalent to the goal's; listing
# them all for attitude orientation raised MemoryError (a 500 from the service)

HEAVY_ARM = System(
    (
        Body(5017348.558758602, 1e-6, 9.033247542776481, 0.0),
        Body(8378306.756892985, 401649141.5246318, 1.9, 30.58959877173538),
        Body(3981848.568085586, 315029747.24903655, 100.0, 0.0),
    )
)


@pytest.mark.parametrize("method", [Method.AUTO, Method.SINGLE_STEP, Method.THREE_STEP])
def test_orientation_among_countless_equivalent_attitudes_answers(method: Method) -> None:
    start = solver.EndEffectorConfig(0.0, -97.69992310984435, 0.0, -1)
    goal = JointConfig(r(1.1), 0.0, 0.0)
    began = time.monotonic()
    result = solver.plan(
        start, goal, system=HEAVY_ARM, method=method, attitude=solver.Attitude.ORIENTATION, samples=11
    )
    report = solver.feasibility(HEAVY_ARM, start, goal, attitude=solver.Attitude.ORIENTATION)
    assert time.monotonic() - began < 10.0
    assert result.message and report.verdict in solver.Verdict
    if result.plan is not None:
        turns = (result.plan.theta0_final - goal.theta0) / (2.0 * math.pi)
        assert turns == pytest.approx(round(turns), abs=1e-6)


# fuzzing (qa): the Python API's wrong types and extreme numbers are InputErrors naming the field, not
# AttributeError, TypeError, OverflowError, nor a plan with infinite samples


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"limits": {"torque": (1.0, 1.0)}}, "limits"),
        ({"goal_attitude": (0.0, 1.0)}, "goal_attitude"),
        ({"settings": {"max_iter": 1}}, "settings"),
        ({"duration": 1e-300}, "duration"),  # OverflowError (1/T² of the torques)
        ({"duration": 5e-324}, "duration"),  # ok, with infinite samples
        ({"duration": 1e200}, "duration"),  # OverflowError (T²)
        ({"goal_attitude": solver.AttitudeWindow(-math.inf, math.inf), "duration": 1e10}, "duration"),
    ],
)
def test_wrong_types_and_extreme_durations_are_input_errors(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(InputError) as err:
        solver.plan(*CASES["A"], samples=5, **kwargs)  # type: ignore[arg-type]
    assert err.value.field == field


def test_the_duration_range_ends_plan() -> None:
    for duration in (solver.DURATION_RANGE[0], solver.DURATION_RANGE[1]):
        result = solver.plan(*CASES["A"], duration=duration, samples=5)
        assert result.status is PlanStatus.OK and result.plan is not None, result.message
        assert all(math.isfinite(v) for v in (*result.plan.peak_torque, *result.plan.peak_joint_rate))


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"settings": {}}, "settings"),  # silently the defaults
        ({"limits": "none"}, "limits"),  # AttributeError
        ({"system": "table1"}, "system"),  # AttributeError
        ({"allow_cycles": "no"}, "allow_cycles"),  # taken as true
        ({"attitude": "orientation"}, "attitude"),  # taken as angle
    ],
)
def test_feasibility_checks_its_argument_types(kwargs: dict[str, object], field: str) -> None:
    args = {"system": TABLE1, "start": CASES["A"][0], "goal": CASES["A"][1], **kwargs}
    with pytest.raises(InputError) as err:
        solver.feasibility(**args)  # type: ignore[arg-type]
    assert err.value.field == field


@pytest.mark.parametrize(
    ("lo", "hi", "field"),
    [(math.inf, math.inf, "goal.theta0_window.lo"), (-math.inf, -math.inf, "goal.theta0_window.hi")],
)
def test_a_window_at_infinity_is_refused(lo: float, hi: float, field: str) -> None:
    """[inf, inf] holds no attitude; it was planned (θ0_fin = 36°, outside it) and reported multi_step."""
    with pytest.raises(InputError) as err:
        solver.AttitudeWindow(lo, hi)
    assert err.value.field == field


@pytest.mark.parametrize(
    ("name", "value"),
    [("tol", "1"), ("margin", "x"), ("max_cpu_time", None), ("max_iter", True), ("grid", True)],
)
def test_solver_settings_of_the_wrong_type_are_input_errors(name: str, value: object) -> None:
    with pytest.raises(InputError) as err:
        SolverSettings(**{name: value})  # type: ignore[arg-type]
    assert err.value.field == f"settings.{name}"


@pytest.mark.parametrize("edge", ["lo", "hi"])
def test_a_spike_where_the_elbow_passes_near_straight_is_in_the_peaks(edge: str) -> None:
    """fixed_b4 1e-6 inside an end of example A's b4 interval: |x| comes within 1e-6 of 1 inside the step
    (allowed: the certificate holds), and the torques spike there; the grid of 1001 instants reported
    1/41 (lo) and 1/5.5 (hi) of the peaks, so a torque limit of the reported peak passed."""
    start, goal = CASES["A"]
    interval = solver.feasibility(TABLE1, start, goal).single_step.b4_range
    assert interval is not None
    b4 = interval.lo + 1e-6 * abs(interval.lo) if edge == "lo" else interval.hi - 1e-6 * abs(interval.hi)
    result = solver.plan(start, goal, objective=Objective.FIXED_B4, b4=b4, samples=5)
    assert result.plan is not None and result.plan.certificate.margin < 1e-5, result.message
    dense = _dense_peaks(result.plan)
    for got, want in zip(result.plan.peak_torque, dense[:2], strict=True):
        assert got == pytest.approx(want, rel=1e-5)
    half = Limits(torque=(0.5 * dense[0], 0.5 * dense[1]))
    limited = solver.plan(
        start, goal, objective=Objective.FIXED_B4, b4=b4, method=Method.SINGLE_STEP, limits=half, samples=5
    )
    assert limited.status is PlanStatus.LIMITS_INFEASIBLE
