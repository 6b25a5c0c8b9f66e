"""The optimiser: b4 (and θ0_fin when free) chosen by CasADi/IPOPT for one of the objectives.

Each NLP is built once per structure (objective, which limits are present, grid sizes) with the
system's α values, the boundary values and the limits as parameters, cached, and re-solved per
request from the feasibility map's interior point. The torques are those of the core
(:mod:`solver.dynamics`, :mod:`solver.polynomial`) applied to CasADi expressions. After every solve the
exact certificate is run; a solution that fails it is not a success.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from solver.bounds import Interval
from solver.certificate import Certificate
from solver.dynamics import arm_loads, elbow_rates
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
    solve_stages,
)
from solver.nlp import solver_builds as _solver_builds
from solver.nlp_step import (
    edge_flags,
    edge_rows,
    pack_step,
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
from solver.segments import QuarticSegment, Segment, Trajectory
from solver.single_step import SingleStepProblem
from solver.step_rescue import into_exact_interval, range_miss, scalar_search

FloatArray = np.ndarray[Any, np.dtype[np.float64]]

__all__ = ["OptimiseOutcome", "optimise_single_step", "peak_grid", "solver_builds"]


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


class _Nlp:
    """One cached IPOPT solver (:class:`solver.nlp.Nlp`, with its lock) and its helper function."""

    def __init__(self, key: _Structure, settings: SolverSettings) -> None:
        self.key = key
        z = ca.SX.sym("z", 3)  # (b4 / b4_scale, θ0_fin, epigraph value P)
        self.params = params = step_params(key.time_grid)
        p = params.sym
        torques, rates, xs, cost_sq, q1, slopes = _profiles(z, params, key.grid)
        tau1, tau2 = torques
        rate1, rate2 = rates
        tref1, tref2 = params["torque_ref"][0], params["torque_ref"][1]
        tlim1, tlim2 = params["torque_limit"][0], params["torque_limit"][1]
        rlim1, rlim2 = params["rate_limit"][0], params["rate_limit"][1]
        g: list[Any] = [xs - params["x_hi"], params["x_lo"] - xs]  # <= 0
        if key.q1_range:
            g += [params["q1_range"][0] - q1, q1 - params["q1_range"][1]]
        if key.ranges:
            g += edge_rows(_symbolic_k(params), params, slopes)
        # Epigraph in squares (solver.objectives): P >= (τ_j / ref_j)² per instant and joint, peak √P.
        crit = criterion(key.objective)
        refs = NlpRefs((tref1, tref2), (tlim1, tlim2), (rlim1, rlim2))
        obj: Any = z[2] if crit.epigraph else crit.integral_objective(lambda: cost_sq)
        g += [t - z[2] for t in crit.peak_terms(torques, rates, refs, key.rate_limits)]
        g += crit.limit_terms(torques, rates, refs, key.torque_limits, key.rate_limits)
        gg = ca.vertcat(*g)
        self.n_g = int(gg.shape[0])
        # a solve takes ~10 iterations of ~0.1 ms: the deadline is looked at every 4th
        nlp = {"x": z, "p": p, "f": obj, "g": gg}
        self.nlp = Nlp(f"ffplan_{key.objective.value}", nlp, settings.ipopt_options(), check_every=4)
        # the uniform-node stage of a peak objective only locates the peaks (solve_stages); the
        # integral objective has no such stage
        self.coarse: Nlp | None = None
        if key.objective is not Objective.MIN_TORQUE_SQUARED:
            self.coarse = Nlp(f"ffplan_{key.objective.value}_coarse", nlp,
                              coarse_options(settings.ipopt_options()), check_every=4)  # fmt: skip
        self.lock = self.nlp.lock
        self.profile = ca.Function("profile", [z, p], [ca.vertcat(tau1, tau2), ca.vertcat(rate1, rate2)])


def _symbolic_k(params: Params) -> Coefficients:
    """The system's coefficients as the NLP's parameters (α0..α3; the geometry is unused)."""
    alpha = params["alpha"]
    return Coefficients(alpha[0], alpha[1], alpha[2], alpha[3], 0.0, 0.0, 0.0, 0.0, 0.0)


def _profiles(z: Any, params: Params, grid: int) -> tuple[Any, Any, Any, Any, Any, tuple[Any, Any]]:
    """Symbolic torques and joint rates on the time grid, x on the constraint grid, ∫(τ1² + τ2²) dt,
    the shoulder angle q1 on the time grid and dx/dw at both ends."""
    k = _symbolic_k(params)
    w_in, h, u_in, v_in, v_fin = (params[n] for n in ("w_in", "h", "u_in", "v_in", "v_fin"))
    u_fin_rest, sigma, b4_scale, duration = (
        params[n] for n in ("u_fin_rest", "sigma", "coef_scale", "duration")
    )
    b4 = z[0] * b4_scale
    u_fin = k.alpha0 * z[1] + u_fin_rest
    path = QuarticPath.through(k, w_in, w_in + h, u_in, u_fin, v_in, v_fin, b4)
    time_grid = params.sizes["taus"]
    s, ds, dds = quintic(params["taus"])
    omega = h * s
    d_omega = h * ds / duration
    dd_omega = h * dds / duration**2
    x, dx, ddx = path.x(omega)
    s2 = sigma * ca.sqrt(ca.fmax(1.0 - x * x, 1e-12))
    d_q2, dd_q2 = elbow_rates(x, dx, ddx, s2, d_omega, dd_omega)
    _, tau1, tau2, d_q1 = arm_loads(k, x, s2, d_omega, dd_omega, d_q2, dd_q2)
    cost_sq = duration * ca.dot(ca.DM(_simpson(time_grid)), tau1 * tau1 + tau2 * tau2)
    uniform = h * ca.DM(np.arange(1, grid + 1) / (grid + 1))
    xs = ca.vertcat(path.x(uniform)[0], x[1:-1])
    q1 = shoulder_angle(k, w_in + omega, path.u(omega), x, s2)
    return (tau1, tau2), (d_q1, d_q2), xs, cost_sq, q1, (path.x(0.0)[1], path.x(h)[1])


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
) -> OptimiseOutcome:
    """Choose (b4, θ0_fin) for ``objective``; θ0_fin is fixed at the goal's unless ``window`` frees it
    (within ``theta_range``, the LP's reachable range), and b4 is fixed when ``fixed_b4`` is given.

    Peak objectives are solved twice: on a uniform time grid, then with part of the grid moved onto
    the local maxima of the first solution's torques (found on the core's dense grid), warm-started;
    so the peak is measured where it is, at the cost of a few extra iterations.
    """
    key = _Structure(
        objective=Objective.MIN_PEAK_TORQUE if objective is Objective.FIXED_B4 else objective,
        torque_limits=limits.torque is not None,
        rate_limits=limits.joint_rate is not None,
        grid=settings.grid,
        time_grid=settings.time_grid if settings.time_grid % 2 == 1 else settings.time_grid + 1,
        q1_range=limits.q1 is not None,
        ranges=limits.has_ranges,
    )
    nlp = _nlp(key, settings)
    a_aff, _, _ = problem.x_affine(problem.h * np.linspace(0.0, 1.0, 21)[1:-1])
    b4_scale = 1.0 / (float(np.max(np.abs(a_aff))) or 1.0)
    tref = limits.torque if limits.torque is not None else (1.0, 1.0)
    rlim = limits.joint_rate if limits.joint_rate is not None else (1.0, 1.0)

    def params(margin: float, taus: np.ndarray[Any, np.dtype[np.float64]]) -> list[float]:
        xw, q1 = x_window(problem, margin), q1_window(problem, limits.q1, margin, goal_fixed=window is None)
        edges = edge_flags(problem, limits.q1, goal_fixed=window is None, near=margin)
        return pack_step(nlp.params, problem, b4_scale, t_nlp, xw, tref, rlim, taus, q1, edges)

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
        p0 = _epigraph_start(
            Objective.MIN_TIME, np.asarray(tau0), np.asarray(rate0), tref, rlim, key.rate_limits
        )
        t_nlp = balanced_duration(duration, p0)
    start_z = list(z0)

    def epigraph(x0: list[float], p: list[float]) -> list[float]:
        tau0, rate0 = nlp.profile(x0, p)
        x0[2] = _epigraph_start(objective, np.asarray(tau0), np.asarray(rate0), tref, rlim, key.rate_limits)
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
    # IPOPT gave up on its own (not at the request's iteration or time limit, which are answers)
    gave_up = (
        status in (PlanStatus.SOLVER_FAILED, PlanStatus.LIMITS_INFEASIBLE, PlanStatus.NO_SINGLE_STEP_SOLUTION)
        and run.stats.status not in ("Maximum_Iterations_Exceeded", "Maximum_CpuTime_Exceeded")
        and fixed_b4 is None
        and not expired(settings.deadline)
    )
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


def peak_grid(
    segment: Segment, n: int, tref: tuple[float, float], rlim: tuple[float, float], rate_limits: bool
) -> np.ndarray[Any, np.dtype[np.float64]]:
    """n instants τ in [0, 1] for the second pass of a peak objective: a uniform grid on 2/3 of them,
    the rest on the largest local maxima of |τ_j|/ref_j (and of (q̇_j/q̇max_j)² when rates are
    limited, the same units as the epigraph) of ``segment`` on a 1001-point grid, three per peak.
    A segment that is not finite everywhere (an unverified candidate) gets the uniform grid."""
    t = np.linspace(0.0, 1.0, 1001)
    with np.errstate(divide="ignore", invalid="ignore"):  # an unverified step may touch |x| = 1
        m = segment.evaluate(t * segment.duration)
    curves = [np.abs(m.tau1) / tref[0], np.abs(m.tau2) / tref[1]]
    if rate_limits:
        curves += [(m.d_q1 / rlim[0]) ** 2, (m.d_q2 / rlim[1]) ** 2]
    peaks: list[tuple[float, float]] = []
    for c in curves:
        if not np.all(np.isfinite(c)):
            return np.linspace(0.0, 1.0, n)
        idx = np.flatnonzero((c[1:-1] >= c[:-2]) & (c[1:-1] >= c[2:])) + 1
        peaks += [(float(c[i]), float(t[i])) for i in idx]
    peaks.sort(reverse=True)
    n_uniform = max(3, (2 * n) // 3)
    slots = n - n_uniform
    delta = 0.5 / (n_uniform - 1)
    extra: list[float] = []
    for _, tp in peaks[: max(1, slots // 3)]:
        extra += [tp - delta, tp, tp + delta]
    while len(extra) < slots:
        extra.append(peaks[0][1] if peaks else 0.5)
    grid = np.concatenate((np.linspace(0.0, 1.0, n_uniform), np.clip(extra[:slots], 0.0, 1.0)))
    return np.asarray(grid, dtype=float)


def _epigraph_start(
    objective: Objective,
    tau: np.ndarray[Any, np.dtype[np.float64]],
    rate: np.ndarray[Any, np.dtype[np.float64]],
    tref: tuple[float, float],
    rlim: tuple[float, float],
    rate_limits: bool,
) -> float:
    """A feasible starting value of the epigraph variable P (see :class:`_Nlp`), computed in numpy
    floats (no overflow: an absurd ratio gives a huge but finite start)."""
    n = tau.shape[0] // 2
    with np.errstate(over="ignore"):
        terms = [np.max(np.abs(tau[:n])) / tref[0], np.max(np.abs(tau[n:])) / tref[1]]
        peak = np.max(np.square(terms))
        if objective is Objective.MIN_TIME and rate_limits:
            rates = [np.max(np.abs(rate[:n])) / rlim[0], np.max(np.abs(rate[n:])) / rlim[1]]
            peak = max(peak, np.max(np.power(rates, 4)))
    return float(min(peak * 1.01 + 1e-9, 1e300))
