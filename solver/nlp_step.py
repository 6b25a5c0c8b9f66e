"""The parameters of the single-step NLPs (every family) and the limit windows they impose.

:func:`step_params` names the parameters, :func:`pack_step` fills them for one request. The band of
x = cos q2 (joint ranges, keep-out disc; docs/method.md fact 8) and the shoulder range q1 = θ1 − θ0 are
imposed a margin inside (:func:`x_window`, :func:`q1_window`); q1 involves θ0(t), so it is a nonlinear
row per time node (:func:`shoulder_angle`). After a solve, :func:`ranges_broken` checks a candidate
exactly (x) and densely (q1) as the planner will.
"""

from __future__ import annotations

import math
from typing import Any

import casadi as ca
import numpy as np

from solver.certificate import Certificate
from solver.joint_limits import limit_margins
from solver.nlp import LIMIT_SAFETY, Params
from solver.objectives import NlpRefs
from solver.problem import Limits, Objective
from solver.segments import Segment, Trajectory
from solver.single_step import SingleStepProblem
from solver.transform import theta0_of_u

__all__ = [
    "EDGE_TOL",
    "edge_flags",
    "edge_rows",
    "epigraph_start",
    "limit_refs",
    "pack_step",
    "peak_grid",
    "q1_window",
    "ranges_broken",
    "shoulder_angle",
    "step_params",
    "x_window",
]


def step_params(nodes: int, own_slots: int = 0, x_nodes: int = 0, q1_nodes: int = 0) -> Params:
    """The parameters of a single-step NLP (every family): the system's α0..α3, the step's boundary
    values, the scale of the free coefficients, the duration the NLP sees, the window [x_lo, x_hi] of
    x = cos q2 (:func:`x_window`), the torque reference and limits, the rate limits, the shoulder range
    [q1_lo, q1_hi] and the end flags of :func:`edge_flags` (used only by NLPs built with ranges) and
    ``nodes`` normalised instants τ; ``own_slots``: and a flag for each of the first ``own_slots``
    instants, 1.0 where its curve's row there is a peak estimate (:mod:`solver.slot_rows`);
    ``x_nodes``: and that many normalised ω for the rows of x, with a flag each for its maxima, then
    for its minima; ``q1_nodes``: likewise for the rows of q1 (``q1is``, ``q1_own``)."""
    sizes = {"alpha": 4, "w_in": 1, "h": 1, "u_in": 1, "v_in": 1, "v_fin": 1, "u_fin_rest": 1, "sigma": 1,
             "coef_scale": 1, "duration": 1, "x_lo": 1, "x_hi": 1, "torque_ref": 2, "torque_limit": 2,
             "rate_limit": 2, "q1_range": 2, "edges": 8, "taus": nodes}  # fmt: skip
    if own_slots:
        sizes["slot_own"] = own_slots
    if x_nodes:
        sizes["xis"] = x_nodes
        sizes["x_own"] = 2 * x_nodes
    if q1_nodes:
        sizes["q1is"] = q1_nodes
        sizes["q1_own"] = 2 * q1_nodes
    return Params("p", sizes)


def x_window(problem: SingleStepProblem, margin: float) -> tuple[float, float]:
    """The window (lo, hi) the NLPs keep x = cos q2 in: the problem's band (joint ranges, keep-out disc;
    [−1, 1] without them) ``margin`` inside, the margin capped at half the ends' distance to the band
    (the ends are fixed: a window that excluded them would make the NLP infeasible)."""
    band = problem.band
    ends = (math.cos(problem.q2_in), math.cos(problem.q2_fin))
    room = min(min(x - band.lo, band.hi - x) for x in ends)
    m = min(margin, 0.5 * max(room, 0.0))
    return band.lo + m, band.hi - m


def q1_window(
    problem: SingleStepProblem, q1: tuple[float, float] | None, margin: float, goal_fixed: bool
) -> tuple[float, float]:
    """The shoulder range the NLPs keep q1 = θ1 − θ0 in: ``q1`` ``margin`` inside (capped at half the
    start's, and with a fixed θ0_fin the goal's, distance to the range); (0, 0) without a range."""
    if q1 is None:
        return 0.0, 0.0
    ends = [problem.start.theta1 - problem.start.theta0]
    if goal_fixed:
        ends.append(problem.goal.theta1 - problem.goal.theta0)
    room = min(min(q - q1[0], q1[1] - q) for q in ends)
    m = min(margin, 0.5 * max(room, 0.0))
    return q1[0] + m, q1[1] - m


def shoulder_angle(k: Any, theta1: Any, u: Any, x: Any, s2: Any) -> Any:
    """q1 = θ1 − θ0 with θ0 from u (:func:`solver.transform.theta0_of_u`) at cos q2 = x, sin q2 = s2
    (CasADi; q2 = atan2(s2, x) is smooth wherever s2 is)."""
    q2 = ca.atan2(s2, x)
    return theta1 - theta0_of_u(k, u, theta1 + q2, s2)


#: An end closer than this to a limit is on it (:func:`edge_flags`).
EDGE_TOL = 1e-9


def edge_flags(
    problem: SingleStepProblem, q1: tuple[float, float] | None, goal_fixed: bool, near: float = EDGE_TOL
) -> tuple[float, ...]:
    """1.0 where an end of the step lies on a limit (within ``near``, at least :data:`EDGE_TOL`), else
    0.0, in the order of :func:`edge_rows`: x at the start on the band's lo, hi, at the goal on lo, hi;
    then q1 likewise (the goal's q1 only with a fixed θ0_fin). There the margin is capped (or none), and
    the rows make x (q1) leave the end into the range, so that it does not cross the limit between the
    NLP's nodes."""
    near = max(near, EDGE_TOL)
    band = problem.band
    flags = []
    for x in (math.cos(problem.q2_in), math.cos(problem.q2_fin)):
        flags += [
            abs(x - band.lo) <= near and band.lo > -1.0,
            abs(x - band.hi) <= near and band.hi < 1.0,
        ]
    ends = [problem.start.theta1 - problem.start.theta0, problem.goal.theta1 - problem.goal.theta0]
    for i, q in enumerate(ends):
        if q1 is None or (i == 1 and not goal_fixed):
            flags += [False, False]
        else:
            flags += [abs(q - q1[0]) <= near, abs(q - q1[1]) <= near]
    return tuple(1.0 if f else 0.0 for f in flags)


def edge_rows(k: Any, params: Params, slopes: tuple[Any, Any]) -> list[Any]:
    """The rows (<= 0) that make x and q1 leave an end that lies on a limit into the range (weighted by
    the ``edges`` flags of :func:`edge_flags`): ``slopes`` are dx/dw at the start and the goal.

    Near an end, x − x_end ≈ x'(w_end)·(w − w_end), and q1' = dq1/dw = 1 + [(α1 + α2 + 2 α3 x) −
    (α2 + α3 x) x'/sin q2]/α0 (the momentum equation, θ0' = −[(α1 + α2 + 2 α3 x) + (α2 + α3 x) q2']/α0).
    """
    h, e = params["h"], params["edges"]
    rows: list[Any] = []
    q1_slopes = []
    for v, slope in zip((params["v_in"], params["v_fin"]), slopes, strict=True):
        x = (v - k.alpha1) / (2.0 * k.alpha3)
        s2 = params["sigma"] * ca.sqrt(ca.fmax(1.0 - x * x, 1e-12))
        q1_slopes.append(
            1.0
            + ((k.alpha1 + k.alpha2 + 2.0 * k.alpha3 * x) - (k.alpha2 + k.alpha3 * x) * slope / s2) / k.alpha0
        )
    for base, pair in ((0, slopes), (4, tuple(q1_slopes))):
        start, goal = pair[0] * h, pair[1] * h  # > 0: rising along the motion
        terms = (-start, start, goal, -goal)
        # an end off its limits gets the inactive row −1 <= 0, not 0 <= 0: a row that is always active
        # with a zero gradient breaks IPOPT's interior (it reported feasible problems infeasible)
        rows += [e[base + i] * terms[i] - (1.0 - e[base + i]) for i in range(4)]
    return rows


def limit_refs(torque_ref: tuple[float, float], rate_limit: tuple[float, float]) -> NlpRefs:
    """The numeric references the single-step NLPs' terms are packed with (:func:`pack_step`):
    ``torque_ref``, and the limits ``LIMIT_SAFETY`` inside (``torque_ref`` is the torque limit when
    there is one, so that the dense check after the solve passes)."""
    safe = 1.0 - LIMIT_SAFETY
    limit = (torque_ref[0] * safe, torque_ref[1] * safe)
    return NlpRefs(torque_ref, limit, (rate_limit[0] * safe, rate_limit[1] * safe))


def pack_step(
    params: Params,
    problem: SingleStepProblem,
    coef_scale: float,
    duration: float,
    window: tuple[float, float],
    torque_ref: tuple[float, float],
    rate_limit: tuple[float, float],
    taus: Any,
    q1_range: tuple[float, float] = (0.0, 0.0),
    edges: tuple[float, ...] = (0.0,) * 8,
    ref_scale: float = 1.0,
) -> list[float]:
    """The :func:`step_params` vector of ``problem``: ``window`` is (x_lo, x_hi) (:func:`x_window`),
    ``q1_range`` the shoulder window (:func:`q1_window`), ``edges`` :func:`edge_flags`; the references
    are :func:`limit_refs`', the objective's torque reference times ``ref_scale`` (the limits are not
    scaled). Slot flags are 0.0, x and q1 slots evenly spaced."""
    k, refs = problem.k, limit_refs(torque_ref, rate_limit)
    weights: dict[str, Any] = {}
    if "slot_own" in params.sizes:
        weights["slot_own"] = [0.0] * params.sizes["slot_own"]
    for slots, flags in (("xis", "x_own"), ("q1is", "q1_own")):
        if slots in params.sizes:
            n = params.sizes[slots]
            weights.update({slots: [(i + 1.0) / (n + 1.0) for i in range(n)], flags: [0.0] * (2 * n)})
    return params.pack(
        alpha=(k.alpha0, k.alpha1, k.alpha2, k.alpha3), w_in=problem.start.theta1, h=problem.h,
        u_in=problem.u_in, v_in=problem.v_in, v_fin=problem.v_fin, u_fin_rest=problem.u_fin_rest,
        sigma=float(problem.sigma), coef_scale=coef_scale, duration=duration, x_lo=window[0],
        x_hi=window[1], torque_ref=(torque_ref[0] * ref_scale, torque_ref[1] * ref_scale),
        torque_limit=refs.torque_limit,
        rate_limit=refs.rate_limit, q1_range=q1_range, edges=edges, taus=taus,
        **weights,
    )  # fmt: skip


def ranges_broken(
    problem: SingleStepProblem, limits: Limits, segment: Segment, certificate: Certificate
) -> str:
    """What a candidate step breaks among the joint ranges and the keep-out disc, with the limit and
    by how much, or '' (q2 and the disc exactly from ``certificate``, q1 at
    :data:`~solver.joint_limits.DENSE_SAMPLES` instants; :func:`~solver.joint_limits.limit_margins`)."""
    if not limits.has_ranges:
        return ""
    margins = limit_margins(problem.system, limits, Trajectory((segment,)), certificate)
    return margins.broken(limits)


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


def epigraph_start(
    objective: Objective,
    tau: np.ndarray[Any, np.dtype[np.float64]],
    rate: np.ndarray[Any, np.dtype[np.float64]],
    tref: tuple[float, float],
    rlim: tuple[float, float],
    rate_limits: bool,
) -> float:
    """A feasible starting value of the epigraph variable P (of the single-step NLPs), computed in numpy
    floats (no overflow: an absurd ratio gives a huge but finite start)."""
    n = tau.shape[0] // 2
    with np.errstate(over="ignore"):
        terms = [np.max(np.abs(tau[:n])) / tref[0], np.max(np.abs(tau[n:])) / tref[1]]
        peak = np.max(np.square(terms))
        if objective is Objective.MIN_TIME and rate_limits:
            rates = [np.max(np.abs(rate[:n])) / rlim[0], np.max(np.abs(rate[n:])) / rlim[1]]
            peak = max(peak, np.max(np.power(rates, 4)))
    return float(min(peak * 1.01 + 1e-9, 1e300))
