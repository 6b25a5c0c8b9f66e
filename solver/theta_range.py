"""The exact single-step θ0_fin range (docs/method.md fact 9): the ends of {θ0_fin : the exact b4 interval
is non-empty}.

x(ω) = A(ω) b4 + B(ω) θ0_fin + C(ω) (docs/method.md fact 1). b4 enters u(ω) as b4 ω²(ω − h)² (zero
value and slope at both ends) and θ0_fin through a cubic Hermite term, so in t = ω − h/2, with e = h/2,
A ∝ t(t² − e²) is odd and B, C are quadratics: x(t) = β (t³ − e² t) + q2 t² + q1 t + q0 (β ∝ b4,
q2, q1, q0 affine in θ0_fin). x(0) = q0 does not depend on b4, so every step keeps the band [x_lo,
x_hi] (±1, or the joint ranges' band :attr:`SingleStepProblem.band`) only if x_lo <= q0 <= x_hi: the
range lies in that *strip*. Its ends are attained. At q0 = x_hi, choose β = q1/e² (so x'(0) = 0):
x(t) − x_hi = β t³ + q2 t². The endpoints lie in the band, x(±e) − x_hi = q2 e² ± β e³ <= 0, so
q2 e² <= −|β e³| <= 0 and q2 e² >= x_lo − x_hi (their mean). Then x(t) − x_hi = t² (β t + q2) <= 0 on
[−e, e] (|β t| <= |β e| <= −q2), and the other critical point t* = −2 q2/(3β), where x(t*) − x_hi =
q2 t*²/3, gives x(t*) > x_hi + q2 e²/3 >= x_hi − (x_hi − x_lo)/3 > x_lo when it lies inside
(|t*| < e): the step keeps the band. The same holds at q0 = x_lo. So the exact range is the strip, in
closed form:

    θ0_fin ∈ [x_lo − C(h/2), x_hi − C(h/2)] / B(h/2)  (ordered by the sign of B(h/2)),

and there the b4 interval is the single point b4 with x'(h/2) = 0. Each end is still checked with the
exact certificate (its extremes of x within the band); should that fail (rounding at endpoints on the
band's edge), the end is bisected on the non-emptiness of :meth:`SingleStepProblem.exact_b4_interval`
from the LP's inner end.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from solver.bounds import Interval
from solver.single_step import SingleStepProblem

__all__ = ["EndKind", "RangeEnd", "exact_theta0_range", "theta0_range_ends"]

#: A step keeps the band when its exact extremes of x lie within it by this much.
BAND_TOL = 1e-12
#: The bisection fallback stops at this bracket width [rad].
THETA_TOL = 1e-12
#: Bisection iterations at most (an inner end 1 rad away reaches THETA_TOL in about 40).
MAX_BISECT = 80


class EndKind(Enum):
    """How one end of the θ0_fin range was found."""

    #: the strip's edge, in closed form, confirmed by the exact certificate.
    STRIP = "strip"
    #: bisected on the exact b4 interval (the strip's step failed its certificate).
    BISECTION = "bisection"
    #: nothing exact was found (the LP's inner end was not feasible either): the LP's value is kept.
    LP = "lp"
    #: the θ0_fin window's edge, inside the exact range.
    WINDOW = "window"


@dataclass(frozen=True)
class RangeEnd:
    """One end of the θ0_fin range: ``theta0_final`` [rad], the ``b4`` of the one step there (nan when
    not known), and how it was found."""

    theta0_final: float
    b4: float
    kind: EndKind


def _horner(coefficients: tuple[float, ...], omega: float) -> float:
    """A polynomial (highest power first) at ω."""
    out = 0.0
    for c in coefficients:
        out = out * omega + c
    return out


def _derivative(coefficients: tuple[float, ...]) -> tuple[float, ...]:
    """The derivative of a polynomial (highest power first)."""
    n = len(coefficients) - 1
    return tuple((n - i) * c for i, c in enumerate(coefficients[:-1]))


def _strip_ends(problem: SingleStepProblem) -> tuple[RangeEnd, RangeEnd] | None:
    """The strip's ends (low, high θ0_fin), each with the b4 that makes x'(h/2) = 0; None when x(h/2)
    does not depend on θ0_fin or b4 leaves x'(h/2) alone (neither happens for a step with Δθ1 ≠ 0)."""
    c_poly = problem.path(0.0, 0.0).x_polynomial()
    polys = [
        tuple(float(v) for v in problem.path(1.0, 0.0).x_polynomial() - c_poly),
        tuple(float(v) for v in problem.path(0.0, 1.0).x_polynomial() - c_poly),
        tuple(float(v) for v in c_poly),
    ]
    mid = 0.5 * problem.h
    b_mid, c_mid = _horner(polys[1], mid), _horner(polys[2], mid)
    da, db, dc = (_horner(_derivative(p), mid) for p in polys)
    if b_mid == 0.0 or da == 0.0:
        return None
    t_a, t_b = sorted(((problem.band.lo - c_mid) / b_mid, (problem.band.hi - c_mid) / b_mid))
    return (
        RangeEnd(t_a, -(db * t_a + dc) / da, EndKind.STRIP),
        RangeEnd(t_b, -(db * t_b + dc) / da, EndKind.STRIP),
    )


def _keeps_band(problem: SingleStepProblem, end: RangeEnd) -> bool:
    """True when the exact extremes of x of the step at ``end`` lie within the band (BAND_TOL)."""
    if not (math.isfinite(end.b4) and math.isfinite(end.theta0_final)):
        return False
    cert = problem.certificate(end.b4, end.theta0_final)
    return problem.band.contains(cert.x_min, BAND_TOL) and problem.band.contains(cert.x_max, BAND_TOL)


def _feasible(problem: SingleStepProblem, theta: float) -> bool:
    """True when some b4 keeps the band at θ0_fin = ``theta`` (the exact b4 interval is non-empty)."""
    return problem.exact_b4_interval(theta) is not None


def _bisected(problem: SingleStepProblem, inner: float, beyond: float | None, direction: float) -> RangeEnd:
    """The end on ``direction``'s side, bisected from the feasible ``inner`` towards ``beyond`` (the
    strip's edge; or steps doubling outward), to THETA_TOL; the LP's ``inner`` if it is not feasible."""
    if not _feasible(problem, inner):
        return RangeEnd(inner, math.nan, EndKind.LP)
    outside = beyond if beyond is not None else inner + direction
    step = 1.0
    while _feasible(problem, outside) and step < 1e6:
        step *= 2.0
        outside = inner + direction * step
    for _ in range(MAX_BISECT):
        if abs(outside - inner) <= THETA_TOL:
            break
        mid = 0.5 * (inner + outside)
        if _feasible(problem, mid):
            inner = mid
        else:
            outside = mid
    return RangeEnd(inner, math.nan, EndKind.BISECTION)


def theta0_range_ends(
    problem: SingleStepProblem, inner: Interval, window: Interval | None = None
) -> tuple[RangeEnd, RangeEnd]:
    """The exact ends (low, high) of the single-step θ0_fin range [rad], within ``window`` if given.

    ``inner``: a range known to lie inside (the LP's), the start of the bisection fallback. Call for a
    step with no singular or degenerate end (the feasibility map handles those first).
    """
    strip = _strip_ends(problem)
    ends: list[RangeEnd] = []
    for i, (direction, lp_end) in enumerate(((-1.0, inner.lo), (1.0, inner.hi))):
        end = strip[i] if strip is not None else None
        if end is None or not _keeps_band(problem, end):
            end = _bisected(problem, lp_end, None if end is None else end.theta0_final, direction)
        edge = None if window is None else (window.lo, window.hi)[i]
        if edge is not None and direction * (end.theta0_final - edge) > 0.0:
            end = RangeEnd(edge, math.nan, EndKind.WINDOW)
        ends.append(end)
    return ends[0], ends[1]


def exact_theta0_range(
    problem: SingleStepProblem, inner: Interval, window: Interval | None = None
) -> Interval:
    """The exact single-step θ0_fin range [rad] (see :func:`theta0_range_ends`), within ``window``."""
    lo, hi = theta0_range_ends(problem, inner, window)
    return Interval(lo.theta0_final, hi.theta0_final)
