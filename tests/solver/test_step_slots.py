"""The active-set NLP of the paper family (solver/step_slots.py, solver/slot_rows.py).

References: a parabola's vertex (docs/method.md fact 10), and for plans the test's own search of the
exact b4 interval, each b4 measured by the core (``Trajectory.peaks``, the grid the plan reports its
peaks on): 400 values across the interval, then a bounded scalar search around the best of them.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import solver
from solver import JointConfig, Limits, Method, Objective, SingleStepProblem, resolve_endpoints
from solver.segments import Trajectory
from solver.slot_rows import PER_CURVE, REACH, peak_squares, slot_count
from tests.paper_cases import TABLE1
from tests.solver.step_requests import random_steps

DURATION = 10.0


def _rows(peak_at: float, slots: list[float], own: list[float]) -> np.ndarray:
    """The rows of τ1 (a signal whose square is the parabola 9 − 50 (t − peak_at)²) at ``slots``."""
    t = ca.SX.sym("t", slot_count(False))
    flags = ca.SX.sym("own", 2 * PER_CURVE)

    def signals(nodes: ca.SX) -> list[ca.SX]:
        square = 9.0 - 50.0 * (nodes - peak_at) ** 2
        return [ca.sqrt(square), ca.sqrt(square), nodes * 0.0, nodes * 0.0]

    rows = ca.Function("rows", [t, flags], [peak_squares(signals, t, flags, rates=False)[0]])
    padded = slots + [0.5] * (slot_count(False) - len(slots))
    flags_in = own + [0.0] * (2 * PER_CURVE - len(own))
    return np.asarray(rows(padded, flags_in), dtype=float).ravel()


def test_a_peak_row_is_the_parabolas_vertex() -> None:
    # slots 0.01 and 0.03 from the peak (inside REACH): the vertex, 9 (the saturation changes an offset
    # of REACH/4 by 2e-6 of itself, the row by 1e-8 here)
    assert 0.03 < REACH
    rows = _rows(0.4, [0.39, 0.43, 0.6, 0.8], [1.0, 1.0, 0.0, 0.0])
    assert rows[0] == pytest.approx(9.0, abs=1e-7)
    assert rows[1] == pytest.approx(9.0, abs=2e-3)
    # a slot it does not own keeps the plain value, a lower bound
    assert rows[2] == pytest.approx(9.0 - 50.0 * 0.2**2, abs=1e-12)
    # far from the peak the vertex saturates at REACH: below the peak, above the plain value
    far = _rows(0.4, [0.55], [1.0])[0]
    assert 9.0 - 50.0 * 0.15**2 < far < 9.0


def _scan_best(start: JointConfig, goal: JointConfig, limits: Limits | None = None) -> float:
    """The least dense peak |τ| [N m] (or, with torque limits, the shortest duration [s]) over the exact
    b4 interval: 400 values, then a bounded search around the best."""
    s, g = resolve_endpoints(TABLE1, start, goal)
    prob = SingleStepProblem(TABLE1, s, g)
    interval = prob.exact_b4_interval(g.theta0)
    assert interval is not None

    def cost(b4: float) -> float:
        traj = Trajectory((prob.segment(float(b4), g.theta0, DURATION),))
        if limits is not None and limits.torque is not None:
            return traj.shortest_duration(limits.torque, None)
        tau, _ = traj.peaks()
        return max(tau)

    pad = 1e-6 * (interval.hi - interval.lo)
    b4s = np.linspace(interval.lo + pad, interval.hi - pad, 400)
    costs = np.array([cost(b4) for b4 in b4s])
    i = int(np.argmin(costs))
    lo, hi = b4s[max(i - 1, 0)], b4s[min(i + 1, b4s.size - 1)]
    found = minimize_scalar(cost, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9 * (hi - lo)})
    return min(float(costs[i]), float(found.fun))


#: A request on which the grid NLP stopped 0.13% above the optimum (4.2637 N m, the optimum 4.2583 N m):
#: its peaks move far along the b4 interval (found by tests/solver/test_optimise_limits.py's case).
MOVING_PEAKS = (
    JointConfig(
        math.radians(23.451079661922787), math.radians(94.22966039081696), math.radians(-59.094557557018526)
    ),
    JointConfig(
        math.radians(14.353113617031772), math.radians(106.63943529967818), math.radians(-8.606472755450328)
    ),
)


@pytest.mark.parametrize(
    "case", [MOVING_PEAKS, *random_steps(8, seed=11)], ids=lambda c: f"{c[1].theta0:.4f}"
)
def test_min_peak_torque_reaches_the_searched_optimum(case: tuple[JointConfig, JointConfig]) -> None:
    result = solver.plan(*case, duration=DURATION, method=Method.SINGLE_STEP)
    assert result.success and result.plan is not None, result.message
    peak = max(result.plan.peak_torque)
    best = _scan_best(*case)
    assert peak <= best * (1.0 + 2e-5), (peak, best)


@pytest.mark.parametrize("case", random_steps(4, seed=12), ids=lambda c: f"{c[1].theta0:.4f}")
def test_min_time_reaches_the_searched_optimum(case: tuple[JointConfig, JointConfig]) -> None:
    limits = Limits(torque=(5.0, 2.0))
    result = solver.plan(*case, objective=Objective.MIN_TIME, limits=limits, method=Method.SINGLE_STEP)
    assert result.success and result.plan is not None, result.message
    best = _scan_best(*case, limits=limits)
    assert result.plan.duration <= best * (1.0 + 2e-5), (result.plan.duration, best)
