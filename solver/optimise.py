"""The optimiser: b4 (and θ0_fin when free) chosen by CasADi/IPOPT for one of the objectives.

The NLPs (:mod:`solver.paper_nlp`) are built once per structure and re-solved per request from the
feasibility map's interior point. After every solve the exact certificate is run; a solution that
fails it is not a success.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np

from solver.bounds import Interval
from solver.certificate import Certificate
from solver.joint_limits import XBand, x_range_margins
from solver.nlp import (
    SLOT_HEADROOM,
    Run,
    balanced_duration,
    expired,
    plan_status,
    solve_stages,
)
from solver.nlp_step import (
    edge_flags,
    epigraph_start,
    limit_refs,
    pack_step,
    peak_grid,
    q1_window,
    ranges_broken,
    x_window,
)
from solver.objectives import criterion
from solver.paper_nlp import PaperStructure, paper_nlp, solver_builds
from solver.polynomial import QuarticPath
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.q1_slots import Q1Pencil, Q1Slots, goal_bounds
from solver.result import PlanStatus, SolverStats
from solver.segments import QuarticSegment, Segment, Trajectory
from solver.single_step import SingleStepProblem
from solver.slot_rows import Q1_SLOTS, X_SLOTS, slot_count
from solver.step_rescue import into_exact_interval, range_miss, scalar_search
from solver.step_slots import BoxMerit, SlotCurves, XSlots, solve_slots, step_loads
from solver.window_rescue import at_fixed_attitudes
from solver.window_scan import WindowScan, window_start

FloatArray = np.ndarray[Any, np.dtype[np.float64]]

__all__ = ["QUADRATURE_TOL", "OptimiseOutcome", "optimise_single_step", "peak_grid", "solver_builds"]


#: The exact path's ∫τ² (Gauss–Legendre) must agree with the core's dense one this closely (relative).
QUADRATURE_TOL = 1e-6
WINDOW_SLOTS = True
#: With a window, the epigraph variable starts this far (relative) above the rows at the 2-D scan's
#: start, not SLOT_HEADROOM: 7.5 IPOPT iterations per bench request instead of 9.0 with 1e-2 (1e-3: 8.0,
#: 1e-5: 7.8).
WINDOW_HEADROOM = 1e-4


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
    time_grid: bool = False,
) -> OptimiseOutcome:
    """Choose (b4, θ0_fin) for ``objective``; θ0_fin is fixed at the goal's unless ``window`` frees it
    (within ``theta_range``, the LP's reachable range), and b4 is fixed when ``fixed_b4`` is given.

    Peak objectives are solved twice: on a uniform time grid, then with part of the grid moved onto
    the local maxima of the first solution's torques (found on the core's dense grid), warm-started;
    so the peak is measured where it is, at the cost of a few extra iterations.

    With θ0_fin fixed and ``b4_range`` (the exact b4 interval of the problem, with its band) given,
    b4 is boxed instead in the exact interval that keeps x ``settings.margin`` inside the band, as the
    x rows do (no rows for x), and the torque and rate rows are imposed at a few instants only,
    verified on the dense grid (:func:`solver.step_slots.solve_slots`). With a window (and no given
    b4) the same NLP has rows for x at its extremes instead of the box, and starts at the best point
    of a 2-D scan of the polygon of (b4, θ0_fin) (:func:`solver.window_scan.window_start`). A q1 range
    adds rows at q1's extremes, verified densely, and the goal's q1 bounds θ0_fin
    (:mod:`solver.q1_slots`); should that NLP's optimum fail or break a range, or ``time_grid`` be
    given, the NLP with rows on a time grid answers (the old one, for every given b4 too).
    """
    # the active-set NLP (solver.step_slots) unless a q1 range or a given b4: with θ0_fin fixed, b4 is
    # boxed in the exact interval that keeps x ``margin`` inside the band; with a window, x has rows at
    # its extremes, and the 2-D scan of the polygon gives the start (the NLP's own 1-D scan is skipped)
    shrunk = XBand(*x_window(problem, settings.margin))
    if window is None:
        t_lo = t_hi = problem.goal.theta0
    else:
        lo = theta_range.lo if theta_range is not None else window.lo
        hi = theta_range.hi if theta_range is not None else window.hi
        t_lo, t_hi = max(window.lo, lo), min(window.hi, hi)
        if t_hi < t_lo:  # a window narrower than the LP's tolerance (down to a single attitude)
            t_lo = t_hi = min(max(0.5 * (t_lo + t_hi), window.lo), window.hi)
    fast = fixed_b4 is None and not time_grid
    q1_rows = q1_window(problem, limits.q1, settings.margin, goal_fixed=window is None)
    if fast and limits.q1 is not None and window is not None:  # the goal's q1 bounds θ0_fin
        g_lo, g_hi = goal_bounds(problem.goal.theta1, q1_rows)
        fast = max(t_lo, g_lo) <= min(t_hi, g_hi)  # else: refused by the time-grid NLP, with the miss
        t_lo, t_hi = (max(t_lo, g_lo), min(t_hi, g_hi)) if fast else (t_lo, t_hi)
    box = None
    if fast:
        if window is None and b4_range is not None and b4_range.hi > b4_range.lo:
            if math.isfinite(b4_range.lo) and math.isfinite(b4_range.hi):
                inside = 0.5 * (b4_range.lo + b4_range.hi)
                box = problem.exact_b4_interval(problem.goal.theta0, inside=inside, band=shrunk)
    exact = box is not None and math.isfinite(box.lo) and math.isfinite(box.hi) and box.hi > box.lo
    # with a window: the 2-D scan of (b4, θ0_fin) over the polygon starts the NLP (solver.window_scan)
    windowed = (
        window is not None and fast and WINDOW_SLOTS and math.isfinite(t_lo) and math.isfinite(t_hi)
    )  # fmt: skip
    exact = exact or windowed
    odd_grid = settings.time_grid if settings.time_grid % 2 == 1 else settings.time_grid + 1
    key = PaperStructure(
        objective=Objective.MIN_PEAK_TORQUE if objective is Objective.FIXED_B4 else objective,
        torque_limits=limits.torque is not None,
        rate_limits=limits.joint_rate is not None,
        grid=settings.grid,
        time_grid=slot_count(limits.joint_rate is not None) if exact else odd_grid,
        q1_range=limits.q1 is not None,
        ranges=limits.has_ranges and (not exact or limits.q1 is not None),
        exact=exact,
        quadrature=odd_grid if exact and objective is Objective.MIN_TORQUE_SQUARED else 0,
        x_slots=X_SLOTS if exact and window is not None else 0,
        q1_slots=Q1_SLOTS if exact and limits.q1 is not None else 0,
    )
    nlp = paper_nlp(key, settings)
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
        q1_at: tuple[Any, Any] | None = None,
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
        for names, pair in ((("xis", "x_own"), x), (("q1is", "q1_own"), q1_at)):
            for name, values in zip(names, pair or (), strict=False):
                flags = nlp.params.offsets[name]
                out[flags : flags + len(values)] = np.asarray(values, dtype=float).tolist()
        return out

    z_fix = None if fixed_b4 is None else fixed_b4 / b4_scale
    lbx = [-ca.inf if z_fix is None else z_fix, t_lo, 0.0]
    ubx = [ca.inf if z_fix is None else z_fix, t_hi, ca.inf]
    z0 = [start_point[0] / b4_scale if z_fix is None else z_fix, min(max(start_point[1], t_lo), t_hi), 0.0]
    uniform = np.linspace(0.0, 1.0, key.time_grid)
    peak_objective = key.objective is not Objective.MIN_TORQUE_SQUARED
    if exact and not peak_objective:
        ubx[2] = 0.0
    run = Run()
    limited = limits.torque is not None or limits.joint_rate is not None
    t_nlp = duration  # the duration the NLP sees: rescaled when the optimum does not depend on it
    if objective is Objective.MIN_TIME or not limited:  # the start's peaks at the NLP's instants
        b4_start = float(fixed_b4) if fixed_b4 is not None else float(z0[0]) * b4_scale
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            loads = step_loads(problem.segment(b4_start, float(z0[1]), duration), uniform)
        tau0, rate0 = np.concatenate(loads[:2]), np.concatenate(loads[2:])
        p0 = epigraph_start(Objective.MIN_TIME, tau0, rate0, tref, rlim, key.rate_limits)
        t_nlp = balanced_duration(duration, p0)
    start_z = list(z0)
    refs = limit_refs(tref, rlim)
    if windowed:
        scanned = window_start(
            problem, (t_lo, t_hi), shrunk,
            WindowScan(criterion(key.objective), refs, key.torque_limits, key.rate_limits, t_nlp,
                       q1_rows if limits.q1 is not None else None),
        )  # fmt: skip
        if scanned is not None:
            start_z = [scanned[0] / b4_scale, scanned[1], 0.0]

    def epigraph(x0: list[float], p: list[float]) -> list[float]:
        if exact and not peak_objective:  # P is not used: held at 0
            x0[2] = 0.0
            return x0
        if exact:  # just above the NLP's own rows at x0 (what it bounds; the 2-D scan's start of a
            # window is nearer its optimum than the b4 scan's)
            assert nlp.merit is not None
            top = float(nlp.merit(x0, p)[0])
            headroom = WINDOW_HEADROOM if windowed else SLOT_HEADROOM
            x0[2] = min(top * (1.0 + headroom) + 1e-12, 1e300) if math.isfinite(top) else 1e300
            return x0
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

    q1_slots: Q1Slots | None = None

    def kept(z: FloatArray) -> bool:
        # certified() for the q1 rows' optimum, q1 at its refined extremes (q1_slots.keeps)
        cert = problem.certificate(b4_of(z), min(max(float(z[1]), t_lo), t_hi))
        if not cert.satisfied or q1_slots is None or not q1_slots.keeps(z):
            return False
        return not x_range_margins(problem.system, limits, cert.x_min, cert.x_max).broken(limits)

    if exact:
        assert nlp.rows is not None
        scan_box = (0.0, 0.0)
        if box is not None and window is None:
            scan_box = (box.lo / b4_scale, box.hi / b4_scale)
            lbx[0], ubx[0] = scan_box
        rows = peak_objective or limited

        def path_of(z: FloatArray) -> QuarticPath:
            return problem.path(b4_of(z), min(max(float(z[1]), t_lo), t_hi))

        def segment_of(z: FloatArray) -> Segment:
            return problem.segment(b4_of(z), min(max(float(z[1]), t_lo), t_hi), t_nlp)

        x_slots = XSlots(path_of, shrunk) if key.x_slots else None
        curves = SlotCurves(tref, rlim, key.rate_limits) if rows else None
        ends = [] if windowed else [segment_of(np.asarray([w, start_z[1]])) for w in (0.0, 1.0)]
        scan = None  # with a window, the 2-D scan above started the NLP
        if curves is not None and ends and all(isinstance(seg, QuarticSegment) for seg in ends):
            low, high = (seg for seg in ends if isinstance(seg, QuarticSegment))
            flags = (key.torque_limits, key.rate_limits)
            q1_scan = (
                Q1Pencil(problem.k, problem.sigma, low.path, (high.path,), q1_rows) if key.q1_slots else None
            )
            scan = BoxMerit(low, high, criterion(key.objective), refs, flags, curves, q1_scan)
        if limits.q1 is not None:
            q1_slots = Q1Slots(problem.k, problem.sigma, path_of, q1_rows, limits.q1)
        z = solve_slots(
            nlp.nlp, run, settings.deadline, start=list(start_z), box=scan_box,
            scan=scan, segment=segment_of, rows=nlp.rows, curves=curves,
            x_slots=x_slots, epigraph=epigraph, bounds={"lbx": lbx, "ubx": ubx, "ubg": 0.0},
            params=lambda taus, own, x, q1: params(settings.margin, taus, own, x, q1),
            q1_slots=q1_slots,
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
    if key.q1_slots and not expired(settings.deadline):
        # the q1 rows' optimum must converge and keep every range (q2 and the disc exactly, q1 at its
        # refined extremes: what the planner's check at DENSE_SAMPLES instants samples): else the
        # bounded search (which keeps the q1 range too) answers where IPOPT gave up or the quadrature
        # doubts its optimum, and the time-grid NLP otherwise or when that search finds nothing
        if gave_up or status is not PlanStatus.OK or not kept(z):
            deadline = settings.deadline
            rescued = None
            if gave_up:
                rescued = scalar_search(problem, objective, window, duration, limits, run.stats, deadline)
            if rescued is not None:
                b4, final, cert, stats = rescued
                return OptimiseOutcome(PlanStatus.OK, "", b4, problem.goal.theta0, final, cert, stats)
            return optimise_single_step(
                problem, objective=objective, window=window, theta_range=theta_range,
                start_point=start_point, limits=limits, duration=duration, fixed_b4=fixed_b4,
                settings=settings, b4_range=b4_range, time_grid=True,
            )  # fmt: skip
    if gave_up:
        # (the search keeps the limits; when it finds no step within them, a converged NLP's optimum
        # answers below, as the quadrature's doubt is no reason to refuse it)
        rescued = scalar_search(problem, objective, window, duration, limits, run.stats, settings.deadline)
        if rescued is not None:
            b4, final, cert, stats = rescued
            return OptimiseOutcome(PlanStatus.OK, "", b4, problem.goal.theta0, final, cert, stats)
        if window is not None:  # the next candidates: θ0_fin fixed at attitudes of the window

            def fixed_at(fixed: SingleStepProblem, box: Interval) -> OptimiseOutcome:
                return optimise_single_step(
                    fixed, objective=objective, window=None, theta_range=None, limits=limits,
                    start_point=(0.5 * (box.lo + box.hi), fixed.goal.theta0), duration=duration,
                    fixed_b4=None, settings=settings, b4_range=box,
                )  # fmt: skip

            best = at_fixed_attitudes(
                problem, t_lo, t_hi, fixed_at, objective=objective, limits=limits, duration=duration,
                deadline=settings.deadline,
            )  # fmt: skip
            if best is not None:
                return best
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
