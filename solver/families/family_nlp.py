"""The richer families' NLP: one CasADi/IPOPT solver per :class:`Structure` (built once, cached), its
rows, options and check function. :func:`solver.families.optimise.optimise_family` solves it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from solver import nlp as driver
from solver import nlp_step as step
from solver.families.algebra import FamilyShape
from solver.families.general import PolynomialFamily
from solver.families.peak_rows import cluster_tops, peak_grid_uniform
from solver.objectives import NlpRefs, criterion
from solver.problem import Objective, SolverSettings

FloatArray = npt.NDArray[np.float64]

#: Scale of the w(t) coefficients in the NLP (τ³(1 − τ)³ peaks at 1/64).
W_SCALE = 16.0

#: Stop after a few consecutive iterations at the acceptable level (the richer NLPs reach dual
#: infeasibility ~1e-9 quickly, then stall on round-off); no minimum iterative refinement of the KKT
#: solves; common subexpressions evaluated once. Measured in docs/method.md, "The richer families'
#: local optima" (0.94 and 0.96 of the time per (8, 4) plan). No residual check of the KKT solves
#: (``fast_step_computation``): on the bench's 102 requests with (8, 4), min_peak_torque / min_time /
#: min ∫τ², the same IPOPT iterations, 0.94-0.99 of the time, every answer within 4e-12 but one
#: peak 1.4e-5 higher and one duration 3.6e-9 longer.
_IPOPT_EXTRA: dict[str, Any] = {
    "ipopt.acceptable_iter": 3,
    "ipopt.fast_step_computation": "yes",
    **driver.NO_MIN_REFINEMENT,
    "oracle_options": {"cse": True},
}
#: IPOPT's tolerance for the richer families is at least this: tighter changes their optimal cost by
#: less than 1e-11 (relative) and costs iterations.
_TOL_FLOOR = 1e-8
#: The peak-locating stage's IPOPT: the Hessian of the Lagrangian made positive definite (CasADi's
#: eigen-clip: eigenvalues at least 1e-4), which stops the Newton steps of 1e3-3e4 (scaled coefficients)
#: along flat directions that sent some solves astray for 50-400 iterations; tolerances 3e-4 / 3e-3.
_LOCATE: dict[str, Any] = {
    "convexify_strategy": "eigen-clip",
    "convexify_margin": 1e-4,
    "ipopt.tol": 3e-4,
    "ipopt.acceptable_tol": 3e-3,
}


@dataclass(frozen=True)
class Structure:
    """What one family NLP is built for (the key of its cache): the family, the objective, which
    limits carry rows and the sizes of its grids; a request only sets the NLP's parameters."""

    shape: FamilyShape
    objective: Objective
    torque_limits: bool
    rate_limits: bool
    grid: int
    quadrature_nodes: int  # Gauss–Legendre nodes of ∫τ² (0: none)
    peak_nodes: int  # time nodes passed as parameters, for peaks and limits (0: none)
    q1_range: bool = False  # rows q1_lo <= θ1 − θ0 <= q1_hi on the time nodes
    ranges: bool = False  # joint ranges or a keep-out disc: the end rows of solver.nlp_step.edge_rows
    clusters: int = 0  # rows on the parabola tops of the peak nodes' clusters (see FamilyNlp)
    lean: bool = False  # no rows of the peak terms at the clusters' own instants (see FamilyNlp)
    node_x: bool = True  # rows of x at the time nodes' w too, not only on the fixed ω grid
    fixed_attitude: bool = False  # θ0_fin given (no window): a parameter of the NLP, not a variable


def _gauss_legendre(n: int) -> tuple[FloatArray, FloatArray]:
    """Gauss–Legendre nodes and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return np.asarray(0.5 * (x + 1.0), dtype=float), np.asarray(0.5 * w, dtype=float)


class FamilyNlp:
    """One cached IPOPT solver per structure, its check function and a lock (one user at a time).

    Variables: z = (a / a_scale (n − 3), c / W_SCALE (k), θ0_fin, P (epigraph value)).
    Parameters: :func:`solver.nlp.step_params` with ``key.peak_nodes`` time nodes τ (maybe none), then
    θ0_fin (used with ``key.fixed_attitude``; the variable θ0_fin is then fixed at it and unused).

    ∫(τ1² + τ2²) dt uses ``key.quadrature_nodes`` Gauss–Legendre nodes, which cluster at the ends where
    the richer families' torques ramp up from zero, and integrate the smooth torque profiles to near
    machine precision. Peak objectives (the squared epigraph P >= (τj/ref_j)²; min_time also
    P >= (q̇j/q̇max_j)⁴, so that T* = T P^¼) and the limits hold on the parameter nodes: uniform first,
    then refined onto the peaks of the first solution (:func:`solver.nlp_step.peak_grid`: its uniform
    part, then three instants around each peak). With ``key.clusters``, each such cluster also has a
    row on the top of the parabola through its three values (:func:`cluster_tops`), so the optimum
    cannot hide a peak between the instants (measured: the dense peak exceeded the epigraph by 0.1-0.8%
    without them). ``key.lean`` leaves out the plain rows at the clusters' own instants: a cluster's top
    is at least each of its three values, so the feasible set is the same (on the bench's (8, 4)
    requests the same optima to 6.6e-10, 9-11% less time per plan). ``coarse``: built with
    :func:`solver.nlp.coarse_options` and ``_LOCATE``'s convexified Hessian (the peak-locating stage;
    without ``lean``, which changes its path). |x| <= 1 − margin holds on ``key.grid`` fixed ω and, with
    ``key.node_x``, at the nodes' own w (both stages of a peak objective have the fixed grid only,
    :data:`solver.families.optimise.COARSE_X_GRID`).
    """

    def __init__(self, key: Structure, settings: SolverSettings, coarse: bool = False) -> None:
        self.key = key
        shape = key.shape
        self.peak = key.objective is not Objective.MIN_TORQUE_SQUARED
        self.n_z = shape.u_free + shape.w_extra + 2
        z = ca.SX.sym("z", self.n_z)
        self.params = params = step.step_params(key.peak_nodes)
        p = params.sym
        n_u, n_w = shape.u_free, shape.w_extra
        free = [z[i] * params["coef_scale"] for i in range(n_u)] + [z[n_u + j] * W_SCALE for j in range(n_w)]
        # a given θ0_fin is the NLP's last parameter (its variable is then fixed and unused), so that
        # no derivative is taken in it (and the Hessian has no curvature in a direction IPOPT removes)
        theta0 = ca.SX.sym("theta0_fin")
        member = PolynomialFamily(shape).symbolic(
            params, free, theta0 if key.fixed_attitude else z[n_u + n_w]
        )
        p_all = ca.vertcat(p, theta0)
        tref1, tref2 = params["torque_ref"][0], params["torque_ref"][1]
        tlim1, tlim2 = params["torque_limit"][0], params["torque_limit"][1]
        rlim1, rlim2 = params["rate_limit"][0], params["rate_limit"][1]
        duration = params["duration"]
        epi = z[self.n_z - 1]
        xis: list[Any] = [ca.DM(np.arange(1, key.grid + 1) / (key.grid + 1))]
        obj: Any = epi
        grid_cost: Any = epi
        g: list[Any] = []  # <= 0
        if key.quadrature_nodes:
            nodes, weights = _gauss_legendre(key.quadrature_nodes)
            quad = member(ca.DM(nodes))
            xis.append(quad.xi)
            obj = duration * ca.dot(ca.DM(weights), quad.tau1 * quad.tau1 + quad.tau2 * quad.tau2)
            grid_cost = obj
        if key.peak_nodes:
            prof = member(params["taus"])
            if key.node_x:
                xis.append(prof.xi)
            tau1, tau2, rate1, rate2 = prof.tau1, prof.tau2, prof.d_q1, prof.d_q2
            crit = criterion(key.objective)
            refs = NlpRefs((tref1, tref2), (tlim1, tlim2), (rlim1, rlim2))
            terms = crit.peak_terms((tau1, tau2), (rate1, rate2), refs, key.rate_limits)
            rows = crit.limit_terms((tau1, tau2), (rate1, rate2), refs, key.torque_limits, key.rate_limits)
            if key.clusters:
                first = peak_grid_uniform(key.peak_nodes)
                keep = first if key.lean else key.peak_nodes
                terms = [ca.vertcat(t[:keep], cluster_tops(t, first, key.clusters)) for t in terms]
                rows = [ca.vertcat(r[:keep], cluster_tops(r, first, key.clusters)) for r in rows]
            if terms:
                g += [t - epi for t in terms]
                grid_cost = ca.mmax(ca.vertcat(*terms))
            g += rows
            if key.q1_range:
                q1 = member.q1(prof, params["w_in"])
                g += [params["q1_range"][0] - q1, q1 - params["q1_range"][1]]
        if key.ranges:
            g += step.edge_rows(member.k, params, (member.x_w(0.0), member.x_w(1.0)))
        xs = member.x(ca.vertcat(*xis))
        gg = ca.vertcat(xs - params["x_hi"], params["x_lo"] - xs, *g)
        options = {**settings.ipopt_options(), **_IPOPT_EXTRA, "ipopt.tol": max(settings.tol, _TOL_FLOOR)}
        self.nlp = driver.Nlp(
            f"ffplan_family_{shape.u_degree}_{shape.w_extra}_{key.objective.value}{'_coarse' * coarse}",
            {"x": z, "p": p_all, "f": obj, "g": gg},
            {**driver.coarse_options(options), **_LOCATE} if coarse else options,
            check_every=2,
        )
        self.lock = self.nlp.lock
        #: (grid objective, largest constraint value) at (z, p)
        self.check = ca.Function("check", [z, p_all], [grid_cost, ca.mmax(gg)])


def family_solver_builds() -> int:
    """How many family NLPs have been built in this process (a solver is never built per request)."""
    return driver.solver_builds("family")


def family_nlp(key: Structure, settings: SolverSettings, coarse: bool = False) -> FamilyNlp:
    """The cached NLP of ``key`` (``coarse``: built with the peak-locating stage's options)."""
    return driver.cached("family", (key, settings, coarse), lambda ks: FamilyNlp(*ks))
