"""The richer families' optimiser, :func:`optimise_family` (its NLP: :mod:`solver.families.family_nlp`)."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from solver import nlp as driver
from solver import nlp_step as step
from solver.errors import InputError
from solver.families.algebra import FamilyShape
from solver.families.family_nlp import W_SCALE, Structure, family_nlp
from solver.families.outcome import FamilyOutcome, finish_segment, range_miss, unit_segment, warm_epigraph
from solver.families.peak_rows import peak_grid_clusters
from solver.families.polynomial import FamilyCertificate, FamilyPath, FamilySegment, FamilyStart
from solver.objectives import criterion
from solver.optimise import peak_grid
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.result import PlanStatus, SolverStats
from solver.segments import Trajectory
from solver.single_step import SingleStepProblem

FloatArray = npt.NDArray[np.float64]


#: Least numbers of NLP nodes for the richer families (``SolverSettings`` values are used when larger):
#: Gauss–Legendre nodes for ∫(τ1² + τ2²) dt, uniform (then peak-refined) instants for the peak
#: objectives (more free coefficients can hide a peak between coarse instants), and the fixed grid of
#: w on which |x| <= 1 − margin is imposed (the nodes' own w values are added to it).
MIN_QUADRATURE_NODES = 31
MIN_PEAK_NODES = 101
MIN_X_GRID = 21
#: Both stages of a peak objective impose |x| <= 1 − margin on a fixed grid of this many ω only, not at
#: their time nodes' w: linear rows (no Hessian); the exact certificate still judges x. 0.91 of the time
#: per (8, 4) plan for the locating stage, 0.91 / 0.90 more (min_peak_torque / min_time) for the refined
#: one; some answers moved to
#: neighbouring local optima (docs/method.md, "The richer families' local optima").
COARSE_X_GRID = 41

#: A member as a plan: its path, exact certificate, segment and dense cost.
_Step = tuple[FamilyPath, FamilyCertificate, FamilySegment, float]

#: A solution is kept over the warm start only if it is not worse by more than this (relative).
_KEEP_TOL = 1e-12


#: Where the optimum does not depend on the duration (no limits, or min_time), the richer families'
#: NLPs run at the duration (a power of two times the request's) that puts the warm start's epigraph in
#: [1/4, 4]: then the peak-locating stage's Hessian floor and tolerances (solver.families.family_nlp)
#: mean the same for every request, and a plan is the same whatever its duration (bit for bit at
#: power-of-two multiples, to ~1e-6 otherwise; docs/method.md, "The richer families' local optima").
_UNIT_BAND = 4.0


def _epigraph_unit(epigraph: float) -> float:
    """The factor 2^k of the torque reference that puts min_peak_torque's epigraph ``epigraph`` (the warm
    start's, at the NLP's nodes) in [1/4, 4] (P scales as its inverse square), 1 when it lies there: under
    limits the duration cannot be rescaled (:data:`_UNIT_BAND`), and without this an epigraph of 1e5
    (no torque limit, P in N² m²) or 1e-8 (loose torque limits) met the locating stage's Hessian floor
    and tolerances 1e9 times off scale."""
    if not (math.isfinite(epigraph) and epigraph > 0.0) or 1.0 / _UNIT_BAND <= epigraph <= _UNIT_BAND:
        return 1.0
    return math.ldexp(1.0, round(math.log(epigraph) / math.log(4.0)))


def _a_scale(problem: SingleStepProblem) -> float:
    """Scale of the u-coefficients: a unit change of a_j / a_scale moves x by order one."""
    return 2.0 * problem.k.alpha3 * abs(problem.h) * 5.0


def optimise_family(
    problem: SingleStepProblem,
    shape: FamilyShape,
    *,
    objective: Objective,
    warm: FamilyStart,
    limits: Limits,
    duration: float,
    window: AttitudeWindow | None = None,
    settings: SolverSettings | None = None,
    fallback: bool = False,
) -> FamilyOutcome:
    """Choose every free coefficient of ``shape`` (and θ0_fin within ``window`` when given) for
    ``objective``, starting from ``warm``.

    ``problem`` must be a regular single step (no singular end, same elbow sign, θ1 moving); other
    problems get the structural status back. The paper's family (n = 4, k = 0) is not solved here but
    by :func:`solver.optimise.optimise_single_step` (its closed forms), refused with InputError.
    The result carries the exact certificate; a solution that fails it is not a success. When IPOPT
    ends worse than the warm start (a local minimum), the warm start is kept, so a family never
    returns a worse step than the member of a smaller family it started from. With ``fallback``
    (``warm`` is a smaller family's optimum for this request, not just a feasible point), the warm
    start also answers when IPOPT's answer is unusable (it gave up or hit its own time limit, or its
    optimum fails the certificate or breaks a limit between the NLP's nodes) and it keeps every limit.
    """
    settings = settings if settings is not None else SolverSettings()
    if shape.is_paper:
        raise InputError(
            "u_degree", shape.u_degree, "the paper's family is optimised by optimise_single_step"
        )
    if objective is Objective.FIXED_B4:
        raise InputError("objective", objective.value, "the richer families optimise every coefficient")
    if objective is Objective.MIN_TIME and limits.torque is None:
        raise InputError("limits.torque", None, "objective min_time needs torque limits")
    structure = problem.structure()
    if not structure.ok:
        return _failed(structure.status, structure.detail, shape, warm, duration)
    if problem.singular_start or problem.singular_end:
        which = "start" if problem.singular_start else "goal"
        return _failed(PlanStatus.SINGULAR_ENDPOINT, f"q2 is 0 or π at the {which}", shape, warm, duration)
    peak = objective is not Objective.MIN_TORQUE_SQUARED
    limited = limits.torque is not None or limits.joint_rate is not None
    key = Structure(
        shape=shape,
        objective=objective,
        torque_limits=limits.torque is not None,
        rate_limits=limits.joint_rate is not None,
        grid=max(settings.grid, MIN_X_GRID),
        quadrature_nodes=0 if peak else max(settings.time_grid, MIN_QUADRATURE_NODES),
        peak_nodes=max(settings.time_grid, MIN_PEAK_NODES) if peak or limited or limits.q1 else 0,
        q1_range=limits.q1 is not None,
        ranges=limits.has_ranges,
        fixed_attitude=window is None,
    )
    if peak:
        key = replace(key, clusters=peak_grid_clusters(key.peak_nodes))
    # a peak objective's uniform stage only locates the peaks (coarse tolerances, convexified Hessian);
    # both of its stages have their x rows on the fixed COARSE_X_GRID only
    locate_key = replace(key, node_x=False, grid=max(key.grid, COARSE_X_GRID))
    locate = family_nlp(locate_key, settings, coarse=True) if peak else None
    nlp = family_nlp(replace(locate_key, lean=True) if peak else key, settings)
    a_scale = _a_scale(problem)
    tref = limits.torque if limits.torque is not None else (1.0, 1.0)
    rlim = limits.joint_rate if limits.joint_rate is not None else (1.0, 1.0)

    def base(margin: float, taus: Any) -> list[float]:
        xw, q1 = (
            step.x_window(problem, margin),
            step.q1_window(problem, limits.q1, margin, goal_fixed=window is None),
        )
        edges = step.edge_flags(problem, limits.q1, goal_fixed=window is None, near=margin)
        packed = step.pack_step(
            nlp.params, problem, a_scale, t_nlp, xw, tref, rlim, taus, q1, edges, ref_scale
        )
        return [*packed, problem.goal.theta0]

    t_lo, t_hi = (problem.goal.theta0, problem.goal.theta0) if window is None else (window.lo, window.hi)
    u0, w0 = warm.padded(shape)
    z0 = [
        *(a / a_scale for a in u0),
        *(c / W_SCALE for c in w0),
        min(max(warm.theta0_final, t_lo), t_hi),
        0.0,
    ]
    # the epigraph value P is unused (fixed at 0) for min_torque_squared
    lbx = [-ca.inf] * (nlp.n_z - 2) + [t_lo, 0.0]
    ubx = [ca.inf] * (nlp.n_z - 2) + [t_hi, ca.inf if nlp.peak else 0.0]
    uniform = np.linspace(0.0, 1.0, key.peak_nodes).tolist()
    run = driver.Run()
    cert: FamilyCertificate | None = None
    accepted = False
    t_nlp = duration  # the duration the NLP sees: rescaled when the optimum does not depend on it
    if objective is Objective.MIN_TIME or not limited:
        p0 = warm_epigraph(problem, shape, (u0, w0, float(z0[-2])), duration, tref, rlim, limits)
        t_nlp = driver.balanced_duration(duration, p0, _UNIT_BAND)
    ref_scale = 1.0  # min_peak_torque under limits: the epigraph's unit (the limits' rows keep theirs)
    if objective is Objective.MIN_PEAK_TORQUE and limited:
        ref_scale = _epigraph_unit(float(nlp.check(z0, base(settings.margin, uniform))[0]))
    checks: dict[str, float] = {}

    def epigraph(x0: list[float], p: list[float]) -> list[float]:
        if nlp.peak:
            x0[-1] = 1.01 * float(nlp.check(x0, p)[0]) + 1e-9
        return x0

    def refine(z: FloatArray) -> Any:
        seg = FamilySegment(_path_of(problem, shape, z, a_scale), t_nlp, 0.0, 0.0, 0.0)
        return peak_grid(seg, key.peak_nodes, tref, rlim, key.rate_limits)

    def locked(z: FloatArray, p: list[float]) -> None:  # (grid cost, worst constraint) of z0 and z
        # z0 with its epigraph above its terms: else those rows alone made the warm start "infeasible"
        checks["cost0"], checks["gmax0"] = (float(v) for v in nlp.check(epigraph(list(z0), p), p))
        checks["cost"], checks["gmax"] = (float(v) for v in nlp.check(z, p))

    def certified(z: FloatArray) -> bool:  # the verdict on the last optimum is kept in ``accepted``
        nonlocal cert, accepted
        z[nlp.n_z - 2] = min(max(float(z[nlp.n_z - 2]), t_lo), t_hi)  # IPOPT may relax bounds by ~1e-8
        path = _path_of(problem, shape, z, a_scale)
        cert = path.certify()
        accepted = cert.satisfied
        if accepted and limits.has_ranges:
            unit = unit_segment(problem, path)
            accepted = not step.ranges_broken(problem, limits, unit, cert.as_certificate())
        return accepted

    z = driver.solve_stages(
        nlp.nlp, run, settings.deadline, margin=settings.margin,
        start=lambda prev: list(z0) if prev is None else prev.tolist(),
        params=lambda m, taus: base(m, uniform if taus is None else taus),
        refine=refine if key.peak_nodes else None, epigraph=epigraph, accept=certified,
        bounds={"lbx": lbx, "ubx": ubx, "ubg": 0.0}, locked=locked,
        coarse=None if locate is None else locate.nlp,
    )  # fmt: skip
    cost0, gmax0, nlp_cost, gmax = checks["cost0"], checks["gmax0"], checks["cost"], checks["gmax"]
    # For ∫τ² the Gauss–Legendre cost is the dense one (to ~1e-9), so a clearly better NLP optimum than
    # the warm start needs no dense check (both measured by the NLP, at its duration).
    decisive = objective is Objective.MIN_TORQUE_SQUARED and nlp_cost < cost0 * (1.0 - 1e-6)
    nlp_cost = ref_scale * criterion(objective).from_nlp(nlp_cost, t_nlp, duration)  # the request's units
    solver_stats = replace(run.stats, objective=nlp_cost)
    theta0_final = float(z[nlp.n_z - 2])

    def outcome(status: PlanStatus, detail: str, **more: Any) -> FamilyOutcome:
        fields: dict[str, Any] = {"path": None, "certificate": None, "duration": duration, "cost": math.nan}
        fields.update(more)
        return FamilyOutcome(
            status, detail, shape, theta0_final, nlp_cost=nlp_cost, stats=solver_stats, **fields
        )

    status, detail = driver.plan_status(run.status, limited=limited or limits.has_ranges)
    if status is PlanStatus.OK and (not np.all(np.isfinite(z)) or gmax > 1e-6):
        status, detail = PlanStatus.SOLVER_FAILED, f"IPOPT: {run.status}, constraint violation {gmax:.3g}"
    path = _path_of(problem, shape, z, a_scale)

    def flown(member: FamilyPath) -> tuple[FamilySegment, float] | None:
        """The segment and dense cost of ``member``, None if it breaks a torque or rate limit."""
        seg, cost = finish_segment(problem, member, objective, limits, duration)
        # (min_time keeps the torque and rate limits by its duration; without them there is none)
        checked = objective is not Objective.MIN_TIME and (limits.torque or limits.joint_rate) is not None
        broken = checked and bool(limits.broken_by(*Trajectory((seg,)).peaks()))
        return None if broken or not math.isfinite(cost) else (seg, cost)

    def warm_step() -> _Step | None:
        """The warm start (path, certificate, segment, dense cost) if it is flyable and keeps every
        limit, else None: a member of this family, the fallback when IPOPT's answer is worse or unusable."""
        warm_path = FamilyPath.of(problem, shape, u0, w0, float(z0[nlp.n_z - 2]))
        warm_cert = warm_path.certify()
        if not warm_cert.satisfied or step.ranges_broken(
            problem, limits, unit_segment(problem, warm_path), warm_cert.as_certificate()
        ):
            return None
        return None if (found := flown(warm_path)) is None else (warm_path, warm_cert, *found)

    def kept_warm(found: _Step, why: str) -> FamilyOutcome:
        nonlocal theta0_final
        theta0_final = found[2].theta0_end
        return outcome(PlanStatus.OK, f"kept the warm start ({why})", path=found[0], certificate=found[1],
                       duration=found[2].duration, cost=found[3], kept_warm_start=True)  # fmt: skip

    # IPOPT's answer unusable (it gave up or hit its own time limit, or it breaks the certificate or a
    # limit between the nodes; not when the request's deadline passed):
    # the warm start (a smaller family's optimum) answers when it keeps every limit.
    answer = flown(path) if status is PlanStatus.OK and accepted else None
    if fallback and answer is None and run.status != driver.DEADLINE_STOP and (found := warm_step()):
        return kept_warm(found, f"IPOPT's answer is unusable: {detail or 'it breaks a limit'}")
    if status is not PlanStatus.OK:
        return outcome(*range_miss(problem, limits, path, status, detail))
    assert cert is not None
    if not cert.satisfied:
        detail = (
            f"the optimum fails the exact certificate (x in [{cert.x_min:.6g}, {cert.x_max:.6g}] over "
            f"θ1 in [{math.degrees(cert.w_min):.6g}°, {math.degrees(cert.w_max):.6g}°])"
        )
        return outcome(PlanStatus.SOLVER_FAILED, detail, certificate=cert)
    seg, cost = answer if answer is not None else finish_segment(problem, path, objective, limits, duration)
    # The warm start is a feasible member too: keep it if it is better on the dense grid.
    found = warm_step() if gmax0 <= 0.0 and not decisive else None
    if found is not None and found[3] < cost * (1.0 - _KEEP_TOL):
        return kept_warm(found, "IPOPT ended worse on the dense grid")
    return outcome(PlanStatus.OK, "", path=path, certificate=cert, duration=seg.duration, cost=cost)


def _path_of(problem: SingleStepProblem, shape: FamilyShape, z: FloatArray, a_scale: float) -> FamilyPath:
    a = [float(z[i]) * a_scale for i in range(shape.u_free)]
    c = [float(z[shape.u_free + j]) * W_SCALE for j in range(shape.w_extra)]
    return FamilyPath.of(problem, shape, a, c, float(z[shape.u_free + shape.w_extra]))


def _failed(
    status: PlanStatus, detail: str, shape: FamilyShape, warm: FamilyStart, duration: float
) -> FamilyOutcome:
    return FamilyOutcome(
        status, detail, shape, warm.theta0_final, duration, math.nan, math.nan, None, None, SolverStats()
    )
