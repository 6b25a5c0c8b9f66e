"""Richer polynomial families (issue 6, "What must be shown", part 1).

Every member of every family (u of degree 4..8, w of degree 5..9) planned for examples A and B is
exactly rest to rest, passes an independent momentum integration (scipy solve_ivp) and the exact
certificate; n = 4, k = 0 gives exactly the plans of ``solver.plan``; the optimal cost never increases
as n or k grows. The certificate is checked against dense sampling, including steps whose w(t) turns
back and visits θ1 beyond [w_in, w_fin].
"""

from __future__ import annotations

import math
from itertools import product

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

import solver
from solver import (
    InputError,
    JointConfig,
    Limits,
    Method,
    Objective,
    PlanResult,
    PlanStatus,
    SingleStepProblem,
    resolve_endpoints,
)
from solver.certificate import certify
from solver.families import (
    U_DEGREES,
    W_EXTRAS,
    FamilyPath,
    FamilySegment,
    FamilyShape,
    FamilyStart,
    dense_cost,
    family_solver_builds,
    optimise_family,
)
from solver.model import Coefficients
from solver.segments import SegmentKind, Trajectory
from tests.paper_cases import CASES, TABLE1
from tests.solver.checks import ok_plan
from tests.solver.test_properties import SETTINGS

DURATION = 10.0
SHAPES = [FamilyShape(n, k) for n, k in product(U_DEGREES, W_EXTRAS)]
K = TABLE1.coefficients


def _problem(name: str) -> SingleStepProblem:
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    return SingleStepProblem(TABLE1, start, goal)


def _plan(name: str, shape: FamilyShape, **kwargs: object) -> PlanResult:
    """A single step of ``shape`` for example ``name``, planned by ``solver.plan`` (min ∫τ² unless
    ``objective`` is given)."""
    objective = kwargs.pop("objective", Objective.MIN_TORQUE_SQUARED)
    return solver.plan(
        *CASES[name], objective=objective, u_degree=shape.u_degree, w_extra=shape.w_extra,  # type: ignore[arg-type]
        method=solver.Method.SINGLE_STEP, **kwargs,  # type: ignore[arg-type]
    )  # fmt: skip


def _path(result: PlanResult, name: str) -> FamilyPath:
    """The family member a planned single step flies (the paper family's plan is a quartic segment:
    its member has a_0 = b4 h⁴)."""
    assert result.plan is not None
    seg = result.plan.trajectory.segments[0]
    if isinstance(seg, FamilySegment):
        return seg.path
    assert result.plan.b4 is not None
    problem = _problem(name)
    a0 = result.plan.b4 * problem.h**4
    return FamilyPath.of(problem, FamilyShape(4, 0), (a0,), (), result.plan.goal.theta0)


@pytest.fixture(scope="module")
def request_path() -> dict[tuple[str, int, int], PlanResult]:
    """Every family for A and B by ``solver.plan`` (warm start: the paper-family optimum), min ∫τ²."""
    return {(name, s.u_degree, s.w_extra): _plan(name, s) for name, s in product("AB", SHAPES)}


# --------------------------------------------------------------------------------------------------
# independent checks


def _base_rate(
    k: Coefficients, theta1: np.ndarray, theta2: np.ndarray, d1: np.ndarray, d2: np.ndarray
) -> np.ndarray:
    """θ̇0 from α0 θ̇0 + (α1 + α3 cos q2) θ̇1 + (α2 + α3 cos q2) θ̇2 = 0 (written out, not the core's)."""
    c2 = np.cos(theta2 - theta1)
    return np.asarray(-((k.alpha1 + k.alpha3 * c2) * d1 + (k.alpha2 + k.alpha3 * c2) * d2) / k.alpha0)


def assert_momentum_ivp(trajectory: Trajectory, theta0_start: float, tol: float) -> float:
    """θ0 of the plan agrees within ``tol`` [rad] with solve_ivp of the momentum equation driven by the
    plan's θ1, θ2 and their rates, at 201 instants. Returns the largest error."""

    def rhs(t: float, y: np.ndarray) -> list[float]:
        m = trajectory.evaluate(np.array([t]))
        return [float(_base_rate(K, m.theta1, m.theta2, m.d_theta1, m.d_theta2)[0])]

    t = np.linspace(0.0, trajectory.duration, 201)
    sol = solve_ivp(rhs, (0.0, trajectory.duration), [theta0_start], method="DOP853", rtol=1e-10, atol=1e-12,
                    t_eval=t)  # fmt: skip
    assert sol.success, sol.message
    err = float(np.max(np.abs(sol.y[0] - trajectory.evaluate(t).theta0)))
    assert err <= tol, f"θ0 differs from the integrated momentum equation by {err:.3g} rad"
    return err


def assert_rest_to_rest(result: PlanResult, name: str) -> None:
    """Starts and ends exactly at the request (θ0_fin the goal's) and at rest (rates, accelerations and
    torques zero) at both ends; the sampled rates satisfy the momentum equation."""
    assert result.status is PlanStatus.OK, result.message
    assert result.plan is not None
    start, goal = resolve_endpoints(TABLE1, *CASES[name])
    m = result.plan.trajectory.evaluate(np.array([0.0, result.plan.duration]))
    for got, want in ((m.theta0, (start.theta0, goal.theta0)), (m.theta1, (start.theta1, goal.theta1)),
                      (m.theta2, (start.theta2, goal.theta2))):  # fmt: skip
        assert abs(got[0] - want[0]) <= 1e-9 and abs(got[1] - want[1]) <= 1e-9
    for field in ("d_theta0", "d_theta1", "d_theta2", "dd_theta0", "dd_theta1", "dd_theta2", "tau1", "tau2"):
        assert np.all(np.abs(getattr(m, field)) <= 1e-9), field
    s = result.plan.samples
    rate = _base_rate(K, s.theta1, s.theta2, s.d_theta1, s.d_theta2)
    assert np.max(np.abs(rate - s.d_theta0)) <= 1e-12 * max(1.0, float(np.max(np.abs(s.d_theta1))))


def assert_certificate_dense(path: FamilyPath, n: int = 20001) -> None:
    """The exact certificate against dense sampling of the motion: the sampled range of w lies in the
    certificate's visited range and reaches its ends; the sampled x = cos q2 lies in [x_min, x_max] and
    comes within the grid error of both."""
    cert = path.certify()
    tau = np.linspace(0.0, 1.0, n)
    w = path.w_in + path.h * np.asarray(path.s(tau))
    eps_w = 1e-12 * max(1.0, abs(cert.w_min), abs(cert.w_max))
    assert cert.w_min - eps_w <= w.min() <= cert.w_min + 1e-7
    assert cert.w_max - 1e-7 <= w.max() <= cert.w_max + eps_w
    xi = np.linspace((cert.w_min - path.w_in) / path.h, (cert.w_max - path.w_in) / path.h, n)
    x = np.asarray(path.x(xi))
    eps_x = 1e-12 * max(1.0, abs(cert.x_min), abs(cert.x_max))
    grid_x = 1e-6 * max(1.0, abs(cert.x_min), abs(cert.x_max))
    assert cert.x_min - eps_x <= x.min() <= cert.x_min + grid_x
    assert cert.x_max - grid_x <= x.max() <= cert.x_max + eps_x
    assert cert.exact
    assert cert.satisfied == bool(np.max(np.abs(x)) < 1.0) or abs(np.max(np.abs(x)) - 1.0) < 1e-6


# --------------------------------------------------------------------------------------------------
# shapes and the family algebra


@pytest.mark.parametrize(
    ("u_degree", "w_extra", "field"),
    [(3, 0, "u_degree"), (9, 0, "u_degree"), (4, -1, "w_extra"), (4, 5, "w_extra"), (True, 0, "u_degree"),
     (4.0, 0, "u_degree"), (4, "1", "w_extra")],
)  # fmt: skip
def test_shape_refuses_out_of_range_degrees(u_degree: object, w_extra: object, field: str) -> None:
    with pytest.raises(InputError) as err:
        FamilyShape(u_degree, w_extra)  # type: ignore[arg-type]
    assert err.value.field == field
    assert "integer from" in err.value.rule


def test_family_members_are_rest_to_rest_polynomials_of_the_right_degree() -> None:
    problem = _problem("A")
    rng = np.random.default_rng(1)
    for shape in SHAPES:
        a = rng.normal(0.0, 20.0, shape.u_free)
        c = rng.normal(0.0, 30.0, shape.w_extra)
        path = FamilyPath.of(problem, shape, a, c, problem.goal.theta0)
        assert len(path.u_coefficients) == shape.u_degree + 1
        assert len(path.s_coefficients) == 6 + shape.w_extra
        s = np.polynomial.Polynomial(path.s_coefficients)
        for f, want in ((s, (0.0, 1.0)), (s.deriv(), (0.0, 0.0)), (s.deriv(2), (0.0, 0.0))):
            assert f(0.0) == pytest.approx(want[0], abs=1e-12) and f(1.0) == pytest.approx(want[1], abs=1e-9)
        u = np.polynomial.Polynomial(path.u_coefficients)
        k = problem.k
        assert u(0.0) == pytest.approx(problem.u_in, rel=1e-12)
        assert u(1.0) == pytest.approx(
            k.alpha0 * problem.goal.theta0 + problem.u_fin_rest, rel=1e-12, abs=1e-9
        )
        assert float(path.x(0.0)) == pytest.approx(math.cos(problem.q2_in), abs=1e-9)
        assert float(path.x(1.0)) == pytest.approx(math.cos(problem.q2_fin), abs=1e-9)
        # absolute coefficients in w reproduce u(w)
        w = np.linspace(problem.start.theta1, problem.goal.theta1, 7)
        assert np.polyval(path.absolute_u(), w) == pytest.approx(u((w - path.w_in) / path.h), rel=1e-9)
        assert np.polyval(path.absolute_w(DURATION), 3.0) == pytest.approx(
            path.w_in + path.h * s(0.3), rel=1e-9, abs=1e-9
        )


def test_x_is_affine_in_the_u_coefficients_and_theta0_final() -> None:
    problem = _problem("B")
    shape = FamilyShape(7, 2)
    c = (3.0, -2.0)
    xi = np.linspace(-0.2, 1.2, 31)

    def x(a: np.ndarray, theta: float) -> np.ndarray:
        return np.asarray(FamilyPath.of(problem, shape, a, c, theta).x(xi))

    rng = np.random.default_rng(2)
    a1, a2 = rng.normal(0, 10, shape.u_free), rng.normal(0, 10, shape.u_free)
    t1, t2 = 0.1, -0.3
    lam = 0.37
    mixed = x(lam * a1 + (1 - lam) * a2, lam * t1 + (1 - lam) * t2)
    assert mixed == pytest.approx(lam * x(a1, t1) + (1 - lam) * x(a2, t2), rel=1e-10, abs=1e-10)


def test_paper_member_is_the_quartic_segment() -> None:
    for name in "AB":
        problem = _problem(name)
        b4, theta = 3.0, problem.goal.theta0
        path = FamilyPath.of(problem, FamilyShape(4, 0), (b4 * problem.h**4,), (), theta)
        assert path.b4 == pytest.approx(b4, rel=1e-10)
        assert path.absolute_u() == pytest.approx(problem.path(b4, theta).absolute(), rel=1e-9, abs=1e-9)
        seg = FamilySegment(path, DURATION, theta, problem.q2_in, problem.q2_fin)
        ref = problem.segment(b4, theta, DURATION)
        t = np.linspace(0.0, DURATION, 301)
        m, r = seg.evaluate(t), ref.evaluate(t)
        for field in ("theta0", "theta1", "theta2", "d_theta0", "d_q2", "dd_theta0", "tau1", "tau2"):
            assert getattr(m, field) == pytest.approx(getattr(r, field), rel=1e-9, abs=1e-9), field
        cert, ref_cert = path.certify(), certify(problem.path(b4, theta))
        assert (cert.x_min, cert.x_max, cert.satisfied) == pytest.approx(
            (ref_cert.x_min, ref_cert.x_max, ref_cert.satisfied), abs=1e-12
        )
        assert cert.monotonic and cert.w_min == pytest.approx(
            min(problem.start.theta1, problem.goal.theta1), abs=1e-15
        )


def test_torques_satisfy_the_lagrange_equations() -> None:
    """The family's torques against generalised forces computed by finite differences of
    T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos q2 θ̇1 θ̇2): Q0 = −τ1, Q1 = τ1 − τ2, Q2 = τ2."""
    problem = _problem("A")
    path = FamilyPath.of(problem, FamilyShape(6, 3), (20.0, 5.0, -3.0), (4.0, -6.0, 2.0), problem.goal.theta0)
    seg = FamilySegment(path, DURATION, problem.goal.theta0, problem.q2_in, problem.q2_fin)
    assert path.certify().satisfied
    t = np.linspace(0.5, 9.5, 37)
    dt = 1e-5

    def momenta(tt: np.ndarray) -> np.ndarray:
        m = seg.evaluate(tt)
        c2 = np.cos(m.theta2 - m.theta1)
        return np.stack([K.alpha0 * m.d_theta0, K.alpha1 * m.d_theta1 + K.alpha3 * c2 * m.d_theta2,
                         K.alpha2 * m.d_theta2 + K.alpha3 * c2 * m.d_theta1])  # fmt: skip

    m = seg.evaluate(t)
    s2 = np.sin(m.theta2 - m.theta1)
    grad = np.stack(
        [0 * t, K.alpha3 * s2 * m.d_theta1 * m.d_theta2, -K.alpha3 * s2 * m.d_theta1 * m.d_theta2]
    )
    q = (momenta(t + dt) - momenta(t - dt)) / (2 * dt) - grad
    scale = max(np.max(np.abs(m.tau1)), np.max(np.abs(m.tau2)))
    assert q[0] == pytest.approx(-m.tau1, abs=1e-6 * scale)
    assert q[1] == pytest.approx(m.tau1 - m.tau2, abs=1e-6 * scale)
    assert q[2] == pytest.approx(m.tau2, abs=1e-6 * scale)


# --------------------------------------------------------------------------------------------------
# the exact certificate


def test_certificate_covers_the_whole_range_a_turning_w_visits() -> None:
    """A w(t) that overshoots the goal and comes back: the certificate looks beyond [w_in, w_fin], where
    |x| > 1 is caught although x is fine between w_in and w_fin."""
    problem = _problem("A")
    shape = FamilyShape(5, 1)
    path = FamilyPath.of(problem, shape, (0.0, 0.0), (400.0,), problem.goal.theta0)
    cert = path.certify()
    assert not cert.monotonic
    assert cert.w_min < min(problem.start.theta1, problem.goal.theta1) - 0.05  # overshoot beyond the goal
    assert_certificate_dense(path)
    # within [w_in, w_fin] alone this u would pass; the visited range makes it fail
    inside = np.asarray(path.x(np.linspace(0.0, 1.0, 2001)))
    found = None
    for a in np.linspace(0.0, 400.0, 81):
        trial = FamilyPath.of(problem, shape, (float(a), 0.0), (400.0,), problem.goal.theta0)
        xs_inside = np.asarray(trial.x(np.linspace(0.0, 1.0, 2001)))
        if np.max(np.abs(xs_inside)) < 1.0 and not trial.certify().satisfied:
            found = trial
            break
    assert found is not None, "expected a member that is fine on [w_in, w_fin] but not on the visited range"
    assert_certificate_dense(found)
    assert np.max(np.abs(inside)) < 1.0 or not cert.satisfied


@settings(SETTINGS, max_examples=60)  # seeded, like the other property tests
@given(
    st.sampled_from(SHAPES),
    st.lists(st.floats(-300.0, 300.0), min_size=5, max_size=5),
    st.lists(st.floats(-150.0, 150.0), min_size=4, max_size=4),
    st.sampled_from(["A", "B"]),
)
def test_certificate_agrees_with_dense_sampling(
    shape: FamilyShape, a: list[float], c: list[float], name: str
) -> None:
    problem = _problem(name)
    path = FamilyPath.of(problem, shape, a[: shape.u_free], c[: shape.w_extra], problem.goal.theta0)
    assert_certificate_dense(path)


# --------------------------------------------------------------------------------------------------
# the optimiser on the paper's examples


@pytest.mark.parametrize("name", ["A", "B"])
@pytest.mark.parametrize("objective", [Objective.MIN_TORQUE_SQUARED, Objective.MIN_PEAK_TORQUE])
def test_paper_family_gives_exactly_the_plans_of_the_optimiser(name: str, objective: Objective) -> None:
    """u_degree 4, w_extra 0 is the paper family: the same segment kind and the same numbers."""
    reference = solver.plan(*CASES[name], objective=objective, duration=DURATION)
    result = solver.plan(*CASES[name], objective=objective, duration=DURATION, u_degree=4, w_extra=0)
    assert reference.plan is not None and result.plan is not None
    assert result.plan.b4 == reference.plan.b4
    assert result.plan.coefficients == reference.plan.coefficients
    kinds = [seg.kind for seg in result.plan.trajectory.segments]
    assert kinds == [seg.kind for seg in reference.plan.trajectory.segments] == [SegmentKind.QUARTIC]
    # its member of the general algebra is the same step
    path = _path(result, name)
    assert path.absolute_u() == pytest.approx(reference.plan.coefficients, rel=1e-9, abs=1e-9)
    t = np.linspace(0.0, DURATION, 101)
    seg = FamilySegment(path, DURATION, result.plan.goal.theta0, result.plan.start.q2, result.plan.goal.q2)
    m, r = seg.evaluate(t), reference.plan.trajectory.evaluate(t)
    assert m.tau1 == pytest.approx(r.tau1, abs=1e-9) and m.theta0 == pytest.approx(r.theta0, abs=1e-9)


@pytest.mark.parametrize("name", ["A", "B"])
def test_every_member_is_rest_to_rest_and_passes_momentum_and_certificate(
    name: str, request_path: dict[tuple[str, int, int], PlanResult]
) -> None:
    start, _ = resolve_endpoints(TABLE1, *CASES[name])
    for shape in SHAPES:
        result = request_path[(name, shape.u_degree, shape.w_extra)]
        assert_rest_to_rest(result, name)
        assert result.plan is not None
        path = _path(result, name)
        assert path.certify().satisfied
        assert result.plan.certificate.satisfied and result.plan.certificate.exact
        assert_certificate_dense(path)
        assert_momentum_ivp(result.plan.trajectory, start.theta0, tol=1e-8)
        if not shape.is_paper:  # the NLP's Gauss–Legendre quadrature is the dense cost
            assert result.solver.objective == pytest.approx(result.plan.trajectory.effort(), rel=1e-6)


@pytest.mark.parametrize("name", ["A", "B"])
def test_cost_never_increases_as_n_or_k_grows(
    name: str, request_path: dict[tuple[str, int, int], PlanResult]
) -> None:
    """On the request path (each family warm-started from the paper's optimum), and along the lattice
    (each family warm-started from its best smaller neighbour, where the guarantee is by construction)."""
    cost = {}
    for n, k in product(U_DEGREES, W_EXTRAS):
        plan = request_path[(name, n, k)].plan
        assert plan is not None
        cost[(n, k)] = plan.trajectory.effort()
    for (n, k), c in cost.items():
        if n > 4:
            assert c <= cost[(n - 1, k)] * (1.0 + 1e-7), (n, k)
        if k > 0:
            assert c <= cost[(n, k - 1)] * (1.0 + 1e-7), (n, k)
    assert cost[(8, 4)] < 0.75 * cost[(4, 0)]  # the richer families pay off
    lattice = _lattice(name, Objective.MIN_TORQUE_SQUARED, U_DEGREES, W_EXTRAS)
    for (n, k), c in lattice.items():
        assert c <= cost[(n, k)] * (1.0 + 1e-6)
        for prev in ((n - 1, k), (n, k - 1)):
            if prev in lattice:
                assert c <= lattice[prev] * (1.0 + 1e-12), ((n, k), prev)


def _lattice(
    name: str, objective: Objective, ns: tuple[int, ...], ks: tuple[int, ...]
) -> dict[tuple[int, int], float]:
    """Dense costs over (n, k), each solved from the better of its smaller neighbours' optima; (4, 0) is
    the paper family's optimum as ``solver.plan`` gives it."""
    problem = _problem(name)
    limits = Limits(torque=(2.0, 1.0)) if objective is Objective.MIN_TIME else Limits()
    paper = _plan(name, FamilyShape(4, 0), objective=objective, limits=limits)
    assert paper.plan is not None, paper.message
    seed = (_path(paper, name), paper.plan.goal.theta0)
    costs = {(4, 0): dense_cost(paper.plan.trajectory.segments[0], objective, limits)}
    paths: dict[tuple[int, int], tuple[FamilyPath, float]] = {(4, 0): seed}
    for n, k in product(ns, ks):
        if (n, k) == (4, 0):
            continue
        prev = [p for p in ((n - 1, k), (n, k - 1)) if p in paths]
        best = min(prev, key=lambda p: costs[p])
        warm = FamilyStart.from_path(*paths[best])
        out = optimise_family(problem, FamilyShape(n, k), objective=objective, warm=warm, limits=limits,
                              duration=DURATION)  # fmt: skip
        assert out.success and out.path is not None, (n, k, out.status, out.detail)
        paths[(n, k)] = (out.path, out.theta0_final)
        costs[(n, k)] = out.cost
    return costs


@pytest.mark.parametrize("objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TIME])
def test_peak_objectives_improve_monotonically_along_the_lattice(objective: Objective) -> None:
    lattice = _lattice("A", objective, (4, 5, 6), (0, 1, 2))
    for (n, k), c in lattice.items():
        for prev in ((n - 1, k), (n, k - 1)):
            if prev in lattice:
                assert c <= lattice[prev] * (1.0 + 1e-12)
    assert lattice[(6, 2)] < 0.9 * lattice[(4, 0)]


@pytest.mark.parametrize(
    ("objective", "limits"),
    [
        (Objective.MIN_PEAK_TORQUE, Limits()),
        (Objective.MIN_TIME, Limits(torque=(2.0, 1.0), joint_rate=(0.5, 0.5))),
    ],
)
def test_peak_objectives_beat_the_paper_family(objective: Objective, limits: Limits) -> None:
    paper = solver.plan(*CASES["A"], objective=objective, limits=limits)
    result = _plan("A", FamilyShape(6, 2), objective=objective, limits=limits)
    assert paper.plan is not None and result.plan is not None, result.message
    assert_rest_to_rest(result, "A")
    if objective is Objective.MIN_PEAK_TORQUE:
        assert max(result.plan.peak_torque) < 0.9 * max(paper.plan.peak_torque)
        # the NLP's peak (on its peak-refined nodes) is the dense peak, to the grid's resolution
        assert result.solver.objective == pytest.approx(max(result.plan.peak_torque), rel=1e-3)
    else:
        assert result.plan.duration < 0.95 * paper.plan.duration
        assert result.solver.objective == pytest.approx(result.plan.duration, rel=1e-3)
        assert max(
            p / lim for p, lim in zip(result.plan.peak_torque, (2.0, 1.0), strict=True)
        ) == pytest.approx(1.0, rel=1e-6) or max(
            p / lim for p, lim in zip(result.plan.peak_joint_rate, (0.5, 0.5), strict=True)
        ) == pytest.approx(1.0, rel=1e-6)
    _assert_within(result, limits)
    start, _ = resolve_endpoints(TABLE1, *CASES["A"])
    assert_momentum_ivp(result.plan.trajectory, start.theta0, tol=1e-8)


def _assert_within(result: PlanResult, limits: Limits) -> None:
    assert result.plan is not None
    for peaks, lims in (
        (result.plan.peak_torque, limits.torque),
        (result.plan.peak_joint_rate, limits.joint_rate),
    ):
        if lims is not None:
            assert all(p <= lim * (1 + 1e-6) for p, lim in zip(peaks, lims, strict=True))


@pytest.mark.parametrize("which", ["torque", "joint_rate"])
def test_torque_and_rate_limits_hold_for_min_torque_squared(which: str) -> None:
    free = _plan("B", FamilyShape(6, 2))
    assert free.plan is not None
    (t1, t2), (r1, r2) = free.plan.peak_torque, free.plan.peak_joint_rate
    limits = (
        Limits(torque=(0.9 * t1, 0.9 * t2))
        if which == "torque"
        else Limits(joint_rate=(0.97 * r1, 0.97 * r2))
    )
    result = _plan("B", FamilyShape(6, 2), limits=limits)
    assert result.plan is not None, result.message
    assert_rest_to_rest(result, "B")
    _assert_within(result, limits)
    assert result.plan.trajectory.effort() > free.plan.trajectory.effort()


def test_window_frees_the_final_attitude() -> None:
    start, goal = resolve_endpoints(TABLE1, *CASES["A"])
    window = solver.AttitudeWindow(goal.theta0 - 0.2, goal.theta0 + 0.2)
    fixed = _plan("A", FamilyShape(6, 1))
    free = _plan("A", FamilyShape(6, 1), goal_attitude=window)
    assert fixed.plan is not None and free.plan is not None
    assert window.lo <= free.plan.goal.theta0 <= window.hi
    m = free.plan.trajectory.evaluate(np.array([free.plan.duration]))
    assert m.theta0[0] == pytest.approx(free.plan.goal.theta0, abs=1e-9)
    assert free.plan.trajectory.effort() <= fixed.plan.trajectory.effort() * (1 + 1e-9)
    assert_momentum_ivp(free.plan.trajectory, start.theta0, tol=1e-8)


def test_refusals_and_statuses() -> None:
    problem = _problem("A")
    warm = FamilyStart.from_b4(problem, 0.0, problem.goal.theta0)
    for shape, objective in ((FamilyShape(5, 0), Objective.FIXED_B4), (FamilyShape(5, 0), Objective.MIN_TIME),
                             (FamilyShape(4, 0), Objective.MIN_TORQUE_SQUARED)):  # fmt: skip
        with pytest.raises(InputError):
            optimise_family(
                problem, shape, objective=objective, warm=warm, limits=Limits(), duration=DURATION
            )
    with pytest.raises(InputError):
        FamilyStart((1.0, 2.0, 3.0), (), 0.0).padded(FamilyShape(5, 0))
    # an elbow sign change and a singular end are refused with the planner's statuses
    r = math.radians
    flip = (solver.JointConfig(0, 0, r(30)), solver.JointConfig(0, r(40), r(-10)))
    result = solver.plan(*flip, u_degree=5, w_extra=1, method=solver.Method.SINGLE_STEP)
    assert result.status is PlanStatus.ELBOW_SIGN_CHANGE and result.plan is None
    singular_start, goal = resolve_endpoints(
        TABLE1, solver.JointConfig(0, 0, 0), solver.JointConfig(0, r(30), r(60))
    )
    bounds = solver.base_rotation_bounds(TABLE1, singular_start, goal)
    goal = solver.JointConfig(0.5 * (bounds.tight.lo + bounds.tight.hi), goal.theta1, goal.theta2)
    result = solver.plan(singular_start, goal, u_degree=5, w_extra=1, method=solver.Method.SINGLE_STEP)
    assert result.status is PlanStatus.SINGULAR_ENDPOINT and result.plan is None
    # outside the bounds (cycles not allowed): refused before any solve
    result = solver.plan(
        CASES["A"][0], solver.JointConfig(r(170), r(-60), r(30)), u_degree=6, w_extra=2, allow_cycles=False
    )
    assert result.status is PlanStatus.OUTSIDE_BOUNDS and result.solver.status == "not_run"
    # limits no family member meets
    result = _plan("A", FamilyShape(6, 2), limits=Limits(torque=(0.05, 0.05)))
    assert result.status in (PlanStatus.LIMITS_INFEASIBLE, PlanStatus.SOLVER_FAILED)
    assert result.plan is None


def test_iteration_limit_is_a_solver_failure_not_a_timeout() -> None:
    """Issue 11 item 3: IPOPT stopping at its iteration limit is SOLVER_FAILED (a retry fails the same
    way), with IPOPT's own status in the message and the statistics; SOLVER_TIMEOUT means time ran out."""
    tight = solver.SolverSettings(max_iter=1)
    result = solver.plan(*CASES["B"], u_degree=8, w_extra=4, settings=tight, method=solver.Method.SINGLE_STEP)
    assert result.status is PlanStatus.SOLVER_FAILED and result.plan is None
    assert result.solver.status == "Maximum_Iterations_Exceeded"
    assert "Maximum_Iterations_Exceeded" in result.message


def test_nlp_is_built_once_per_structure() -> None:
    _plan("A", FamilyShape(7, 3))
    builds = family_solver_builds()
    for name in ("A", "B", "A"):
        assert _plan(name, FamilyShape(7, 3)).success
    assert family_solver_builds() == builds


def test_plan_holds_the_family_segment() -> None:
    result = _plan("B", FamilyShape(6, 2), samples=51)
    assert result.plan is not None
    seg = result.plan.trajectory.segments[0]
    assert isinstance(seg, FamilySegment)
    assert seg.kind in tuple(solver.segments.SegmentKind)
    assert len(result.plan.samples) == 51
    assert result.plan.b4 is None and len(result.plan.coefficients) == 7
    assert result.plan.coefficients == pytest.approx(seg.path.absolute_u())
    assert seg.theta0_end == pytest.approx(result.plan.goal.theta0)
    assert (seg.q2_start, seg.q2_end) == pytest.approx((result.plan.start.q2, result.plan.goal.q2))
    # a three-segment trajectory with it in the middle evaluates consistently
    traj = Trajectory((seg, seg, seg))
    m = traj.evaluate(np.array([seg.duration + 1.0]))
    assert m.theta1[0] == pytest.approx(seg.evaluate(np.array([1.0])).theta1[0])


@pytest.mark.parametrize("objective", [Objective.MIN_PEAK_TORQUE, Objective.MIN_TIME])
def test_a_family_is_never_worse_than_the_paper_step_it_starts_from(objective: Objective) -> None:
    """The (5, 0) family starts from the paper family's optimum, a member of it, and keeps it when IPOPT
    ends worse on the dense grid. A seeded random request (bench/cases.py, seed 5, the 13th) where it
    ends worse, by 4.5e-6 in peak torque and 2.2e-6 in min_time's duration: the warm start's check
    counted its epigraph rows at P = 0, so the peak objectives never kept it. Now the (5, 0) plan is no
    worse than the paper plan (to 1e-9)."""
    start = JointConfig(0.8699221883733006, 0.5257444245291603, 3.219671203375044)
    goal = JointConfig(1.2376631181354774, -0.16485632217444834, 2.7050684469969033)
    limits = Limits(torque=(1.0, 1.0)) if objective is Objective.MIN_TIME else Limits()

    def value(u_degree: int) -> float:
        plan = ok_plan(solver.plan(start, goal, objective=objective, limits=limits, u_degree=u_degree,
                                   method=Method.SINGLE_STEP))  # fmt: skip
        return plan.duration if objective is Objective.MIN_TIME else max(plan.peak_torque)

    assert value(5) <= value(4) * (1.0 + 1e-9)
