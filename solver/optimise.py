"""The optimiser: b4 (and θ0_fin when free) chosen by CasADi/IPOPT for one of the objectives.

Each NLP is built once per structure (objective, which limits are present, grid sizes) with the
system's α values, the boundary values and the limits as parameters, cached, and re-solved per
request from the feasibility map's interior point. The torques are those of the core
(:mod:`solver.dynamics`, :mod:`solver.polynomial`) applied to CasADi expressions. After every solve the
exact certificate is run; a solution that fails it is not a success.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from solver.bounds import Interval
from solver.certificate import Certificate
from solver.dynamics import arm_loads, elbow_rates
from solver.joint_limits import XBand
from solver.model import Coefficients
from solver.nlp import (
    Nlp,
    Params,
    Run,
    balanced_duration,
    cached,
    coarse_options,
    expired,
    plan_status,
    slot_options,
    solve_stages,
)
from solver.nlp import solver_builds as _solver_builds
from solver.nlp_step import (
    edge_flags,
    edge_rows,
    epigraph_start,
    pack_step,
    peak_grid,
    q1_window,
    ranges_broken,
    shoulder_angle,
    step_params,
    x_window,
)
from solver.objectives import NlpRefs, criterion
from solver.polynomial import QuarticPath, quintic
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.result import PlanStatus, SolverStats
from solver.segments import QuarticSegment, Trajectory
from solver.single_step import SingleStepProblem
from solver.slot_rows import PER_CURVE, X_SLOTS, curve_count, peak_squares, slot_count, x_extremes
from solver.step_rescue import into_exact_interval, range_miss, scalar_search
from solver.step_slots import SCAN, SlotCurves, XSlots, solve_slots

FloatArray = np.ndarray[Any, np.dtype[np.float64]]

__all__ = ["QUADRATURE_TOL", "OptimiseOutcome", "optimise_single_step", "peak_grid", "solver_builds"]


#: The exact path's ∫τ² (Gauss–Legendre) must agree with the core's dense one this closely (relative).
QUADRATURE_TOL = 1e-6


@dataclass(frozen=True)
class OptimiseOutcome:
    """Result of one optimisation: status, the chosen (b4, θ0_fin), the duration [s] (the shortest one
    for ``min_time``), the exact certificate and the solver statistics."""

    status: PlanStatus
    detail: str
    b4: float
    theta0_final: float
    duration: float
    certificate: Certificate | None
    stats: SolverStats


@dataclass(frozen=True)
class _Structure:
    objective: Objective
    torque_limits: bool
    rate_limits: bool
    grid: int
    time_grid: int
    q1_range: bool = False  # rows q1_lo <= θ1 − θ0 <= q1_hi on the time grid
    ranges: bool = False  # joint ranges or a keep-out disc: the end rows of solver.nlp_step.edge_rows
    # θ0_fin fixed (solver.step_slots): b4 boxed in its exact interval, no x rows, the torque rows at
    # ``time_grid`` slots, ∫τ² on ``quadrature`` uniform nodes of its own
    exact: bool = False
    quadrature: int = 0
    x_slots: int = 0  # exact with θ0_fin free: rows for x at these ω slots (solver.step_slots)


class _Nlp:
    """One cached IPOPT solver (:class:`solver.nlp.Nlp`, with its lock) and its helper function."""

    def __init__(self, key: _Structure, settings: SolverSettings) -> None:
        self.key = key
        z = ca.SX.sym("z", 3)  # (b4 / b4_scale, θ0_fin, epigraph value P)
        own_slots = curve_count(key.rate_limits) * PER_CURVE if key.exact else 0
        self.params = params = step_params(key.time_grid, own_slots=own_slots, x_nodes=key.x_slots)
        p = params.sym
        torques, rates, xs, cost_sq, q1, slopes, squares = _profiles(
            z, params, key.grid, key.quadrature, estimated=key.exact, rates=key.rate_limits
        )
        if key.x_slots:
            x_top, x_bottom = _x_rows(z, params)
        tau1, tau2 = torques
        rate1, rate2 = rates
        tref1, tref2 = params["torque_ref"][0], params["torque_ref"][1]
        tlim1, tlim2 = params["torque_limit"][0], params["torque_limit"][1]
        rlim1, rlim2 = params["rate_limit"][0], params["rate_limit"][1]
        g: list[Any] = [] if key.exact else [xs - params["x_hi"], params["x_lo"] - xs]  # <= 0
        if key.x_slots:
            g += [x_top - params["x_hi"], params["x_lo"] - x_bottom]
        if key.q1_range:
            g += [params["q1_range"][0] - q1, q1 - params["q1_range"][1]]
        if key.ranges:
            g += edge_rows(_symbolic_k(params), params, slopes)
        # Epigraph in squares (solver.objectives): P >= (τ_j / ref_j)² per instant and joint, peak √P.
        crit = criterion(key.objective)
        refs = NlpRefs((tref1, tref2), (tlim1, tlim2), (rlim1, rlim2))
        obj: Any = z[2] if crit.epigraph else crit.integral_objective(lambda: cost_sq)
        peaks = crit.peak_terms(torques, rates, refs, key.rate_limits)
        limit_rows = crit.limit_terms(torques, rates, refs, key.torque_limits, key.rate_limits)
        self.rows: ca.Function | None = None
        if squares is not None:  # the slots' rows (solver.slot_rows)
            tau_sq, rate_sq = (squares[0], squares[1]), (squares[2], squares[3])
            peaks = crit.squared_peak_terms(tau_sq, rate_sq, refs, key.rate_limits)
            limit_rows = crit.squared_limit_terms(tau_sq, rate_sq, refs, key.torque_limits, key.rate_limits)
            self.rows = ca.Function("rows", [z, p], [ca.horzcat(*squares).T])
        g += [t - z[2] for t in peaks] + limit_rows
        gg = ca.vertcat(*g)
        self.n_g = int(gg.shape[0])
        # a solve takes ~10 iterations of ~0.1 ms: the deadline is looked at every 4th
        nlp = {"x": z, "p": p, "f": obj, "g": gg}
        options = slot_options(settings.ipopt_options()) if key.exact else settings.ipopt_options()
        self.nlp = Nlp(f"ffplan_{key.objective.value}", nlp, options, check_every=4)
        # the uniform-node stage of a peak objective only locates the peaks (solve_stages); the
        # integral objective has no such stage
        self.coarse: Nlp | None = None
        if key.objective is not Objective.MIN_TORQUE_SQUARED and not key.exact:
            self.coarse = Nlp(f"ffplan_{key.objective.value}_coarse", nlp,
                              coarse_options(settings.ipopt_options()), check_every=4)  # fmt: skip
        self.lock = self.nlp.lock
        self.profile = ca.Function("profile", [z, p], [ca.vertcat(tau1, tau2), ca.vertcat(rate1, rate2)])
        #: exact: the objective (the largest peak term for an epigraph) and the largest limit term at
        #: the slots, at SCAN points z at once (solver.step_slots)
        self.scan: ca.Function | None = None
        if key.exact:
            s_obj = ca.mmax(ca.vertcat(*peaks)) if crit.epigraph else obj
            s_viol = ca.mmax(ca.vertcat(*limit_rows)) if limit_rows else ca.SX(-1.0)
            merit = ca.Function("merit", [z, p], [s_obj, s_viol])
            self.scan = merit.map("scan", "serial", SCAN, [1], [])


def _symbolic_k(params: Params) -> Coefficients:
    """The system's coefficients as the NLP's parameters (α0..α3; the geometry is unused)."""
    alpha = params["alpha"]
    return Coefficients(alpha[0], alpha[1], alpha[2], alpha[3], 0.0, 0.0, 0.0, 0.0, 0.0)


def _profiles(
    z: Any, params: Params, grid: int, quadrature: int = 0, estimated: bool = False, rates: bool = False
) -> tuple[Any, Any, Any, Any, Any, tuple[Any, Any], list[Any] | None]:
    """Symbolic torques and joint rates on the time grid, x on the constraint grid, ∫(τ1² + τ2²) dt
    (Simpson on the time grid, or on ``quadrature`` Gauss–Legendre nodes of its own when > 0), the shoulder
    angle q1 on the time grid, dx/dw at both ends and, when ``estimated``, the squares of τ1, τ2, q̇1,
    q̇2 estimated at their peaks near the slots ``taus`` (:func:`solver.step_slots.peak_squares`)."""
    k = _symbolic_k(params)
    w_in, h, u_in, v_in, v_fin = (params[n] for n in ("w_in", "h", "u_in", "v_in", "v_fin"))
    u_fin_rest, sigma, b4_scale, duration = (
        params[n] for n in ("u_fin_rest", "sigma", "coef_scale", "duration")
    )
    b4 = z[0] * b4_scale
    u_fin = k.alpha0 * z[1] + u_fin_rest
    path = QuarticPath.through(k, w_in, w_in + h, u_in, u_fin, v_in, v_fin, b4)

    def at(taus: Any) -> tuple[Any, Any, Any, Any, Any, Any, Any]:
        s, ds, dds = quintic(taus)
        omega = h * s
        d_omega = h * ds / duration
        dd_omega = h * dds / duration**2
        x, dx, ddx = path.x(omega)
        s2 = sigma * ca.sqrt(ca.fmax(1.0 - x * x, 1e-12))
        d_q2, dd_q2 = elbow_rates(x, dx, ddx, s2, d_omega, dd_omega)
        _, tau1, tau2, d_q1 = arm_loads(k, x, s2, d_omega, dd_omega, d_q2, dd_q2)
        return omega, x, s2, tau1, tau2, d_q1, d_q2

    omega, x, s2, tau1, tau2, d_q1, d_q2 = at(params["taus"])
    if quadrature:
        nodes, weights = np.polynomial.legendre.leggauss(quadrature)
        _, _, _, q_tau1, q_tau2, _, _ = at(ca.DM(0.5 * (nodes + 1.0)))
        cost_sq = duration * ca.dot(ca.DM(0.5 * weights), q_tau1 * q_tau1 + q_tau2 * q_tau2)
    else:
        cost_sq = duration * ca.dot(ca.DM(_simpson(params.sizes["taus"])), tau1 * tau1 + tau2 * tau2)
    uniform = h * ca.DM(np.arange(1, grid + 1) / (grid + 1))
    xs = ca.vertcat(path.x(uniform)[0], x[1:-1])
    q1 = shoulder_angle(k, w_in + omega, path.u(omega), x, s2)
    peaks = None
    if estimated:
        peaks = peak_squares(lambda t: at(t)[3:], params["taus"], params["slot_own"], rates)
    return (tau1, tau2), (d_q1, d_q2), xs, cost_sq, q1, (path.x(0.0)[1], path.x(h)[1]), peaks


def _x_rows(z: Any, params: Params) -> tuple[Any, Any]:
    """x = cos q2 estimated at its maxima and minima near the slots ``xis`` (normalised ω;
    :func:`solver.step_slots.x_extremes`)."""
    k = _symbolic_k(params)
    w_in, h, u_in, v_in, v_fin = (params[n] for n in ("w_in", "h", "u_in", "v_in", "v_fin"))
    u_fin = k.alpha0 * z[1] + params["u_fin_rest"]
    path = QuarticPath.through(k, w_in, w_in + h, u_in, u_fin, v_in, v_fin, z[0] * params["coef_scale"])
    return x_extremes(lambda xi: path.x(h * xi)[0], params["xis"], params["x_own"])


def _simpson(n: int) -> np.ndarray[Any, np.dtype[np.float64]]:
    """Composite Simpson weights on n (odd) uniform points of [0, 1]; trapezoid if n is even."""
    w = np.ones(n)
    if n % 2 == 1 and n >= 3:
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        return w / (3.0 * (n - 1))
    w[0] = w[-1] = 0.5
    return w / (n - 1)


def solver_builds() -> int:
    """How many NLPs have been built in this process (for tests: a solver is never built per request)."""
    return _solver_builds("paper")


def _nlp(key: _Structure, settings: SolverSettings) -> _Nlp:
    """The cached NLP for this structure and settings, built on first use (once, even under threads)."""
    return cached("paper", (key, settings), lambda ks: _Nlp(*ks))


def optimise_single_step(
    problem: SingleStepProblem,
    *,
    objective: Objective,
    window: AttitudeWindow | None,
    theta_range: Interval | None,
    start_point: tuple[float, float],
    limits: Limits,
    duration: float,
    fixed_b4: float | None,
    settings: SolverSettings,
    b4_range: Interval | None = None,
) -> OptimiseOutcome:
    """Choose (b4, θ0_fin) for ``objective``; θ0_fin is fixed at the goal's unless ``window`` frees it
    (within ``theta_range``, the LP's reachable range), and b4 is fixed when ``fixed_b4`` is given.

    Peak objectives are solved twice: on a uniform time grid, then with part of the grid moved onto
    the local maxima of the first solution's torques (found on the core's dense grid), warm-started;
    so the peak is measured where it is, at the cost of a few extra iterations.

    With θ0_fin fixed, no q1 range and ``b4_range`` (the exact b4 interval of the problem, with its
    band) given, b4 is boxed instead in the exact interval that keeps x ``settings.margin`` inside the
    band, as the x rows do (no rows for x), and the torque and rate rows are imposed at a few instants
    only, verified on the dense grid (:func:`solver.step_slots.solve_slots`).
    """
    # the active-set NLP (solver.step_slots) unless a q1 range or a given b4: with θ0_fin fixed, b4 is
    # boxed in the exact interval that keeps x ``margin`` inside the band; with a window, x has rows at
    # its extremes, and the scan runs over that interval at the start's θ0_fin
    shrunk = XBand(*x_window(problem, settings.margin))
    box = None
    if fixed_b4 is None and limits.q1 is None:
        if window is None and b4_range is not None and b4_range.hi > b4_range.lo:
            if math.isfinite(b4_range.lo) and math.isfinite(b4_range.hi):
                inside = 0.5 * (b4_range.lo + b4_range.hi)
                box = problem.exact_b4_interval(problem.goal.theta0, inside=inside, band=shrunk)
        elif window is not None and math.isfinite(start_point[1]):
            box = problem.exact_b4_interval(start_point[1], band=shrunk)
    exact = box is not None and math.isfinite(box.lo) and math.isfinite(box.hi) and box.hi > box.lo
    odd_grid = settings.time_grid if settings.time_grid % 2 == 1 else settings.time_grid + 1
    key = _Structure(
        objective=Objective.MIN_PEAK_TORQUE if objective is Objective.FIXED_B4 else objective,
        torque_limits=limits.torque is not None,
        rate_limits=limits.joint_rate is not None,
        grid=settings.grid,
        time_grid=slot_count(limits.joint_rate is not None) if exact else odd_grid,
        q1_range=limits.q1 is not None,
        ranges=limits.has_ranges and not exact,
        exact=exact,
        quadrature=odd_grid if exact and objective is Objective.MIN_TORQUE_SQUARED else 0,
        x_slots=X_SLOTS if exact and window is not None else 0,
    )
    nlp = _nlp(key, settings)
    a_aff, _, _ = problem.x_affine(problem.h * np.linspace(0.0, 1.0, 21)[1:-1])
    b4_scale = 1.0 / (float(np.max(np.abs(a_aff))) or 1.0)
    tref = limits.torque if limits.torque is not None else (1.0, 1.0)
    rlim = limits.joint_rate if limits.joint_rate is not None else (1.0, 1.0)

    packed: dict[tuple[float, float], list[float]] = {}  # by (margin, t_nlp), the instants aside
    at = nlp.params.offsets["taus"]

    def params(
        margin: float,
        taus: np.ndarray[Any, np.dtype[np.float64]],
        own: Any = None,
        x: tuple[Any, Any] | None = None,
    ) -> list[float]:
        base = packed.get((margin, t_nlp))
        if base is None:
            xw = x_window(problem, margin)
            q1 = q1_window(problem, limits.q1, margin, goal_fixed=window is None)
            edges = edge_flags(problem, limits.q1, goal_fixed=window is None, near=margin)
            zeros = np.zeros(key.time_grid)
            base = pack_step(nlp.params, problem, b4_scale, t_nlp, xw, tref, rlim, zeros, q1, edges)
            packed[(margin, t_nlp)] = base
        out = list(base)
        out[at : at + key.time_grid] = np.asarray(taus, dtype=float).tolist()
        if own is not None:
            flags = nlp.params.offsets["slot_own"]
            out[flags : flags + own.size] = np.asarray(own, dtype=float).tolist()
        if x is not None:
            for name, values in zip(("xis", "x_own"), x, strict=True):
                flags = nlp.params.offsets[name]
                out[flags : flags + len(values)] = np.asarray(values, dtype=float).tolist()
        return out

    if window is None:
        t_lo = t_hi = problem.goal.theta0
    else:
        lo = theta_range.lo if theta_range is not None else window.lo
        hi = theta_range.hi if theta_range is not None else window.hi
        t_lo, t_hi = max(window.lo, lo), min(window.hi, hi)
        if t_hi < t_lo:  # a window narrower than the LP's tolerance (down to a single attitude)
            t_lo = t_hi = min(max(0.5 * (t_lo + t_hi), window.lo), window.hi)
    z_fix = None if fixed_b4 is None else fixed_b4 / b4_scale
    lbx = [-ca.inf if z_fix is None else z_fix, t_lo, 0.0]
    ubx = [ca.inf if z_fix is None else z_fix, t_hi, ca.inf]
    z0 = [start_point[0] / b4_scale if z_fix is None else z_fix, min(max(start_point[1], t_lo), t_hi), 0.0]
    uniform = np.linspace(0.0, 1.0, key.time_grid)
    peak_objective = key.objective is not Objective.MIN_TORQUE_SQUARED
    run = Run()
    limited = limits.torque is not None or limits.joint_rate is not None
    t_nlp = duration  # the duration the NLP sees: rescaled when the optimum does not depend on it
    if objective is Objective.MIN_TIME or not limited:
        tau0, rate0 = nlp.profile(z0, params(settings.margin, uniform))
        p0 = epigraph_start(
            Objective.MIN_TIME, np.asarray(tau0), np.asarray(rate0), tref, rlim, key.rate_limits
        )
        t_nlp = balanced_duration(duration, p0)
    start_z = list(z0)

    def epigraph(x0: list[float], p: list[float]) -> list[float]:
        tau0, rate0 = nlp.profile(x0, p)
        x0[2] = epigraph_start(objective, np.asarray(tau0), np.asarray(rate0), tref, rlim, key.rate_limits)
        return x0

    def b4_of(z: FloatArray) -> float:
        # IPOPT may relax bounds by ~1e-8: b4 exactly when fixed
        return float(z[0] * b4_scale) if fixed_b4 is None else float(fixed_b4)

    def refine(z: FloatArray) -> Any:
        # the refined grid of peak_grid for the quartic step at z
        seg = problem.segment(b4_of(z), min(max(float(z[1]), t_lo), t_hi), 1.0)
        if not isinstance(seg, QuarticSegment):
            return np.linspace(0.0, 1.0, key.time_grid)
        return peak_grid(seg, key.time_grid, tref, rlim, key.rate_limits)

    def certified(z: FloatArray) -> bool:
        b4, theta0_final = b4_of(z), min(max(float(z[1]), t_lo), t_hi)
        cert = problem.certificate(b4, theta0_final)
        if not cert.satisfied or not limits.has_ranges:
            return cert.satisfied
        return not ranges_broken(problem, limits, problem.segment(b4, theta0_final, 1.0), cert)

    if exact:
        assert box is not None and nlp.rows is not None
        scan_box = (box.lo / b4_scale, box.hi / b4_scale)
        if window is None:
            lbx[0], ubx[0] = scan_box
        rows = peak_objective or limited

        def path_of(z: FloatArray) -> QuarticPath:
            return problem.path(b4_of(z), min(max(float(z[1]), t_lo), t_hi))

        x_slots = XSlots(path_of, shrunk) if key.x_slots else None
        z = solve_slots(
            nlp.nlp, run, settings.deadline, start=list(start_z), box=scan_box, scan=nlp.scan,
            segment=lambda z: problem.segment(b4_of(z), min(max(float(z[1]), t_lo), t_hi), t_nlp),
            rows=nlp.rows, curves=SlotCurves(tref, rlim, key.rate_limits) if rows else None,
            x_slots=x_slots, epigraph=epigraph, bounds={"lbx": lbx, "ubx": ubx, "ubg": 0.0},
            params=lambda taus, own, x: params(settings.margin, taus, own, x),
        )  # fmt: skip
    else:
        z = solve_stages(
            nlp.nlp, run, settings.deadline, margin=settings.margin, start=lambda _z: list(start_z),
            params=lambda m, taus: params(m, uniform if taus is None else taus),
            refine=refine if peak_objective else None, epigraph=epigraph, accept=certified,
            bounds={"lbx": lbx, "ubx": ubx, "ubg": 0.0}, coarse=nlp.coarse,
        )  # fmt: skip
    b4 = b4_of(z)
    theta0_final = min(max(float(z[1]), t_lo), t_hi)  # back into the window (IPOPT relaxes bounds)
    status, detail = plan_status(run.status, limited=limited or limits.has_ranges)
    if status is PlanStatus.OK and not np.all(np.isfinite(z)):
        status, detail = PlanStatus.SOLVER_FAILED, "IPOPT returned a non-finite point"
    # IPOPT gave up on its own (not at the request's iteration or time limit, which are answers), or
    # a later round of the active-set loop did not converge (its slots on a torque spike near the end
    # of the b4 box: the first round converged, so the limit is not the request's)
    later_round = exact and len(run.solves) > 1 and run.stats.status == "Maximum_Iterations_Exceeded"
    gave_up = (
        status in (PlanStatus.SOLVER_FAILED, PlanStatus.LIMITS_INFEASIBLE, PlanStatus.NO_SINGLE_STEP_SOLUTION)
        and (
            run.stats.status not in ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded") or later_round
        )
        and fixed_b4 is None
        and not expired(settings.deadline)
    )
    if status is PlanStatus.OK and exact and objective is Objective.MIN_TORQUE_SQUARED and run.solves:
        # the NLP's quadrature against the core's dense ∫τ² (a torque spike between the nodes, e.g.
        # near a singular elbow, makes the NLP's optimum no optimum): the bounded search answers then
        nlp_cost = criterion(objective).from_nlp(run.solves[-1].f, t_nlp, duration)
        dense = Trajectory((problem.segment(b4, theta0_final, duration),)).effort()
        gave_up = not abs(nlp_cost - dense) <= QUADRATURE_TOL * abs(dense)
    if gave_up:
        rescued = scalar_search(problem, objective, window, duration, limits, run.stats)
        if rescued is not None:
            b4, final, cert, stats = rescued
            return OptimiseOutcome(PlanStatus.OK, "", b4, problem.goal.theta0, final, cert, stats)
    if status is not PlanStatus.OK:
        tries = [(b4, theta0_final), (b4_of(np.asarray(start_z)), start_z[1])]
        status, detail = range_miss(problem, limits, tries, status, detail)
        return OptimiseOutcome(status, detail, b4, theta0_final, duration, None, run.stats)
    cert = problem.certificate(b4, theta0_final)
    if not cert.satisfied and fixed_b4 is None:
        # the grid missed a violation between its nodes: a b4 of the exact interval near the optimum's
        # is a step that may be flown (a neighbour of the optimum, not a new optimum)
        b4, cert = into_exact_interval(problem, b4, theta0_final, cert)
    if not cert.satisfied:
        detail = f"the optimum fails the exact certificate (x in [{cert.x_min:.6g}, {cert.x_max:.6g}])"
        return OptimiseOutcome(PlanStatus.SOLVER_FAILED, detail, b4, theta0_final, duration, cert, run.stats)
    final_duration = duration
    if objective is Objective.MIN_TIME:
        step = Trajectory((problem.segment(b4, theta0_final, duration),))
        final_duration = step.shortest_duration(limits.torque, limits.joint_rate)
    return OptimiseOutcome(PlanStatus.OK, "", b4, theta0_final, final_duration, cert, run.stats)
