"""The paper family's NLP (u a quartic in w, b4 and θ0_fin free), built once per structure.

The system's α values, the boundary values and the limits are parameters
(:func:`solver.nlp_step.step_params`); the torques are those of the core (:mod:`solver.dynamics`,
:mod:`solver.polynomial`) applied to CasADi expressions. Two kinds: rows on a time grid with x rows on
a fixed grid (:func:`solver.nlp.solve_stages`; with a q1 range or a given b4), or the active-set NLP
(``exact``; :mod:`solver.step_slots`): rows at slots that estimate the peaks (:mod:`solver.slot_rows`),
b4 boxed in its exact interval with θ0_fin fixed, x rows at its extremes with θ0_fin free, q1 rows at
its extremes under a q1 range (:mod:`solver.q1_slots`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import casadi as ca
import numpy as np

from solver.dynamics import arm_loads, elbow_rates
from solver.model import Coefficients
from solver.nlp import NO_MIN_REFINEMENT, Nlp, Params, Solve, cached, coarse_options, slot_options
from solver.nlp import solver_builds as _solver_builds
from solver.nlp_step import edge_rows, shoulder_angle, step_params
from solver.objectives import NlpRefs, criterion
from solver.polynomial import QuarticPath, quintic
from solver.problem import Objective, SolverSettings
from solver.slot_rows import PER_CURVE, curve_count, peak_squares, x_extremes

__all__ = ["FixedTheta", "PaperNlp", "PaperStructure", "paper_nlp", "solver_builds"]


#: IPOPT's options for the active-set NLP with θ0_fin free, beyond slot_options: no iterative refinement
#: of the KKT solves unless their residual asks for it (measured on bench/plan_latency.py's 102 window
#: requests: 6.17 IPOPT iterations per request instead of 6.20, ~5% less time per solve, every optimum
#: within 5e-15 of the refined one's peak).
WINDOW_OPTIONS: dict[str, Any] = NO_MIN_REFINEMENT


@dataclass(frozen=True)
class PaperStructure:
    """What an NLP of the paper family is built for (one NLP per structure and settings)."""

    objective: Objective
    torque_limits: bool
    rate_limits: bool
    grid: int
    time_grid: int
    q1_range: bool = False  # rows q1_lo <= θ1 − θ0 <= q1_hi on the time grid (at q1_slots when exact)
    ranges: bool = False  # joint ranges or a keep-out disc: the end rows of solver.nlp_step.edge_rows
    # θ0_fin fixed (solver.step_slots): b4 boxed in its exact interval, no x rows, the torque rows at
    # ``time_grid`` slots, ∫τ² on ``quadrature`` uniform nodes of its own
    exact: bool = False
    quadrature: int = 0
    x_slots: int = 0  # exact with θ0_fin free: rows for x at these ω slots (solver.step_slots)
    q1_slots: int = 0  # exact with a q1 range: rows for q1 at these ω slots (solver.q1_slots)


class PaperNlp:
    """One cached IPOPT solver (:class:`solver.nlp.Nlp`, with its lock) and its helper function."""

    def __init__(self, key: PaperStructure, settings: SolverSettings) -> None:
        self.key = key
        z = ca.SX.sym("z", 3)  # (b4 / b4_scale, θ0_fin, epigraph value P)
        own_slots = curve_count(key.rate_limits) * PER_CURVE if key.exact else 0
        self.params = params = step_params(
            key.time_grid, own_slots=own_slots, x_nodes=key.x_slots, q1_nodes=key.q1_slots
        )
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
        if key.q1_slots:  # q1 at its extremes (solver.q1_slots); the goal's is a bound on θ0_fin
            q1_top, q1_bottom = _q1_rows(z, params, key.q1_slots)
            g += [params["q1_range"][0] - q1_bottom, q1_top - params["q1_range"][1]]
        elif key.q1_range:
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
        # a solve takes ~6-10 iterations of ~0.4 ms: the deadline is looked at every 4th (a look costs
        # ~0.05 ms; the active-set solves, ~5-6 iterations from the scans' starts, every 8th)
        nlp = {"x": z, "p": p, "f": obj, "g": gg}
        options = settings.ipopt_options()
        if key.exact:
            options = slot_options(options)
        if key.x_slots:
            options = {**options, **WINDOW_OPTIONS}
        if key.exact and not key.x_slots:  # θ0_fin fixed: a parameter, not a variable
            theta = {"x": ca.vertcat(z[0], z[2]), "p": ca.vertcat(p, z[1]), "f": obj, "g": gg}
            self.nlp: Nlp = FixedTheta(f"ffplan_{key.objective.value}_fixed", theta, options, check_every=8)
        else:
            self.nlp = Nlp(f"ffplan_{key.objective.value}", nlp, options, check_every=8 if key.exact else 4)
        # the uniform-node stage of a peak objective only locates the peaks (solve_stages); the
        # integral objective has no such stage
        self.coarse: Nlp | None = None
        if key.objective is not Objective.MIN_TORQUE_SQUARED and not key.exact:
            self.coarse = Nlp(f"ffplan_{key.objective.value}_coarse", nlp,
                              coarse_options(settings.ipopt_options()), check_every=4)  # fmt: skip
        self.lock = self.nlp.lock
        self.profile = ca.Function("profile", [z, p], [ca.vertcat(tau1, tau2), ca.vertcat(rate1, rate2)])
        #: exact: the objective (the largest peak term for an epigraph) and the largest limit term at
        #: the slots, at a point z (the epigraph's start)
        self.merit: ca.Function | None = None
        if key.exact:
            s_obj = ca.mmax(ca.vertcat(*peaks)) if crit.epigraph else obj
            s_viol = ca.mmax(ca.vertcat(*limit_rows)) if limit_rows else ca.SX(-1.0)
            self.merit = ca.Function("merit", [z, p], [s_obj, s_viol])


class FixedTheta(Nlp):
    """An NLP whose θ0_fin (z[1]) is a parameter: solved, like the others, with z = (b4 / b4_scale,
    θ0_fin, P) in x0, lbx, ubx and the solution (θ0_fin from x0). IPOPT then differentiates in two
    variables, not three (the exact Hessian is most of an iteration's cost)."""

    def solve(self, deadline: float | None = None, **args: Any) -> Solve:
        """:meth:`Nlp.solve` with z's θ0_fin moved into the parameters."""
        x0 = np.asarray(args["x0"], dtype=float).ravel()
        theta = float(x0[1])
        mapped = dict(args)
        for name in ("x0", "lbx", "ubx"):
            if name in args:
                v = np.broadcast_to(np.asarray(args[name], dtype=float).ravel(), (3,))
                mapped[name] = [float(v[0]), float(v[2])]
        mapped["p"] = [*np.asarray(args["p"], dtype=float).ravel().tolist(), theta]
        solve = super().solve(deadline, **mapped)
        x = np.asarray([solve.x[0], theta, solve.x[1]], dtype=float)
        return replace(solve, x=x)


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
    w_in, h, sigma, duration = (params[n] for n in ("w_in", "h", "sigma", "duration"))
    path = _path(z, params)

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
    path = _path(z, params)
    return x_extremes(lambda xi: path.x(params["h"] * xi)[0], params["xis"], params["x_own"])


def _q1_rows(z: Any, params: Params, n: int) -> tuple[Any, Any]:
    """q1 = θ1 − θ0 estimated at its maxima and minima near the ``n`` slots ``q1is`` (normalised ω;
    :func:`solver.slot_rows.x_extremes`)."""
    k, path, h = _symbolic_k(params), _path(z, params), params["h"]

    def q1(xi: Any) -> Any:
        omega = h * xi
        x = path.x(omega)[0]
        s2 = params["sigma"] * ca.sqrt(ca.fmax(1.0 - x * x, 1e-12))
        return shoulder_angle(k, params["w_in"] + omega, path.u(omega), x, s2)

    return x_extremes(q1, params["q1is"], params["q1_own"], n)


def _path(z: Any, params: Params) -> QuarticPath:
    """The quartic of the NLP point z = (b4 / b4_scale, θ0_fin, P), symbolic."""
    k = _symbolic_k(params)
    w_in, h, u_in, v_in, v_fin = (params[n] for n in ("w_in", "h", "u_in", "v_in", "v_fin"))
    u_fin = k.alpha0 * z[1] + params["u_fin_rest"]
    return QuarticPath.through(k, w_in, w_in + h, u_in, u_fin, v_in, v_fin, z[0] * params["coef_scale"])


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


def paper_nlp(key: PaperStructure, settings: SolverSettings) -> PaperNlp:
    """The cached NLP for this structure and settings, built on first use (once, even under threads)."""
    return cached("paper", (key, settings), lambda ks: PaperNlp(*ks))
