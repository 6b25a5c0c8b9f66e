"""Objectives as objects: each gives its NLP terms, its dense cost and its three-step time split.

A new objective is one new :class:`Criterion` (and its tests): the single-step NLPs of every family
take their objective and constraint terms from it, the families' outcome its dense cost, and the
three-step manoeuvre its time split and cost.

NLP terms are written in squared (epigraph) form: the peak objectives minimise P subject to
P >= (τj/refj)² at every node (the peak is √P); ``min_time`` to P >= (τj/τmax_j)² and
P >= (q̇j/q̇max_j)⁴, so that the shortest duration is T·P^¼ (docs/method.md fact 5: torques scale as
1/T², rates as 1/T). Limits enter as (τj/τmax_j)² <= 1 and (q̇j/q̇max_j)² <= 1.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

from solver.problem import Limits, Objective

__all__ = [
    "LIMIT_PENALTY",
    "Criterion",
    "NlpRefs",
    "StepPeaks",
    "bounded_split",
    "criterion",
    "least_durations",
    "penalised",
    "split_durations",
]


class StepPeaks(Protocol):
    """A step's figures at unit duration: peak |τ1|, |τ2| [N m], |q̇1|, |q̇2| [rad/s], ∫(τ1² + τ2²) dt."""

    @property
    def tau(self) -> tuple[float, float]: ...

    @property
    def rate(self) -> tuple[float, float]: ...

    @property
    def energy(self) -> float: ...


class _Peaks(Protocol):
    """What a dense cost needs of a trajectory (:class:`solver.segments.Trajectory`)."""

    @property
    def duration(self) -> float: ...

    def effort(self) -> float: ...

    def peaks(self) -> tuple[tuple[float, float], tuple[float, float]]: ...


@dataclass(frozen=True)
class NlpRefs:
    """The symbolic references of an NLP's torque and rate terms (named, not positional slots):
    ``torque_ref`` scales the peak objective, ``torque_limit`` and ``rate_limit`` are the limits
    (already tightened by the safety margin)."""

    torque_ref: tuple[Any, Any]
    torque_limit: tuple[Any, Any]
    rate_limit: tuple[Any, Any]


def split_durations(weights: Sequence[float], total: float) -> list[float]:
    """Durations summing to ``total`` with T_i ∝ √weight_i (equal shares if every weight is 0).

    With weight = the step's unit-duration peak, this minimises the largest peak (peaks scale as 1/T²);
    with weight = √(unit-duration ∫τ²), it minimises Σ E_i / T_i³."""
    roots = [math.sqrt(max(p, 0.0)) for p in weights]
    s = sum(roots)
    if s <= 0.0:
        return [total / len(roots)] * len(roots)
    return [total * r / s for r in roots]


def least_durations(stats: Sequence[StepPeaks], limits: Limits) -> list[float]:
    """The shortest duration [s] of each step that keeps the torque and rate ``limits`` (torques scale
    as 1/T², rates as 1/T; 0 for a step without limits)."""
    out = []
    for st in stats:
        t = 0.0
        if limits.torque is not None:
            t = max(t, *(math.sqrt(st.tau[j] / limits.torque[j]) for j in range(2)))
        if limits.joint_rate is not None:
            t = max(t, *(st.rate[j] / limits.joint_rate[j] for j in range(2)))
        out.append(t)
    return out


def bounded_split(weights: Sequence[float], total: float, least: Sequence[float]) -> list[float]:
    """:func:`split_durations` with every T_i >= ``least[i]``: a step whose share falls short gets its
    least, the others share the rest as before (water filling: for the least largest peak and for the
    least Σ E_i / T_i³ alike, the optimum under these bounds). Where the least durations add up to more
    than ``total`` (no split keeps the limits), the unbounded split; where no bound binds, the same."""
    least = [t * (1.0 + 1e-9) for t in least]  # a hair above, so that the split keeps the limits
    if sum(least) > total:
        return split_durations(weights, total)
    held = [False] * len(weights)
    while True:
        free = [i for i, h in enumerate(held) if not h]
        rest = total - sum(least[i] for i, h in enumerate(held) if h)
        shares = split_durations([weights[i] for i in free], rest)
        out = list(least)
        for i, share in zip(free, shares, strict=True):
            out[i] = share
        short = [i for i, share in zip(free, shares, strict=True) if share < least[i]]
        if not short:  # a share below its least leaves the others more, so this ends
            return out
        for i in short:
            held[i] = True


#: How many times a split that breaks the torque or rate limits costs more than it would: the cycles'
#: search (remainder and order, :mod:`solver.cycle_search`) prefers steps whose split keeps them.
LIMIT_PENALTY = 1e6


def penalised(cost: float, stats: Sequence[StepPeaks], durations: Sequence[float], limits: Limits) -> float:
    """``cost`` of steps flown in ``durations``, times :data:`LIMIT_PENALTY` (and their overrun) when a
    step is shorter than its least duration under the limits (:func:`least_durations`; 1e-7 relative)."""
    least = least_durations(stats, limits)
    over = max((lo / d - 1.0 for lo, d in zip(least, durations, strict=True) if d > 0.0), default=0.0)
    return cost if over <= 1e-7 else cost * LIMIT_PENALTY * (1.0 + over)


def _squares(values: Sequence[Any]) -> tuple[Any, Any]:
    return values[0] * values[0], values[1] * values[1]


class Criterion:
    """One objective. ``epigraph``: minimised through P (peak-type); otherwise by an integral."""

    objective: Objective = Objective.MIN_PEAK_TORQUE
    epigraph = True

    def peak_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, rate_limits: bool
    ) -> list[Any]:
        """The squared ratios P must bound at each node (empty for a non-epigraph objective)."""
        return self.squared_peak_terms(_squares(tau), _squares(rate), refs, rate_limits)

    def limit_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, torque_limits: bool, rate_limits: bool
    ) -> list[Any]:
        """Constraints (<= 0) for the limits at each node."""
        return self.squared_limit_terms(_squares(tau), _squares(rate), refs, torque_limits, rate_limits)

    def squared_peak_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, rate_limits: bool
    ) -> list[Any]:
        """:meth:`peak_terms` from the squares ``tau`` = (τ1², τ2²), ``rate`` = (q̇1², q̇2²) (which may
        be estimates of their peaks)."""
        return [tau[0] / refs.torque_ref[0] ** 2, tau[1] / refs.torque_ref[1] ** 2]

    def squared_limit_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, torque_limits: bool, rate_limits: bool
    ) -> list[Any]:
        """:meth:`limit_terms` from the squares ``tau`` = (τ1², τ2²), ``rate`` = (q̇1², q̇2²)."""
        g: list[Any] = []
        if torque_limits:
            g += [tau[0] / refs.torque_limit[0] ** 2 - 1.0, tau[1] / refs.torque_limit[1] ** 2 - 1.0]
        if rate_limits:
            g += [rate[0] / refs.rate_limit[0] ** 2 - 1.0, rate[1] / refs.rate_limit[1] ** 2 - 1.0]
        return g

    def integral_objective(self, integral: Callable[[], Any]) -> Any:
        """The NLP objective of a non-epigraph criterion from ``integral()`` (∫(τ1² + τ2²) dt)."""
        raise NotImplementedError

    def from_nlp(self, value: float, t_nlp: float, duration: float) -> float:
        """The NLP's objective value (solved at duration ``t_nlp``) in the request's units at
        ``duration``: the peak [in units of the reference] for the peak objective."""
        return math.sqrt(value) * (t_nlp / duration) ** 2

    def dense_cost(self, trajectory: _Peaks, limits: Limits) -> float:
        """The objective on the core's dense grid: the largest peak |τj|/refj (ref: the torque limit
        or 1 N m)."""
        (peak1, peak2), _ = trajectory.peaks()
        ref = limits.torque if limits.torque is not None else (1.0, 1.0)
        return max(peak1 / ref[0], peak2 / ref[1])

    def _unit_peak(self, st: StepPeaks, limits: Limits) -> float:
        ref = limits.torque if limits.torque is not None else (1.0, 1.0)
        return max(st.tau[0] / ref[0], st.tau[1] / ref[1])

    def split(self, stats: Sequence[StepPeaks], total: float, limits: Limits) -> list[float]:
        """Step durations summing to ``total``: T_i ∝ √P_i (the least largest peak), each at least its
        shortest under the limits where that can be (:func:`bounded_split`)."""
        weights = [self._unit_peak(st, limits) for st in stats]
        return bounded_split(weights, total, least_durations(stats, limits))

    def step_cost(self, stats: Sequence[StepPeaks], durations: Sequence[float], limits: Limits) -> float:
        """The objective of steps with unit-duration figures ``stats`` flown in ``durations``."""
        return float(
            max(self._unit_peak(st, limits) / d**2 for st, d in zip(stats, durations, strict=True) if d > 0)
        )


class _MinTorqueSquared(Criterion):
    objective = Objective.MIN_TORQUE_SQUARED
    epigraph = False

    def squared_peak_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, rate_limits: bool
    ) -> list[Any]:
        return []

    def integral_objective(self, integral: Callable[[], Any]) -> Any:
        return integral()

    def from_nlp(self, value: float, t_nlp: float, duration: float) -> float:
        """∫τ² dt scales as 1/T³."""
        return value * (t_nlp / duration) ** 3

    def dense_cost(self, trajectory: _Peaks, limits: Limits) -> float:
        """∫(τ1² + τ2²) dt [N² m² s] on the dense grid."""
        return trajectory.effort()

    def split(self, stats: Sequence[StepPeaks], total: float, limits: Limits) -> list[float]:
        """T_i ∝ E_i^¼ (the least Σ E_i / T_i³), each at least its shortest under the limits where that
        can be (:func:`bounded_split`)."""
        return bounded_split([st.energy**0.5 for st in stats], total, least_durations(stats, limits))

    def step_cost(self, stats: Sequence[StepPeaks], durations: Sequence[float], limits: Limits) -> float:
        return float(sum(st.energy / d**3 for st, d in zip(stats, durations, strict=True) if d > 0))


class _MinTime(Criterion):
    objective = Objective.MIN_TIME

    def squared_peak_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, rate_limits: bool
    ) -> list[Any]:
        terms = [tau[0] / refs.torque_limit[0] ** 2, tau[1] / refs.torque_limit[1] ** 2]
        if rate_limits:
            terms += [(rate[0] / refs.rate_limit[0] ** 2) ** 2, (rate[1] / refs.rate_limit[1] ** 2) ** 2]
        return terms

    def squared_limit_terms(
        self, tau: Sequence[Any], rate: Sequence[Any], refs: NlpRefs, torque_limits: bool, rate_limits: bool
    ) -> list[Any]:
        return []  # the limits are the epigraph's

    def from_nlp(self, value: float, t_nlp: float, duration: float) -> float:
        """The shortest duration T* = T·P^¼ [s]."""
        return float(t_nlp * value**0.25)

    def dense_cost(self, trajectory: _Peaks, limits: Limits) -> float:
        """The (shortest) duration [s]."""
        return trajectory.duration

    def split(self, stats: Sequence[StepPeaks], total: float, limits: Limits) -> list[float]:
        """Each step at its own shortest duration under the limits (``total`` is not used)."""
        assert limits.torque is not None
        out = least_durations(stats, limits)
        if sum(out) <= 0.0:
            return [total / len(out)] * len(out)
        return [max(t, 1e-9 * total) for t in out]

    def step_cost(self, stats: Sequence[StepPeaks], durations: Sequence[float], limits: Limits) -> float:
        return float(sum(durations))


class _FixedB4(Criterion):
    objective = Objective.FIXED_B4


_CRITERIA: dict[Objective, Criterion] = {
    c.objective: c for c in (Criterion(), _MinTorqueSquared(), _MinTime(), _FixedB4())
}


def criterion(objective: Objective) -> Criterion:
    """The :class:`Criterion` of ``objective`` (``fixed_b4`` is measured like ``min_peak_torque``)."""
    return _CRITERIA[objective]
