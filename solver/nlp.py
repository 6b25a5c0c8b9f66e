"""The one CasADi/IPOPT driver: build-once cache, a lock per solver, the deadline, statistics and the
mapping of IPOPT's return status onto :class:`~solver.result.PlanStatus`.

Every NLP in the core (single steps of every family, the collocation refinement) is an :class:`Nlp`:
built once per structure through :func:`cached` (never per request), solved under its lock, stopped
by an iteration callback when the request's deadline (an absolute :func:`time.monotonic` instant)
passes. IPOPT's own ``max_cpu_time`` and ``max_wall_time`` bound each solve as configured; the
deadline caps it further to what remains of the request's time.

The single-step NLPs' parameters and limit windows are in :mod:`solver.nlp_step`.

Status mapping (:func:`plan_status`): converged → OK; a time limit or the deadline → SOLVER_TIMEOUT
(only then); an infeasible problem → LIMITS_INFEASIBLE under limits, else the caller's "no solution";
anything else (the iteration limit, a restoration failure, ...) → SOLVER_FAILED, with IPOPT's own
status in the detail and the statistics.
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Hashable, Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

import casadi as ca
import numpy as np
import numpy.typing as npt

from solver.result import PlanStatus, SolverStats

__all__ = [
    "BOUND_RELAX",
    "COARSE_TOL",
    "CONVERGED",
    "DEADLINE_STOP",
    "NO_MIN_REFINEMENT",
    "SLOT_HEADROOM",
    "TIME_LIMITS",
    "Nlp",
    "Params",
    "Run",
    "Solve",
    "balanced_duration",
    "cached",
    "coarse_options",
    "expired",
    "ipopt_options",
    "plan_status",
    "slot_options",
    "solve_stages",
    "solver_builds",
]

FloatArray = npt.NDArray[np.float64]

#: IPOPT return statuses that count as a solution.
CONVERGED = frozenset({"Solve_Succeeded", "Solved_To_Acceptable_Level"})
#: IPOPT return statuses that mean a time limit was reached.
TIME_LIMITS = frozenset({"Maximum_CpuTime_Exceeded", "Maximum_WallTime_Exceeded"})
#: Limits are enforced this much inside in the NLPs, so that the dense check after the solve passes.
LIMIT_SAFETY = 1e-3
#: The status IPOPT reports when the deadline callback stopped it.
DEADLINE_STOP = "User_Requested_Stop"
#: IPOPT's default ``bound_relax_factor``: a variable may end that much (× max(1, |bound|)) outside.
BOUND_RELAX = 1e-8


def ipopt_options(max_iter: int, max_cpu_time: float, tol: float, acceptable_tol: float) -> dict[str, Any]:
    """IPOPT's options for every solve here: silent, bounded in iterations, CPU and wall time [s]."""
    return {
        "ipopt.print_level": 0,
        "print_time": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": max_iter,
        "ipopt.max_cpu_time": max_cpu_time,
        "ipopt.max_wall_time": max_cpu_time,
        "ipopt.tol": tol,
        "ipopt.acceptable_tol": acceptable_tol,
        "ipopt.mu_strategy": "adaptive",
    }


#: IPOPT's tolerances for a stage that only locates the peaks (see :func:`solve_stages`).
COARSE_TOL = 1e-3


def coarse_options(options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` (:func:`ipopt_options`) with the tolerances of a peak-locating stage."""
    return {**options, "ipopt.tol": COARSE_TOL, "ipopt.acceptable_tol": 10.0 * COARSE_TOL}


#: No iterative refinement of IPOPT's KKT solves unless their residual asks for it (IPOPT's default is at
#: least one step per solve): for the window NLP (solver.paper_nlp) and the richer families' NLPs, where
#: it saved 5-7% of each solve's time without moving an optimum (see their uses).
NO_MIN_REFINEMENT: dict[str, Any] = {"ipopt.min_refinement_steps": 0}


#: The constraint violation IPOPT may leave in the slot NLPs (its default, 1e-4, exceeds their tolerance).
SLOT_VIOL_TOL = 1e-9


#: The linear algebra of the active-set NLPs' KKT systems (a few rows): no scaling of the matrix
#: (measured in one process on 32 requests of each objective: 2.5% less time per plan, the same optima
#: to 1e-9; dropping the residual check and the iterative refinement as well saved 3.5% more, but made
#: some hard random requests of tests/solver/test_planner.py take twice the iterations).
_SMALL_SYSTEMS: dict[str, Any] = {"ipopt.mumps_permuting_scaling": 0, "ipopt.mumps_scaling": 0}
#: The barrier parameter the active-set NLPs start from (:func:`slot_options`): IPOPT's floor
#: (``mu_min``), so that no iteration only lowers it.
SLOT_MU = 1e-11
#: The active-set NLPs' epigraph starts this much (relative) above the largest of their rows at the start.
SLOT_HEADROOM = 1e-2


def slot_options(options: Mapping[str, Any]) -> dict[str, Any]:
    """``options`` (:func:`ipopt_options`) for the active-set NLPs: constraints met to SLOT_VIOL_TOL,
    and the barrier of a start near the optimum. Their start is the best point of a scan of every
    variable (b4, and θ0_fin when free: solver.window_scan), strictly inside (its epigraph above its
    rows), so IPOPT starts with the barrier at its floor, SLOT_MU (Newton steps on the KKT conditions
    from the start), and leaves the start where it is rather than pushing it into the interior (bound
    pushes of 1e-8); the adaptive rule's quality-function search took half of each iteration on these
    2-variable problems. Measured on 42 requests: 5.3 IPOPT iterations per min_peak_torque plan (6.0
    from a barrier of 1e-8, which then needs an iteration to lower it; 8.1 from 1e-5 before the scans
    of docs/method.md fact 10), every optimum within 1e-9 of those; the seeded random requests of
    tests/solver/test_planner.py: 1256 iterations in all and at most 118 per request (1275 and 62 from
    1e-8)."""
    start = {
        f"ipopt.{name}": 1e-8 for name in ("bound_push", "bound_frac", "slack_bound_push", "slack_bound_frac")
    }
    return {
        **options,
        "ipopt.constr_viol_tol": SLOT_VIOL_TOL,
        "ipopt.mu_strategy": "monotone",
        "ipopt.mu_init": SLOT_MU,
        **start,
        **_SMALL_SYSTEMS,
    }


def balanced_duration(duration: float, epigraph: float, band: float = 1e6) -> float:
    """The duration [s] at which to solve an NLP whose optimal path does not depend on the duration
    (no limits, or ``min_time``; docs/method.md fact 5): T·2^k that puts the warm start's squared peak
    ratio ``epigraph`` (P ∝ T⁻⁴) in [1/4, 4], or T itself when P lies in [1/band, band] (by default
    [1e-6, 1e6]: well-scaled requests are solved as posed; the richer families pass 4). Powers of two
    keep the arithmetic exact; this lets a 0.01 s manoeuvre, or a system of 1e7 kg links, converge."""
    if not (math.isfinite(epigraph) and epigraph > 0.0) or 1.0 / band <= epigraph <= band:
        return duration
    return math.ldexp(duration, round(math.log(epigraph) / math.log(16.0)))


def expired(deadline: float | None) -> bool:
    """True when the absolute :func:`time.monotonic` instant ``deadline`` has passed."""
    return deadline is not None and time.monotonic() >= deadline


class _DeadlineCallback(ca.Callback):
    """IPOPT's iteration callback: asks it to stop once ``deadline`` has passed."""

    def __init__(self, name: str, n_x: int, n_g: int, n_p: int) -> None:
        ca.Callback.__init__(self)
        self._sizes = {"x": n_x, "lam_x": n_x, "g": n_g, "lam_g": n_g, "p": n_p, "lam_p": n_p, "f": 1}
        self.deadline: float | None = None
        self.construct(name, {})

    def get_n_in(self) -> int:
        return int(ca.nlpsol_n_out())

    def get_n_out(self) -> int:
        return 1

    def get_name_in(self, i: int) -> str:
        return str(ca.nlpsol_out(i))

    def get_name_out(self, i: int) -> str:
        return "stop"

    def get_sparsity_in(self, i: int) -> Any:
        n = self._sizes.get(str(ca.nlpsol_out(i)), 0)
        return ca.Sparsity.dense(n) if n else ca.Sparsity(0, 0)

    def eval(self, arg: Any) -> list[int]:
        return [1 if expired(self.deadline) else 0]


class Params:
    """Named NLP parameters (instead of positional slots): each name a scalar or a vector of a given
    size, all in one CasADi symbol :attr:`sym`; :meth:`pack` builds the numeric vector by name."""

    def __init__(self, name: str, sizes: Mapping[str, int]) -> None:
        self.sizes = dict(sizes)
        self.offsets: dict[str, int] = {}
        total = 0
        for key, size in self.sizes.items():
            self.offsets[key] = total
            total += size
        self.sym = ca.SX.sym(name, total)

    def __getitem__(self, name: str) -> Any:
        """The symbol of ``name`` (a scalar for size 1, else a column of its size)."""
        i, n = self.offsets[name], self.sizes[name]
        return self.sym[i] if n == 1 else self.sym[i : i + n]

    def pack(self, **values: Any) -> list[float]:
        """The parameter vector: every name given once, scalars or sequences of the declared size."""
        if set(values) != set(self.sizes):
            raise ValueError(f"parameters {sorted(set(self.sizes) ^ set(values))} missing or unknown")
        out: list[float] = []
        for key, size in self.sizes.items():
            v = values[key]
            flat = [float(v)] if size == 1 and np.ndim(v) == 0 else [float(x) for x in np.ravel(v)]
            if len(flat) != size:
                raise ValueError(f"parameter {key} has {len(flat)} values, not {size}")
            out += flat
        return out


@dataclass(frozen=True)
class Solve:
    """One IPOPT solve: the solution ``x``, the objective ``f``, IPOPT's status, iterations, time [s]."""

    x: FloatArray
    f: float
    status: str
    iterations: int
    elapsed: float

    @property
    def converged(self) -> bool:
        """True when IPOPT converged and the solution is finite."""
        return self.status in CONVERGED and bool(np.all(np.isfinite(self.x)))


class Nlp:
    """One built IPOPT solver with its lock (one solve at a time) and its deadline callback.

    ``problem`` is CasADi's ``{"x", "p", "f", "g"}``; ``options`` IPOPT's (:func:`ipopt_options`).
    ``check_every`` iterations the deadline is looked at.
    """

    def __init__(
        self, name: str, problem: Mapping[str, Any], options: Mapping[str, Any], check_every: int = 1
    ) -> None:
        self.lock = threading.Lock()
        x, p, g = problem["x"], problem["p"], problem["g"]
        self._callback = _DeadlineCallback(f"{name}_deadline", int(x.numel()), int(g.numel()), int(p.numel()))
        opts = {**options, "iteration_callback": self._callback, "iteration_callback_step": check_every}
        self.solver = ca.nlpsol(name, "ipopt", dict(problem), opts)
        self.n_x = int(x.numel())
        self.n_g = int(g.numel())

    def solve(self, deadline: float | None = None, **args: Any) -> Solve:
        """Solve from ``x0`` with parameters ``p`` and bounds ``lbx``, ``ubx``, ``lbg``, ``ubg`` (CasADi's
        names); stops when ``deadline`` passes. Call with :attr:`lock` held when the solver is shared."""
        if expired(deadline):
            x0 = np.asarray(args.get("x0", np.zeros(self.n_x)), dtype=float).ravel()
            return Solve(x0, np.nan, DEADLINE_STOP, 0, 0.0)
        self._callback.deadline = deadline
        began = time.perf_counter()
        try:
            sol = self.solver(**args)
        finally:
            self._callback.deadline = None
        elapsed = time.perf_counter() - began
        stats = self.solver.stats()
        return Solve(
            np.asarray(sol["x"], dtype=float).ravel(),
            float(sol["f"]),
            str(stats.get("return_status", "unknown")),
            int(stats.get("iter_count", 0)),
            elapsed,
        )


@dataclass
class Run:
    """The statistics of several solves for one request (what :class:`SolverStats` reports)."""

    status: str = "not_run"
    iterations: int = 0
    elapsed: float = 0.0
    solves: list[Solve] = field(default_factory=list)

    def add(self, solve: Solve) -> Solve:
        """Count ``solve`` in; returns it."""
        self.status = solve.status
        self.iterations += solve.iterations
        self.elapsed += solve.elapsed
        self.solves.append(solve)
        return solve

    @property
    def stats(self) -> SolverStats:
        """The statistics as a plan result carries them."""
        return SolverStats("ipopt", self.status, self.iterations, self.elapsed)


def solve_stages(
    nlp: Nlp,
    run: Run,
    deadline: float | None,
    *,
    margin: float,
    start: Callable[[FloatArray | None], list[float]],
    params: Callable[[float, FloatArray | None], list[float]],
    refine: Callable[[FloatArray], Any] | None,
    epigraph: Callable[[list[float], list[float]], list[float]],
    accept: Callable[[FloatArray], bool],
    bounds: Mapping[str, Any],
    locked: Callable[[FloatArray, list[float]], None] | None = None,
    attempts: int = 2,
    coarse: Nlp | None = None,
) -> FloatArray:
    """The solve of every single-step NLP: the margin retry around the peak-grid refinement.

    Each attempt solves from ``start(previous optimum or None)`` with ``params(margin, None)`` (the
    uniform nodes), then, when ``refine`` is given, again from that optimum with
    ``params(margin, refine(optimum))`` (nodes moved onto its peaks); ``epigraph(x0, p)`` sets the
    epigraph variable's start. ``locked(z, p)`` runs with the solver's lock still held. An attempt
    that does not converge ends the loop; one whose optimum ``accept`` (the exact certificate) ends
    it too; otherwise the margin grows tenfold (+1e-3) and the next attempt starts. Returns the last
    optimum; ``run`` has the statistics and the last status.

    ``coarse`` (the same NLP built with :func:`coarse_options`) solves the uniform-node stage when
    ``refine`` is given: that stage only locates the peaks for the refined one, which converges to
    the full tolerance from it; a coarse solve that does not converge is redone with ``nlp``.
    """
    z: FloatArray | None = None
    for _attempt in range(attempts):
        x0 = start(z)
        p = params(margin, None)
        converged = True
        with nlp.lock:
            for stage in range(2 if refine is not None else 1):
                if stage == 1:
                    assert refine is not None and z is not None
                    p = params(margin, refine(z))
                    x0 = z.tolist()
                start_x = epigraph(x0, p)
                solve = None
                if stage == 0 and refine is not None and coarse is not None:
                    with coarse.lock:
                        solve = run.add(coarse.solve(deadline, x0=list(start_x), p=p, **bounds))
                    if not solve.converged and solve.status != DEADLINE_STOP:
                        solve = None
                if solve is None:
                    solve = run.add(nlp.solve(deadline, x0=start_x, p=p, **bounds))
                z = solve.x
                converged = solve.converged
                if not converged:
                    break
            assert z is not None
            if locked is not None:
                locked(z, p)
        if not converged or accept(z):
            break
        margin = 10.0 * margin + 1e-3
    assert z is not None
    return z


def plan_status(
    status: str, *, limited: bool, no_solution: PlanStatus = PlanStatus.NO_SINGLE_STEP_SOLUTION
) -> tuple[PlanStatus, str]:
    """The plan status and detail for IPOPT's return ``status`` (see the module docstring)."""
    if status in CONVERGED:
        return PlanStatus.OK, ""
    if status in TIME_LIMITS:
        return PlanStatus.SOLVER_TIMEOUT, f"IPOPT stopped at its time limit ({status})"
    if status == DEADLINE_STOP:
        return PlanStatus.SOLVER_TIMEOUT, "the request's deadline passed during the solve"
    if status == "Infeasible_Problem_Detected":
        return (PlanStatus.LIMITS_INFEASIBLE if limited else no_solution), f"IPOPT: {status}"
    return PlanStatus.SOLVER_FAILED, f"IPOPT gave up: {status}"


K = TypeVar("K", bound=Hashable)
N = TypeVar("N")

_cache: dict[Hashable, Any] = {}
_cache_lock = threading.Lock()
_builds: dict[str, int] = {}


def cached(kind: str, key: K, build: Callable[[K], N]) -> N:
    """The solver of ``kind`` for ``key``, built by ``build(key)`` on first use (once, even under
    threads) and kept for the life of the process."""
    with _cache_lock:
        full = (kind, key)
        nlp = _cache.get(full)
        if nlp is None:
            nlp = build(key)
            _cache[full] = nlp
            _builds[kind] = _builds.get(kind, 0) + 1
        return nlp


def solver_builds(kind: str | None = None) -> int:
    """How many solvers of ``kind`` (all kinds when None) were built in this process."""
    return sum(_builds.values()) if kind is None else _builds.get(kind, 0)
