"""The feasibility map of single steps as linear programs (docs/method.md facts 1, 8).

For each w, x(w) is affine in (b4, θ0_fin), so on a w grid the single steps that keep x within
[x_lo + m, x_hi − m] (the band of the joint ranges, [−1, 1] without them, and a margin m) form a
polygon. Linear programs over it (cvxpy, Clarabel) give the reachable θ0_fin range, the feasible b4
interval for a fixed θ0_fin and a robust interior point (the Chebyshev centre). Each LP is built once
per grid size with cvxpy Parameters (DPP) and re-solved per request.
"""

from __future__ import annotations

import math
import threading
from enum import Enum

import cvxpy as cp
import numpy as np
import numpy.typing as npt

from solver.bounds import Interval
from solver.problem import AttitudeWindow
from solver.single_step import SingleStepProblem

__all__ = ["LPStatus", "PolygonMap", "polygon_map"]

FloatArray = npt.NDArray[np.float64]

#: Finite stand-in [rad] for an unbounded θ0_fin window inside the LPs (Parameters must be finite).
_THETA_BIG = 1e4


class LPStatus(Enum):
    """Outcome of one feasibility LP."""

    OPTIMAL = "optimal"
    EMPTY = "empty"
    SOLVER_ERROR = "solver_error"


class PolygonMap:
    """LPs over the polygon {(b4, θ0_fin): x_lo + m <= A_j b4 + B_j θ + C_j <= x_hi − m, lo <= θ <= hi}
    ([x_lo, x_hi] the problem's band, [−1, 1] without ranges; docs/method.md fact 8).

    Variables are scaled (β = b4·sA, ϑ = θ·sB) so that the constraint rows are of order one. The
    questions asked of the polygon are independent blocks of one LP (a separable objective), so that a
    request costs one solve: ``window_lp`` gives min θ, max θ and the Chebyshev centre; ``fixed_lp``
    adds, for the goal's θ0_fin, min b4, max b4 and the centre of that interval (on the grid: the
    reports use the exact interval of :meth:`SingleStepProblem.exact_b4_interval`, and the tests check
    the two against each other). Not thread-safe by itself: :func:`polygon_map` hands each thread its
    own instance.
    """

    def __init__(self, grid: int) -> None:
        self.grid = grid
        # Two Parameters (fewer value assignments per request): the rows, and the θ window.
        # rows: A, B (scaled), x_hi − m − C, x_lo + m − C, the same minus B θ_fix, ‖(A, B)‖, |A|.
        self.rows = cp.Parameter((8, grid))
        self.window = cp.Parameter(2)
        a, b, upper, lower = self.rows[0], self.rows[1], self.rows[2], self.rows[3]
        upper_fixed, lower_fixed, norm, abs_a = self.rows[4], self.rows[5], self.rows[6], self.rows[7]
        t_lo, t_hi = self.window[0], self.window[1]
        self.beta = cp.Variable(6)
        self.theta = cp.Variable(3)
        self.radius = cp.Variable(2)
        beta, theta, radius = self.beta, self.theta, self.radius
        window_cons: list[cp.Constraint] = [radius >= 0.0]
        for i in range(3):  # blocks 0, 1: min / max θ; block 2: Chebyshev centre of the polygon
            x = cp.multiply(a, beta[i]) + cp.multiply(b, theta[i])
            pad = cp.multiply(norm, radius[0]) if i == 2 else 0.0
            r = radius[0] if i == 2 else 0.0
            window_cons += [x + pad <= upper, x - pad >= lower, theta[i] + r <= t_hi, theta[i] - r >= t_lo]
        fixed_cons: list[cp.Constraint] = []
        for i in range(3, 6):  # blocks 3, 4: min / max b4 at θ_fix; block 5: centre of that interval
            x = cp.multiply(a, beta[i])
            pad = cp.multiply(abs_a, radius[1]) if i == 5 else 0.0
            fixed_cons += [x + pad <= upper_fixed, x - pad >= lower_fixed]
        self.window_lp = cp.Problem(cp.Minimize(theta[0] - theta[1] - radius[0]), window_cons)
        self.fixed_lp = cp.Problem(
            cp.Minimize(theta[0] - theta[1] - radius[0] + beta[3] - beta[4] - radius[1]),
            window_cons + fixed_cons,
        )
        self.scale_a = 1.0
        self.scale_b = 1.0
        self.theta_fix = 0.0
        self.solver = "CLARABEL"

    def load(self, problem: SingleStepProblem, margin: float, window: AttitudeWindow) -> None:
        """Set the Parameters for ``problem``: θ0_fin within ``window``; θ_fix is the goal's θ0."""
        n = self.grid
        omega = problem.h * np.arange(1, n + 1) / (n + 1)
        a, b, c = problem.x_affine(omega)
        band = problem.band
        # the margin is capped by half the ends' distance to the band ([−1, 1] without ranges): x there
        # is cos q2 of the endpoints whatever (b4, θ0_fin) (docs/method.md facts 1, 8)
        ends = [math.cos(problem.q2_in), math.cos(problem.q2_fin)]
        room = min(min(band.hi - e, e - band.lo) for e in ends)
        m = max(0.0, min(margin, 0.5 * room))
        self.scale_a = float(np.max(np.abs(a))) or 1.0
        self.scale_b = float(np.max(np.abs(b))) or 1.0
        an, bn = a / self.scale_a, b / self.scale_b
        self.theta_fix = problem.goal.theta0
        fix = b * self.theta_fix
        self.rows.value = np.vstack(
            (
                an,
                bn,
                band.hi - m - c,
                band.lo + m - c,
                band.hi - m - c - fix,
                band.lo + m - c - fix,
                np.hypot(an, bn),
                np.abs(an),
            )
        )
        lo, hi = max(window.lo, -_THETA_BIG), min(window.hi, _THETA_BIG)
        self.window.value = np.array([lo * self.scale_b, hi * self.scale_b])

    def solve(self, fixed: bool) -> LPStatus:
        """Solve the window or the fixed LP; an empty polygon or a solver failure is a status."""
        problem = self.fixed_lp if fixed else self.window_lp
        try:
            value = problem.solve(solver=self.solver)
        except cp.error.SolverError:
            return LPStatus.SOLVER_ERROR
        if problem.status in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return LPStatus.EMPTY
        if problem.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or value is None:
            return LPStatus.SOLVER_ERROR
        return LPStatus.OPTIMAL

    def theta_range(self) -> Interval:
        """min and max θ0_fin over the polygon [rad] (after a successful solve)."""
        t = np.asarray(self.theta.value, dtype=float) / self.scale_b
        return Interval(float(t[0]), float(t[1]))

    def b4_range(self) -> Interval:
        """min and max b4 at θ_fix (after a successful fixed solve)."""
        b = np.asarray(self.beta.value, dtype=float) / self.scale_a
        return Interval(float(b[3]), float(b[4]))

    def centre(self, fixed: bool) -> tuple[float, float]:
        """(b4, θ0_fin) of the Chebyshev centre (scaled variables); at θ_fix when ``fixed``."""
        b = np.asarray(self.beta.value, dtype=float) / self.scale_a
        if fixed:
            return float(b[5]), self.theta_fix
        return float(b[2]), float(np.asarray(self.theta.value)[2]) / self.scale_b


_local = threading.local()


def polygon_map(grid: int) -> PolygonMap:
    """This thread's :class:`PolygonMap` for ``grid`` points (built once per thread and grid size)."""
    cache: dict[int, PolygonMap] | None = getattr(_local, "maps", None)
    if cache is None:
        cache = {}
        _local.maps = cache
    if grid not in cache:
        cache[grid] = PolygonMap(grid)
    return cache[grid]
