"""Free-form refinement for ``min_torque_squared``: direct collocation of the free-floating dynamics.

The polynomial families keep the momentum constraint identically but restrict the shape of the motion;
this module lets the whole motion free. It solves, with CasADi/IPOPT,

    minimise ∫₀ᵀ (τ1² + τ2²) dt

over the states (θ0, θ1, θ2, θ̇0, θ̇1, θ̇2) and the joint torques (τ1, τ2) as controls, rest to rest
between the given configurations (θ0_fin fixed or in a window), under the same torque and joint-rate
limits. The dynamics are those of T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos q2 θ̇1 θ̇2) with generalised
forces Q_θ0 = −τ1, Q_θ1 = τ1 − τ2, Q_θ2 = τ2, written as the index-1 system

- the momentum equation α0 θ̇0 + (α1 + α3 cos q2) θ̇1 + (α2 + α3 cos q2) θ̇2 = 0 (an algebraic constraint
  that defines θ̇0; :func:`solver.dynamics.momentum`),
- τ1 = −α0 θ̈0 and τ2 = α2 θ̈2 + α3 cos q2 θ̈1 + α3 sin q2 θ̇1² with θ̈0 the derivative of the
  momentum-consistent base rate (:func:`solver.dynamics.base_acceleration`,
  :func:`solver.dynamics.joint_torques`).

Together with zero momentum these are the three Lagrange equations (their sum is d/dt of the momentum).

Discretisation: Legendre–Gauss–Radau collocation of degree d on N equal intervals; states are
polynomials through the interval start and the d Radau points, torques live at the Radau points and
the cost is their Radau quadrature. One NLP is built per (N, d) and cached; the system, the duration,
the boundary values and the limits are parameters or bounds. The warm start is a polynomial plan.

The certificate (:class:`MomentumCertificate`) is the momentum residual of the flown path, the drift of
θ0 against an integration of the momentum equation, and the boundary errors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
import numpy.typing as npt

from solver.bounds import BaseRotationBounds
from solver.certificate import Certificate
from solver.collocation import (
    R1,
    R2,
    TH0,
    TH1,
    TH2,
    CollocationSegment,
    RefineSettings,
    collocation,
    node_times,
    refine_solver_builds,
    segment_of,
    warm_start,
)
from solver.dynamics import base_rate
from solver.joint_limits import DENSE_SAMPLES, x_band
from solver.kinematics import JointConfig
from solver.model import System
from solver.nlp import BOUND_RELAX, LIMIT_SAFETY, Run, expired, plan_status
from solver.problem import AttitudeWindow, Limits
from solver.result import Method, Plan, PlanResult, PlanStatus, SolverStats
from solver.segments import Trajectory
from solver.validation import check_duration, check_samples

__all__ = [
    "CollocationSegment",
    "MomentumCertificate",
    "RefineOutcome",
    "RefineSettings",
    "build_refined_plan",
    "refine",
    "refine_solver_builds",
]

FloatArray = npt.NDArray[np.float64]

#: Times the mesh is doubled when the momentum certificate fails on the coarse one.
MESH_DOUBLINGS = 2
_MAX_INTERVALS = 2000
#: Solves at most, tightening the bounds when the dense peaks exceed a limit between collocation points.
_LIMIT_PASSES = 3
#: The collocation keeps the joint ranges this much [rad] inside (not at the fixed ends, which may lie
#: on them: :func:`_point_bounds`).
RANGE_SAFETY = 1e-7


# --------------------------------------------------------------------------------------------------
# Certificate and outcome


@dataclass(frozen=True)
class MomentumCertificate:
    """What a free-form plan is checked against, on ``samples`` instants.

    ``momentum_residual``: max |α0 θ̇0 + (α1 + α3 c2) θ̇1 + (α2 + α3 c2) θ̇2| [kg m²/s] of the flown path;
    ``relative_residual``: that over the largest magnitude of its terms; ``theta0_drift``: max |θ0(t) −
    θ0(0) − ∫ θ̇0 dt| [rad] with θ̇0 from the momentum equation (Simpson); ``start_error``,
    ``goal_error``: largest angle [rad] or rate [rad/s] error at t = 0 and t = T (θ0 at T measured
    against its window); ``satisfied``: all within the settings' tolerances.
    """

    momentum_residual: float
    relative_residual: float
    theta0_drift: float
    start_error: float
    goal_error: float
    samples: int
    satisfied: bool


def certify_momentum(
    segment: CollocationSegment,
    start: JointConfig,
    goal: JointConfig,
    window: AttitudeWindow | None,
    settings: RefineSettings,
) -> MomentumCertificate:
    """The momentum certificate of ``segment`` between ``start`` and ``goal`` (see the class)."""
    n = settings.check_samples if settings.check_samples % 2 == 1 else settings.check_samples + 1
    t = np.linspace(0.0, segment.duration, n)
    residual, scale = segment.path_momentum(t)
    m = segment.evaluate(t)
    rate0 = base_rate(segment.k, np.cos(m.q2), m.d_theta1, m.d_q2)
    integral = _cumulative_simpson(rate0, t)
    drift = float(np.max(np.abs(m.theta0[::2] - m.theta0[0] - integral)))
    lo, hi = (goal.theta0, goal.theta0) if window is None else (window.lo, window.hi)
    theta0_err = max(0.0, lo - float(m.theta0[-1]), float(m.theta0[-1]) - hi)
    start_err = max(
        abs(float(m.theta0[0]) - start.theta0),
        abs(float(m.theta1[0]) - start.theta1),
        abs(float(m.theta2[0]) - start.theta2),
        *(abs(float(r[0])) for r in (m.d_theta0, m.d_theta1, m.d_theta2)),
    )
    goal_err = max(
        theta0_err,
        abs(float(m.theta1[-1]) - goal.theta1),
        abs(float(m.theta2[-1]) - goal.theta2),
        *(abs(float(r[-1])) for r in (m.d_theta0, m.d_theta1, m.d_theta2)),
    )
    res = float(np.max(np.abs(residual)))
    rel = res / max(float(np.max(scale)), 1e-300)
    ok = (
        bool(np.all(np.isfinite(residual)))
        and rel <= settings.momentum_tol
        and drift <= settings.drift_tol
        and max(start_err, goal_err) <= settings.boundary_tol
    )
    return MomentumCertificate(res, rel, drift, start_err, goal_err, n, ok)


def _cumulative_simpson(f: FloatArray, t: FloatArray) -> FloatArray:
    """∫ f dt from t[0] to every even-indexed instant (uniform ``t``, odd length), by Simpson's rule."""
    step = t[1] - t[0]
    pieces = (f[:-2:2] + 4.0 * f[1:-1:2] + f[2::2]) * step / 3.0
    return np.asarray(np.concatenate(([0.0], np.cumsum(pieces))), dtype=float)


@dataclass(frozen=True)
class RefineOutcome:
    """Result of :func:`refine`: status and detail, the NLP cost ∫(τ1² + τ2²) dt [N² m² s], the evaluable
    ``segment`` and its ``certificate`` (both None when the solve failed), and the solver statistics."""

    status: PlanStatus
    detail: str
    cost: float
    duration: float
    segment: CollocationSegment | None
    certificate: MomentumCertificate | None
    stats: SolverStats

    @property
    def success(self) -> bool:
        """True when the status is OK (then ``segment`` and ``certificate`` are set)."""
        return self.status is PlanStatus.OK and self.segment is not None


def refine(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    initial: Trajectory,
    *,
    duration: float = 10.0,
    limits: Limits | None = None,
    window: AttitudeWindow | None = None,
    settings: RefineSettings | None = None,
    deadline: float | None = None,
) -> RefineOutcome:
    """Minimise ∫(τ1² + τ2²) dt over free-form rest-to-rest motions from ``start`` to ``goal`` (joint
    form, as resolved by :func:`solver.kinematics.resolve_endpoints`) in ``duration`` seconds.

    ``initial`` (any plan's trajectory, e.g. a single step of a family or a three-step plan; its time
    axis is stretched to ``duration``) is the warm start; θ0_fin is the goal's, or free within
    ``window``. Torque and joint-rate ``limits`` are imposed at the Radau points and midway between
    them (0.1% inside); if the dense peaks of the result still exceed a limit, the bounds are tightened
    by the excess and the NLP re-solved from its solution (at most three solves). The caller's dense
    limit check remains the judge. ``deadline`` (a :func:`time.monotonic` instant) stops the solve.
    The outcome's certificate must be satisfied for the status to be OK; when it fails, the mesh is
    refined (twice the intervals, at most :data:`MESH_DOUBLINGS` times).
    """
    duration = check_duration(duration)
    limits = limits if limits is not None else Limits()
    settings = settings if settings is not None else RefineSettings()
    outcome = _refine_on_mesh(system, start, goal, initial, duration, limits, window, settings, deadline)
    # A certificate that fails on the momentum residual or the θ0 drift is the mesh's error between
    # collocation points (large or fast motions): solve again on twice the intervals, warm-started from
    # the coarse solution, up to MESH_DOUBLINGS times.
    for _doubling in range(MESH_DOUBLINGS):
        coarse, segment = outcome, outcome.segment
        if outcome.success or outcome.certificate is None or segment is None or expired(deadline):
            break
        if settings.intervals * 2 > _MAX_INTERVALS:
            break
        settings = replace(settings, intervals=settings.intervals * 2)
        warm = Trajectory((segment,))
        outcome = _refine_on_mesh(system, start, goal, warm, duration, limits, window, settings, deadline)
        outcome = replace(outcome, stats=_merged(coarse.stats, outcome.stats))
    return outcome


def _merged(first: SolverStats, second: SolverStats) -> SolverStats:
    """The statistics of two solves in a row (the second's status)."""
    return replace(
        second,
        iterations=first.iterations + second.iterations,
        solve_time=first.solve_time + second.solve_time,
    )


def _refine_on_mesh(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    initial: Trajectory,
    duration: float,
    limits: Limits,
    window: AttitudeWindow | None,
    settings: RefineSettings,
    deadline: float | None,
) -> RefineOutcome:
    """One refinement on the mesh of ``settings`` (see :func:`refine`)."""
    k = system.coefficients
    limited = limits.torque is not None or limits.joint_rate is not None
    nlp = collocation(settings.intervals, settings.degree, limited, settings, ranges=limits.has_ranges)
    q_lo, q_hi = _q_ranges(system, limits, start)
    x0, u0 = warm_start(initial, node_times(settings.intervals, settings.degree, duration), duration)
    lbx_x = np.full((6, nlp.n_nodes), -np.inf)
    ubx_x = np.full((6, nlp.n_nodes), np.inf)
    first = np.array([start.theta0, start.theta1, start.theta2, 0.0, 0.0, 0.0])
    lbx_x[:, 0] = ubx_x[:, 0] = first
    lo, hi = (goal.theta0, goal.theta0) if window is None else window.inset(2.0 * BOUND_RELAX)
    lbx_x[:, -1] = [lo, goal.theta1, goal.theta2, -np.inf, 0.0, 0.0]
    ubx_x[:, -1] = [hi, goal.theta1, goal.theta2, np.inf, 0.0, 0.0]
    x0[:, 0] = first
    x0[TH0, -1] = min(max(x0[TH0, -1], lo), hi)
    x0[[TH1, TH2], -1] = goal.theta1, goal.theta2
    x0[[R1, R2], -1] = 0.0
    tau_max = np.array(limits.torque if limits.torque is not None else (np.inf, np.inf))
    rate_max = np.array(limits.joint_rate if limits.joint_rate is not None else (np.inf, np.inf))
    tau_lim, rate_lim = tau_max * (1.0 - LIMIT_SAFETY), rate_max * (1.0 - LIMIT_SAFETY)
    n_u = nlp.n_nodes - 1
    z = np.concatenate(
        (x0.ravel(order="F"), np.clip(u0, -tau_lim[:, None], tau_lim[:, None]).ravel(order="F"))
    )
    params = [k.alpha0, k.alpha1, k.alpha2, k.alpha3, duration]
    run = Run()
    cost = math.nan
    segment: CollocationSegment | None = None
    for _attempt in range(_LIMIT_PASSES):
        lbx = np.concatenate((lbx_x.ravel(order="F"), np.tile(-tau_lim, n_u)))
        ubx = np.concatenate((ubx_x.ravel(order="F"), np.tile(tau_lim, n_u)))
        # g = (defects, rates at the Radau points, torques and rates at the midpoints when limited)
        blocks = [np.tile(rate_lim, n_u), np.tile(tau_lim, nlp.n_extra), np.tile(rate_lim, nlp.n_extra)]
        r_lo, r_hi = _point_bounds(q_lo, q_hi, nlp.n_range, nlp.n_nodes, window)
        ubg = np.concatenate((np.zeros(nlp.n_defects), *blocks, r_hi))
        lbg = np.concatenate((np.zeros(nlp.n_defects), *(-b for b in blocks), r_lo))
        with nlp.lock:
            solve = run.add(nlp.nlp.solve(deadline, x0=z, p=params, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg))
        z, cost = solve.x, solve.f
        if not solve.converged:
            break
        segment = segment_of(k, duration, settings, z, nlp.n_nodes)
        # the ranges hold at the nodes and midpoints; between them the motion may leave them slightly:
        # tighten those bounds by the dense excess (and the torque and rate bounds below likewise)
        over_q = _range_excess(segment, q_lo, q_hi) if limits.has_ranges else np.zeros((2, 2))
        q_lo, q_hi = q_lo + 1.5 * over_q[0], q_hi - 1.5 * over_q[1]
        if not limited and not np.any(over_q > 0.0):
            break
        # the limits hold at the collocation points; between them the motion may exceed them slightly:
        # tighten the bounds by the excess, warm-started, until the dense peaks are within the limits
        peak_tau, peak_rate = (np.array(v) for v in Trajectory((segment,)).peaks())
        over_tau, over_rate = peak_tau / tau_max, peak_rate / rate_max
        if max(float(np.max(over_tau)), float(np.max(over_rate))) <= 1.0 and not np.any(over_q > 0.0):
            break
        tau_lim = np.where(over_tau > 1.0, tau_lim / over_tau * (1.0 - LIMIT_SAFETY), tau_lim)
        rate_lim = np.where(over_rate > 1.0, rate_lim / over_rate * (1.0 - LIMIT_SAFETY), rate_lim)
    solver_stats = run.stats
    status, detail = plan_status(run.status, limited=limited, no_solution=PlanStatus.SOLVER_FAILED)
    if status is PlanStatus.OK and (not np.all(np.isfinite(z)) or segment is None):
        status, detail = PlanStatus.SOLVER_FAILED, "IPOPT returned a non-finite point"
    if status is not PlanStatus.OK or segment is None:
        return RefineOutcome(status, detail, cost, duration, None, None, solver_stats)
    cert = certify_momentum(segment, start, goal, window, settings)
    if not cert.satisfied:
        detail = (
            f"the refined plan fails its momentum certificate (relative residual "
            f"{cert.relative_residual:.3g}, θ0 drift {cert.theta0_drift:.3g} rad, boundary errors "
            f"{cert.start_error:.3g}, {cert.goal_error:.3g})"
        )
        return RefineOutcome(PlanStatus.SOLVER_FAILED, detail, cost, duration, segment, cert, solver_stats)
    return RefineOutcome(PlanStatus.OK, "", cost, duration, segment, cert, solver_stats)


def _q_ranges(system: System, limits: Limits, start: JointConfig) -> tuple[FloatArray, FloatArray]:
    """Lower and upper bounds of (q1, q2) [rad] the collocation keeps (±inf where there is none): the
    q1 range, and the band of x = cos q2 (q2 range, keep-out disc) as a q2 interval on the start's
    elbow branch (q2 = ±acos x is monotonic in x there), :data:`RANGE_SAFETY` inside."""
    lo = np.array([-np.inf, -np.inf])
    hi = np.array([np.inf, np.inf])
    if limits.q1 is not None:
        lo[0], hi[0] = limits.q1
    band = x_band(system, limits)
    if not band.is_full or limits.q2 is not None:  # a whole branch, [0, π]: a full band, still a range
        a, b = math.acos(band.hi), math.acos(band.lo)
        lo[1], hi[1] = (a, b) if start.theta2 - start.theta1 >= 0.0 else (-b, -a)
    return lo + RANGE_SAFETY * (hi > lo), hi - RANGE_SAFETY * (hi > lo)


def _point_bounds(
    lo: FloatArray, hi: FloatArray, n_range: int, n_nodes: int, window: AttitudeWindow | None
) -> tuple[FloatArray, FloatArray]:
    """The lower and upper bounds of the range rows (q1 at every point, then q2): ``lo``, ``hi`` except
    where the end states fix q already (unbounded there): both at the first node, q2 at the last, and
    q1 at the last unless θ0_fin is free in a ``window``."""
    lower = np.tile(lo[:, None], (1, n_range))
    upper = np.tile(hi[:, None], (1, n_range))
    if n_range:
        fixed = [(0, 0), (1, 0), (1, n_nodes - 1)] + ([(0, n_nodes - 1)] if window is None else [])
        for row, col in fixed:
            lower[row, col], upper[row, col] = -np.inf, np.inf
    return np.asarray(lower.ravel(), dtype=float), np.asarray(upper.ravel(), dtype=float)


def _range_excess(segment: CollocationSegment, lo: FloatArray, hi: FloatArray) -> FloatArray:
    """How far the dense motion goes below ``lo`` (row 0) and above ``hi`` (row 1) in (q1, q2) [rad],
    at :data:`~solver.joint_limits.DENSE_SAMPLES` instants (0 where it keeps them)."""
    m = segment.evaluate(np.linspace(0.0, segment.duration, DENSE_SAMPLES))
    q = np.vstack((m.theta1 - m.theta0, m.q2))
    below = np.maximum(0.0, lo - np.min(q, axis=1))
    above = np.maximum(0.0, np.max(q, axis=1) - hi)
    return np.asarray(np.vstack((below, above)), dtype=float)


def build_refined_plan(
    outcome: RefineOutcome,
    start: JointConfig,
    goal: JointConfig,
    samples: int,
    bounds: BaseRotationBounds,
    method: Method = Method.SINGLE_STEP,
) -> PlanResult:
    """The plan of a successful refinement (one collocation segment, sampled at ``samples`` instants).

    A free-form plan has no u(w): ``coefficients`` is empty and ``certificate`` is the sampled range
    of cos q2 (``exact`` False; ``satisfied`` is the momentum certificate's verdict; the restriction
    |x| <= 1 does not apply to it). ``method`` labels the plan (the warm start's method).
    """
    samples = check_samples(samples)
    if not outcome.success or outcome.segment is None or outcome.certificate is None:
        message = f"{outcome.status.message}: {outcome.detail}"
        return PlanResult(outcome.status, message, bounds, solver=outcome.stats)
    segment = outcome.segment
    trajectory = Trajectory((segment,))
    peak_torque, peak_rate = trajectory.peaks()
    dense = segment.evaluate(np.linspace(0.0, segment.duration, outcome.certificate.samples))
    c2 = np.cos(dense.q2)
    i_min, i_max = int(np.argmin(c2)), int(np.argmax(c2))
    cert = Certificate(
        x_min=float(c2[i_min]),
        x_max=float(c2[i_max]),
        w_at_min=float(dense.theta1[i_min]),
        w_at_max=float(dense.theta1[i_max]),
        exact=False,
        satisfied=outcome.certificate.satisfied,
        margin=1.0 - float(np.max(np.abs(c2))),
    )
    plan = Plan(
        method=method,
        start=start,
        goal=JointConfig(segment.theta0_end, goal.theta1, goal.theta2),
        trajectory=trajectory,
        samples=trajectory.sample(samples),
        certificate=cert,
        peak_torque=peak_torque,
        peak_joint_rate=peak_rate,
    )
    return PlanResult(
        PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert, solver=outcome.stats
    )
