"""The search behind a multi-cycle manoeuvre: the remainder sweep, the order of each cycle's sweeps and,
under a shoulder range, the sweep size (docs/method.md facts 7 and 8).

For a count n and a sweep S the manoeuvre is n − 1 cycles of sweep S, one of a remainder r and the
final approach; r and the order (forward first or back first) are chosen on the objective. q1 = θ1 − θ0
moves by (1 − f1(cos q2))·Δ during a sweep of θ1 by Δ (f1 < 0: more than Δ), so a q1 range bounds the
sweep. When the best manoeuvre breaks it, the search prefers a remainder or an order that keeps it, then
smaller sweeps S' (more cycles, the least count for S' each time), and returns the first that keeps it,
or the one that misses it least (the planner then refuses, naming q1). Nothing here runs a solver.
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize_scalar

from solver.cycle_bounds import CycleCapacity, least_cycles
from solver.joint_limits import LIMIT_TOL
from solver.objectives import criterion, penalised
from solver.problem import Limits, Objective
from solver.segments import PEAK_GRID, LockedElbowSegment, Segment, peak_of
from solver.three_step import StepStats, q1_excess

FloatArray = npt.NDArray[np.float64]

__all__ = ["SEARCH_GRID", "Choice", "SearchSpec", "best_choice", "minimise", "split_breaks", "step_stats"]

#: Instants per step while searching the remainder sweep (peaks refined by a parabola, error O(h⁴)); the
#: chosen manoeuvre's durations use :data:`~solver.segments.PEAK_GRID`.
SEARCH_GRID = 201
#: Fractions of ``max_sweep`` tried, in order, when full sweeps break the q1 range.
Q1_SWEEP_FRACTIONS = (0.75, 0.5, 0.35, 0.25, 0.15, 0.1)
#: Remainders scanned for one that keeps the q1 range when the cheapest does not.
Q1_REMAINDER_SCAN = 9

#: Builds the steps of the manoeuvre with the given cycle sweeps [rad] and order (forward first?); None
#: when the final approach cannot absorb what the cycles leave.
Builder = Callable[[Sequence[float], bool], Sequence[Segment] | None]


def simpson_weights(n: int) -> FloatArray:
    """Composite Simpson weights on n (odd) evenly spaced instants of [0, 1]."""
    w = np.ones(n)
    w[1:-1:2], w[2:-1:2] = 4.0, 2.0
    return w / (3.0 * (n - 1))


def step_stats(seg: Segment, cache: dict[tuple[object, ...], StepStats], grid: int = PEAK_GRID) -> StepStats:
    """Peaks and ∫τ² of a unit-duration step on ``grid`` (odd) instants. They do not depend on θ0, so
    steps that differ only there share one entry; a sweep with q2 held at 0 or ±π (sin q2 = 0) has
    torques and rates proportional to its sweep Δ (and ∫τ² to Δ²), so all such share the unit one."""
    delta = float(getattr(seg, "delta_theta1", 0.0))
    scale = 1.0
    if isinstance(seg, LockedElbowSegment) and abs(math.sin(seg.q2_star)) <= 1e-15 and delta != 0.0:
        scale, delta = abs(delta), math.copysign(1.0, delta)
        seg = dataclasses.replace(seg, delta_theta1=delta)
    key = (type(seg).__name__, seg.q2_start, seg.q2_end, delta, grid)
    if key not in cache:
        m = seg.evaluate(np.linspace(0.0, seg.duration, grid))
        energy = float(np.dot(simpson_weights(grid), m.tau1**2 + m.tau2**2)) * seg.duration
        cache[key] = StepStats((peak_of(m.tau1), peak_of(m.tau2)), (peak_of(m.d_q1), peak_of(m.d_q2)), energy)
    st = cache[key]
    if scale == 1.0:
        return st
    return StepStats(
        (st.tau[0] * scale, st.tau[1] * scale), (st.rate[0] * scale, st.rate[1] * scale), st.energy * scale**2
    )


def minimise(cost: Callable[[float], float], lo: float, hi: float) -> float:
    """The argmin of ``cost`` on [lo, hi]: the best of a coarse grid, then a bounded search around it."""
    if hi - lo <= 1e-9:
        return 0.5 * (lo + hi)
    grid = np.linspace(lo, hi, 7)
    values = [float(cost(float(x))) for x in grid]
    i = int(np.argmin(values))
    a, b = float(grid[max(0, i - 1)]), float(grid[min(grid.size - 1, i + 1)])
    res = minimize_scalar(cost, bounds=(a, b), method="bounded", options={"xatol": 1e-3 * (hi - lo)})
    return float(res.x) if float(res.fun) < values[i] else float(grid[i])


@dataclass(frozen=True)
class Choice:
    """A searched manoeuvre: ``count`` cycles, all but the last of ``sweep`` [rad], the last of
    ``remainder`` [rad], each forward first (``plus_first``) or back first; ``miss`` [rad] how far q1
    leaves its range (0 within :data:`~solver.joint_limits.LIMIT_TOL`) and ``cost`` the objective."""

    miss: float
    cost: float
    remainder: float
    plus_first: bool
    count: int
    sweep: float

    @property
    def sweeps(self) -> list[float]:
        """The cycles' sweeps [rad]."""
        return [*([self.sweep] * (self.count - 1)), self.remainder] if self.count > 0 else []


@dataclass(frozen=True)
class SearchSpec:
    """What the search needs besides the builder: the cycles' capacity, the path-dependent rotation
    ``excess`` and the arm's ``delta_theta1`` [rad], the objective, limits and duration, the most
    cycles a plan may hold; ``penalise``: price out the splits that break the torque or rate limits
    (:func:`~solver.objectives.penalised`; the search again where the plain one's choice breaks them)."""

    cap: CycleCapacity
    excess: float
    delta_theta1: float
    objective: Objective
    limits: Limits
    duration: float
    max_count: int
    penalise: bool = False


def best_choice(
    build: Builder, spec: SearchSpec, count: int, cache: dict[tuple[object, ...], StepStats]
) -> Choice:
    """The best manoeuvre of ``count`` cycles of full sweeps ``spec.cap.max_sweep``; with a q1 range that
    it breaks, the first of the smaller sweeps (:data:`Q1_SWEEP_FRACTIONS`) that keeps it, or the one
    that misses it least."""
    best = _best_for(build, spec, count, spec.cap.max_sweep, cache)
    if spec.limits.q1 is None or best.miss == 0.0 or count == 0:
        return best
    for fraction in Q1_SWEEP_FRACTIONS:
        sweep = spec.cap.max_sweep * fraction
        cap = dataclasses.replace(spec.cap, per_cycle=spec.cap.gain * sweep)
        n = least_cycles(cap, spec.excess, spec.delta_theta1)
        if n is None or n > spec.max_count:
            break
        cand = _best_for(build, spec, n, sweep, cache)
        if cand.miss < best.miss:
            best = cand
        if best.miss == 0.0:
            break
    return best


def _best_for(
    build: Builder, spec: SearchSpec, count: int, sweep: float, cache: dict[tuple[object, ...], StepStats]
) -> Choice:
    """The best remainder and order for ``count`` cycles with full sweeps ``sweep`` [rad]. With a q1
    range, :data:`Q1_REMAINDER_SCAN` remainders are first checked for q1 alone (exact and cheap, no
    peaks): when none keeps it, the objective is not searched and the least miss is returned."""
    rule = criterion(spec.objective)
    q1 = spec.limits.q1

    def miss_of(remainder: float, plus_first: bool) -> float:
        steps = build(Choice(0.0, 0.0, remainder, plus_first, count, sweep).sweeps, plus_first)
        if steps is None:
            return math.inf
        miss = q1_excess(steps, q1)
        return miss if miss > LIMIT_TOL else 0.0

    def score(remainder: float, plus_first: bool) -> tuple[float, float]:
        steps = build(Choice(0.0, 0.0, remainder, plus_first, count, sweep).sweeps, plus_first)
        if steps is None:
            return (math.inf, math.inf)
        miss = q1_excess(steps, q1)
        stats = [step_stats(s, cache, SEARCH_GRID) for s in steps]
        durations = rule.split(stats, spec.duration, spec.limits)
        cost = rule.step_cost(stats, durations, spec.limits)
        cost = penalised(cost, stats, durations, spec.limits) if spec.penalise else cost
        return (miss if miss > LIMIT_TOL else 0.0, cost)

    best: Choice | None = None
    for plus_first in (True, False) if count > 0 else (True,):
        remainder, lo, hi = 0.0, 0.0, 0.0
        if count > 0:
            cap = spec.cap
            width = cap.half_width * abs(spec.delta_theta1)
            base = sweep * (count - 1)
            lo = max(0.0, (abs(spec.excess) - width) / cap.gain - base)
            hi = min(sweep, (abs(spec.excess) + width) / cap.gain - base)
        scan = (
            [float(r) for r in np.linspace(lo, hi, Q1_REMAINDER_SCAN)] if q1 is not None and hi > lo else []
        )
        misses = [miss_of(r, plus_first) for r in scan]
        if scan and min(misses) > 0.0:  # no remainder keeps q1: the least miss, the objective unsearched
            i = int(np.argmin(misses))
            value, remainder = (misses[i], math.inf), scan[i]
        else:
            if count > 0:
                remainder = minimise(functools.partial(_cost_of, score, plus_first), lo, hi)
            value = score(remainder, plus_first)
            if value[0] > 0.0:  # the cheapest breaks q1: the cheapest scanned remainder that keeps it
                for r, m in zip(scan, misses, strict=True):
                    if m == 0.0 and (other := score(r, plus_first)) < value:
                        value, remainder = other, r
        if best is None or value < (best.miss, best.cost):
            best = Choice(value[0], value[1], remainder, plus_first, count, sweep)
    assert best is not None
    return best


Score = Callable[[float, bool], tuple[float, float]]


def _cost_of(score: Score, plus_first: bool, remainder: float) -> float:
    return score(remainder, plus_first)[1]


def split_breaks(
    build: Builder, choice: Choice, spec: SearchSpec, cache: dict[tuple[object, ...], StepStats]
) -> bool:
    """Whether the time split of ``choice``'s steps breaks the torque or rate limits (some step shorter
    than its least duration under them)."""
    steps = build(choice.sweeps, choice.plus_first)
    if steps is None:
        return False
    rule = criterion(spec.objective)
    stats = [step_stats(s, cache, SEARCH_GRID) for s in steps]
    durations = rule.split(stats, spec.duration, spec.limits)
    cost = rule.step_cost(stats, durations, spec.limits)
    return penalised(cost, stats, durations, spec.limits) != cost
