"""The steps a manoeuvre is made of, each a rest-to-rest quintic in time, and their sequence.

- :class:`QuarticSegment`: the paper's regular step (θ1 quintic, u quartic in θ1, q2 from the inverse
  transform on one branch σ).
- :class:`LockedElbowSegment`: q2 held at q2* while θ1 moves; θ0 = θ0_start + f1(cos q2*)(θ1 − θ1_start)
  (docs/method.md fact 6; the paper's example C and the middle step of a three-step manoeuvre).
- :class:`ElbowSegment`: θ1 held while q2 moves; θ0 follows fact 3 in closed form.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Protocol

import numpy as np
import numpy.typing as npt
from scipy.integrate import simpson

from solver.dynamics import arm_loads, elbow_rates
from solver.model import Coefficients
from solver.motion import Motion, motion_from_paths
from solver.polynomial import QuarticPath, quintic_in_time

__all__ = [
    "ElbowSegment",
    "LockedElbowSegment",
    "QuarticSegment",
    "Segment",
    "SegmentKind",
    "Trajectory",
    "lobe_tops",
    "peak_of",
    "q1_extent",
]

FloatArray = npt.NDArray[np.float64]

#: Instants per segment at which peak torques and rates are measured (each peak then refined by a
#: parabola through its three nearest samples, see :func:`peak_of`).
PEAK_GRID = 1001


class SegmentKind(Enum):
    """The kind of a step."""

    QUARTIC = "quartic"
    LOCKED_ELBOW = "locked_elbow"
    ELBOW = "elbow"
    POLYNOMIAL = "polynomial"
    COLLOCATION = "collocation"


class Segment(Protocol):
    """One rest-to-rest step of duration ``duration`` [s]."""

    @property
    def kind(self) -> SegmentKind: ...

    @property
    def duration(self) -> float: ...

    @property
    def q2_start(self) -> float: ...

    @property
    def q2_end(self) -> float: ...

    @property
    def theta0_end(self) -> float: ...

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t`` in [0, duration]."""
        ...


@dataclass(frozen=True)
class QuarticSegment:
    """The regular step: w = θ1 = w_in + h s(t/T), u = quartic(w), q2 = σ acos(x(w))."""

    k: Coefficients
    path: QuarticPath
    sigma: int
    duration: float
    theta0_end: float
    q2_start: float
    q2_end: float
    theta0_start: float

    @property
    def kind(self) -> SegmentKind:
        """:attr:`SegmentKind.QUARTIC`."""
        return SegmentKind.QUARTIC

    def _elbow(self, t: FloatArray) -> tuple[FloatArray, ...]:
        """(ω, ω̇, ω̈, cos q2, sin q2, q̇2, q̈2) at local instants ``t``."""
        p = self.path
        s, ds, dds = quintic_in_time(t, self.duration)
        omega, d_omega, dd_omega = p.h * s, p.h * ds, p.h * dds
        x, dx, ddx = p.x(omega)
        return omega, d_omega, dd_omega, *self._elbow_at(x, dx, ddx, d_omega, dd_omega)

    def _elbow_at(
        self, x: FloatArray, dx: FloatArray, ddx: FloatArray, d_omega: FloatArray, dd_omega: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(cos q2, sin q2, q̇2, q̈2) from x, dx/dω, d²x/dω² and ω's rates."""
        c2 = np.clip(x, -1.0, 1.0)
        s2 = self.sigma * np.sqrt(np.maximum(0.0, 1.0 - c2 * c2))
        d_q2, dd_q2 = elbow_rates(c2, dx, ddx, s2, d_omega, dd_omega)
        return c2, s2, d_q2, dd_q2

    def loads(self, t: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """τ1, τ2 [N m] and q̇1, q̇2 [rad/s] at local instants ``t``, without the rest of the motion (the
        active-set NLP's dense checks, solver.step_slots)."""
        _, d_omega, dd_omega, c2, s2, d_q2, dd_q2 = self._elbow(t)
        _, tau1, tau2, d_q1 = arm_loads(self.k, c2, s2, d_omega, dd_omega, d_q2, dd_q2)
        return tau1, tau2, d_q1, d_q2

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t``; needs |x| < 1 at every instant (see the certificate)."""
        k, p = self.k, self.path
        omega, d_omega, dd_omega, c2, s2, d_q2, dd_q2 = self._elbow(t)
        q2 = self.sigma * np.arccos(c2)
        theta1 = p.w_in + omega
        # θ0 = (u − α2 θ2 − α3 sin q2)/α0, written relative to the start so that no large terms cancel.
        du = p.u(omega) - p.shifted[4]
        theta0 = (
            self.theta0_start
            + (du - k.alpha2 * (omega + q2 - self.q2_start) - k.alpha3 * (s2 - math.sin(self.q2_start)))
            / k.alpha0
        )
        return motion_from_paths(
            k,
            np.asarray(t, dtype=float),
            theta0,
            (theta1, d_omega, dd_omega),
            (q2, d_q2, dd_q2),
            c2,
            s2,
        )


@dataclass(frozen=True)
class LockedElbowSegment:
    """q2 ≡ ``q2_star`` while θ1 moves from ``theta1_start`` by ``delta_theta1``."""

    k: Coefficients
    theta0_start: float
    theta1_start: float
    delta_theta1: float
    q2_star: float
    duration: float

    @property
    def kind(self) -> SegmentKind:
        """:attr:`SegmentKind.LOCKED_ELBOW`."""
        return SegmentKind.LOCKED_ELBOW

    @property
    def q2_start(self) -> float:
        """q2 at the start (= q2*)."""
        return self.q2_star

    @property
    def q2_end(self) -> float:
        """q2 at the end (= q2*)."""
        return self.q2_star

    @property
    def theta0_end(self) -> float:
        """θ0 at the end: θ0_start + f1(cos q2*) Δθ1."""
        return self.theta0_start + self.k.f1(math.cos(self.q2_star)) * self.delta_theta1

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t``."""
        s, ds, dds = quintic_in_time(t, self.duration)
        ones = np.ones_like(s)
        zeros = np.zeros_like(s)
        theta1 = self.theta1_start + self.delta_theta1 * s
        theta0 = self.theta0_start + self.k.f1(math.cos(self.q2_star)) * self.delta_theta1 * s
        return motion_from_paths(
            self.k,
            np.asarray(t, dtype=float),
            theta0,
            (theta1, self.delta_theta1 * ds, self.delta_theta1 * dds),
            (self.q2_star * ones, zeros, zeros),
            math.cos(self.q2_star) * ones,
            math.sin(self.q2_star) * ones,
        )


@dataclass(frozen=True)
class ElbowSegment:
    """θ1 ≡ ``theta1`` while q2 moves from ``q2_start`` to ``q2_end`` (no wrapping)."""

    k: Coefficients
    theta0_start: float
    theta1: float
    q2_start: float
    q2_end: float
    duration: float

    @property
    def kind(self) -> SegmentKind:
        """:attr:`SegmentKind.ELBOW`."""
        return SegmentKind.ELBOW

    @property
    def theta0_end(self) -> float:
        """θ0 at the end: θ0_start + Δθ02 (docs/method.md fact 3)."""
        return self.theta0_start + self.k.delta_theta02(self.q2_start, self.q2_end)

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t``."""
        k = self.k
        s, ds, dds = quintic_in_time(t, self.duration)
        dq = self.q2_end - self.q2_start
        q2 = self.q2_start + dq * s
        c2, s2 = np.cos(q2), np.sin(q2)
        theta0 = (
            self.theta0_start
            - (k.alpha2 * (q2 - self.q2_start) + k.alpha3 * (s2 - math.sin(self.q2_start))) / k.alpha0
        )
        zeros = np.zeros_like(s)
        return motion_from_paths(
            k,
            np.asarray(t, dtype=float),
            theta0,
            (self.theta1 * np.ones_like(s), zeros, zeros),
            (q2, dq * ds, dq * dds),
            c2,
            s2,
        )


@dataclass(frozen=True)
class Trajectory:
    """Segments played one after another from t = 0; ``duration`` is the sum of theirs."""

    segments: tuple[Segment, ...]

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(seg.duration for seg in self.segments))

    @property
    def starts(self) -> tuple[float, ...]:
        """Start time of each segment [s]."""
        out, t = [], 0.0
        for seg in self.segments:
            out.append(t)
            t += seg.duration
        return tuple(out)

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at global instants ``t``; an instant on a boundary between two segments is taken
        from the later one (both give the same state: each step starts and ends at rest)."""
        t = np.asarray(t, dtype=float)
        if t.size == 0:
            return self.segments[0].evaluate(t)
        starts = self.starts
        parts: list[Motion] = []
        order = np.argsort(t, kind="stable")
        ts = t[order]
        edges = [*starts[1:], math.inf]
        lo = 0
        for seg, t0, t1 in zip(self.segments, starts, edges, strict=True):
            hi = int(np.searchsorted(ts, t1, side="left")) if math.isfinite(t1) else ts.size
            if hi > lo:
                m = seg.evaluate(ts[lo:hi] - t0)
                parts.append(_shift(m, t0))
            lo = hi
        joined = Motion.concatenate(parts)
        inverse = np.empty_like(order)
        inverse[order] = np.arange(order.size)
        return Motion(**{name: getattr(joined, name)[inverse] for name in joined.__dataclass_fields__})

    def sample(self, n: int) -> Motion:
        """The motion at ``n`` evenly spaced instants from 0 to the total duration."""
        return self.evaluate(np.linspace(0.0, self.duration, n))

    def effort(self) -> float:
        """∫ (τ1² + τ2²) dt over the whole motion [N² m² s] (Simpson on a dense grid per segment)."""
        total = 0.0
        for seg in self.segments:
            m = seg.evaluate(np.linspace(0.0, seg.duration, PEAK_GRID))
            total += float(simpson(m.tau1**2 + m.tau2**2, x=m.t))
        return total

    def shortest_duration(
        self, torque: tuple[float, float] | None, joint_rate: tuple[float, float] | None
    ) -> float:
        """The shortest duration [s] of this path under |τ_j| <= torque_j and |q̇_j| <= joint_rate_j.

        The path does not depend on the duration (docs/method.md fact 5): torques scale as 1/T², rates as
        1/T, so T* = T·max_j(√(peak τ_j / τmax_j), peak q̇_j / q̇max_j). Returns the current duration if
        no limit is given or the path does not move.
        """
        peak_tau, peak_rate = self.peaks()
        factor = 0.0
        if torque is not None:
            factor = max(factor, *(math.sqrt(peak_tau[j] / torque[j]) for j in range(2)))
        if joint_rate is not None:
            factor = max(factor, *(peak_rate[j] / joint_rate[j] for j in range(2)))
        return self.duration * factor if factor > 0.0 else self.duration

    def peaks(self) -> tuple[tuple[float, float], tuple[float, float]]:
        """(peak |τ1|, |τ2|) [N m] and (peak |q̇1|, |q̇2|) [rad/s] on a dense grid of each segment."""
        from solver.spikes import PEAK_FIELDS, near_singular_peaks  # it imports this module

        tau, rate = [0.0, 0.0], [0.0, 0.0]
        for seg in self.segments:
            m = seg.evaluate(np.linspace(0.0, seg.duration, PEAK_GRID))
            samples = [np.abs(getattr(m, name)) for name in PEAK_FIELDS]
            lobes = [lobe_tops(a) for a in samples]  # the grid's parabola tops, found once
            grid_peaks = [_peak(a, lobe[1]) for a, lobe in zip(samples, lobes, strict=True)]
            p = near_singular_peaks(seg, m, grid_peaks, lobes)
            tau = [max(tau[0], p[0]), max(tau[1], p[1])]
            rate = [max(rate[0], p[2]), max(rate[1], p[3])]
        return (tau[0], tau[1]), (rate[0], rate[1])


def peak_of(samples: FloatArray) -> float:
    """max |f| of a smooth f sampled on a uniform grid: the largest sample, or the top of the parabola
    through an interior local maximum and its neighbours where higher (error O(h⁴) instead of O(h²)).
    Every local maximum is refined, not only the largest sample's: optima equalise their peaks, and the
    lobe with the largest sample need not have the highest top."""
    a = np.abs(np.asarray(samples, dtype=float))
    return _peak(a, lobe_tops(a)[1])


def lobe_tops(a: FloatArray) -> tuple[npt.NDArray[np.intp], FloatArray]:
    """The interior local maxima of the samples ``a`` (at least their neighbours, strictly concave
    there): their indices, and the tops of the parabolas through each and its two neighbours."""
    if a.size < 3:
        return np.zeros(0, dtype=np.intp), np.zeros(0)
    y0, y1, y2 = a[:-2], a[1:-1], a[2:]
    curvature = y0 - 2.0 * y1 + y2
    j = np.flatnonzero((y1 >= y0) & (y1 >= y2) & (curvature < 0.0))
    d = (y0 - y2)[j]
    return j + 1, y1[j] - d * d / (8.0 * curvature[j])


def _peak(a: FloatArray, tops: FloatArray) -> float:
    """The largest of the samples ``a`` and of their lobes' parabola ``tops``."""
    top = float(np.max(a)) if a.size else 0.0
    return max(top, float(np.max(tops))) if tops.size else top
    y0, y1, y2 = a[:-2], a[1:-1], a[2:]
    curvature = y0 - 2.0 * y1 + y2
    lobe = (y1 >= y0) & (y1 >= y2) & (curvature < 0.0)
    if np.any(lobe):
        d, c = (y0 - y2)[lobe], curvature[lobe]
        top = max(top, float(np.max(y1[lobe] - d * d / (8.0 * c))))
    return top


def q1_extent(seg: Segment) -> tuple[float, float]:
    """(min, max) of the shoulder angle q1 = θ1 − θ0 over a step [rad]: exact for the locked-elbow step
    (q1 affine in θ1) and the elbow step (θ1 held; θ0 = θ0_in + F(q2) − F(q2_in) has its interior
    extremes where f2(cos q2) = 0, cos q2 = −α2/α3, docs/method.md fact 3); other steps are sampled at
    :data:`PEAK_GRID` instants."""
    if isinstance(seg, LockedElbowSegment):
        a = seg.theta1_start - seg.theta0_start
        b = seg.theta1_start + seg.delta_theta1 - seg.theta0_end
        return min(a, b), max(a, b)
    if isinstance(seg, ElbowSegment):
        k = seg.k
        lo_q, hi_q = sorted((seg.q2_start, seg.q2_end))
        qs = [seg.q2_start, seg.q2_end]
        if k.alpha3 > 0.0 and abs(k.alpha2) <= k.alpha3:
            turn = math.acos(-k.alpha2 / k.alpha3)
            qs += [q for q in (turn, -turn) if lo_q < q < hi_q]
        values = [seg.theta1 - seg.theta0_start - k.delta_theta02(seg.q2_start, q) for q in qs]
        return min(values), max(values)
    m = seg.evaluate(np.linspace(0.0, seg.duration, PEAK_GRID))
    return float(np.min(m.q1)), float(np.max(m.q1))


def _shift(m: Motion, t0: float) -> Motion:
    return Motion(**{**{n: getattr(m, n) for n in m.__dataclass_fields__}, "t": m.t + t0})
