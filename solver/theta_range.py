"""The exact single-step θ0_fin range: the ends of {θ0_fin : the exact b4 interval is non-empty}.

x(ω) = A(ω) b4 + B(ω) θ0_fin + C(ω) (docs/method.md fact 1), so the single steps that keep x in the band
[x_lo, x_hi] (±1, or the joint ranges' band: :attr:`SingleStepProblem.band`) form a convex set F of
(b4, θ0_fin), and its θ0_fin range is an interval. b4 enters u(ω) as b4 ω²(ω − h)² (zero value and
slope at both ends), so A = −ω(ω − h)(2ω − h)/α3 vanishes at ω = h/2: x(h/2) does not depend on b4,
and F lies in the strip x_lo <= B(h/2) θ0_fin + C(h/2) <= x_hi. Each end of the range is one of:

- a *strip* end: x touches a band edge at ω = h/2 with zero slope there (b4 from x'(h/2) = 0), when
  that step keeps the band (its exact extremes, :meth:`SingleStepProblem.certificate`);
- a *corner*: x touches x_hi at its interior local maximum and x_lo at its interior local minimum.
  G(b4, θ) = (x(ω_max) − x_hi, x(ω_min) − x_lo) = 0 is solved by Newton's method, whose Jacobian is
  exact: at a critical point x'(ω) = 0, so dG/d(b4, θ) = (A, B) there (envelope theorem). It starts
  from the middle of the exact b4 interval at the LP's (inner) end, a few steps away.

A corner is accepted only when the step keeps the band (exact extremes) and the KKT conditions of the
convex program "extremise θ0_fin over F" hold (multipliers >= 0 for the two touching constraints): then
it is the end, globally. Otherwise (singular or touching ends, a cubic with one critical point, no
convergence) the end is bisected on the non-emptiness of :meth:`SingleStepProblem.exact_b4_interval`.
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
#: Newton stops when its θ0_fin step is below this [rad]; bisection stops at this bracket width.
THETA_TOL = 1e-12
#: Newton iterations per corner before falling back to bisection.
MAX_NEWTON = 12
#: Bisection iterations at most (an inner end 1 rad away reaches THETA_TOL in about 40).
MAX_BISECT = 80


class EndKind(Enum):
    """How one end of the θ0_fin range was found."""

    STRIP = "strip"
    CORNER = "corner"
    BISECTION = "bisection"
    #: nothing exact was found (the LP's inner end was not feasible either): the LP's value is kept.
    LP = "lp"
    #: the end is the θ0_fin window's edge, which the exact b4 interval reaches.
    WINDOW = "window"


@dataclass(frozen=True)
class RangeEnd:
    """One end of the θ0_fin range: ``theta0_final`` [rad], a ``b4`` there (nan when unknown), how."""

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


class _Affine:
    """x(ω) = A(ω) b4 + B(ω) θ + C(ω) as three cubics in ω (highest power first), with the band."""

    def __init__(self, problem: SingleStepProblem) -> None:
        c = problem.path(0.0, 0.0).x_polynomial()
        self.a = tuple(float(v) for v in problem.path(1.0, 0.0).x_polynomial() - c)
        self.b = tuple(float(v) for v in problem.path(0.0, 1.0).x_polynomial() - c)
        self.c = tuple(float(v) for v in c)
        self.h = problem.h
        self.lo, self.hi = problem.band.lo, problem.band.hi

    def poly(self, b4: float, theta: float) -> tuple[float, ...]:
        """The cubic x(ω) of the step (b4, θ)."""
        return tuple(a * b4 + b * theta + c for a, b, c in zip(self.a, self.b, self.c, strict=True))

    def grad(self, omega: float) -> tuple[float, float]:
        """(A(ω), B(ω)): the gradient of x(ω) in (b4, θ)."""
        return _horner(self.a, omega), _horner(self.b, omega)

    def extrema(self, b4: float, theta: float) -> tuple[float, float] | None:
        """(ω of the local maximum, ω of the local minimum) of x, both strictly inside the segment."""
        p3, p2, p1, _ = self.poly(b4, theta)
        qa, qb, qc = 3.0 * p3, 2.0 * p2, p1
        disc = qb * qb - 4.0 * qa * qc
        if qa == 0.0 or not disc > 0.0:
            return None
        q = -0.5 * (qb + math.copysign(math.sqrt(disc), qb))
        roots = (q / qa, qc / q)
        lo, hi = min(0.0, self.h), max(0.0, self.h)
        if not all(lo < r < hi for r in roots):
            return None
        r_a, r_b = roots
        # x'' = 2 qa ω + qb: negative at the local maximum.
        return (r_a, r_b) if 2.0 * qa * r_a + qb < 0.0 else (r_b, r_a)


def _keeps_band(problem: SingleStepProblem, b4: float, theta: float) -> bool:
    """True when the exact extremes of x for the step (b4, θ) lie within the band (BAND_TOL)."""
    if not (math.isfinite(b4) and math.isfinite(theta)):
        return False
    cert = problem.certificate(b4, theta)
    return problem.band.contains(cert.x_min, BAND_TOL) and problem.band.contains(cert.x_max, BAND_TOL)


def _strip_end(problem: SingleStepProblem, aff: _Affine, direction: float) -> RangeEnd | None:
    """The strip's end on ``direction``'s side (+1: max θ), with its b4 (x'(h/2) = 0), or None when
    x(h/2) does not depend on θ0_fin."""
    mid = 0.5 * aff.h
    b_mid, c_mid = _horner(aff.b, mid), _horner(aff.c, mid)
    if b_mid == 0.0:
        return None
    theta = max(((aff.lo - c_mid) / b_mid, (aff.hi - c_mid) / b_mid), key=lambda t: direction * t)
    da, db, dc = (_horner(_derivative(p), mid) for p in (aff.a, aff.b, aff.c))
    if da == 0.0:
        return None
    return RangeEnd(theta, -(db * theta + dc) / da, EndKind.STRIP)


def _corner(aff: _Affine, b4: float, theta: float, direction: float) -> RangeEnd | None:
    """Newton on G(b4, θ) = 0 from (b4, θ); the corner if it converges and its KKT multipliers (for
    extremising θ on ``direction``'s side) are >= 0, else None."""
    for _ in range(MAX_NEWTON):
        ext = aff.extrema(b4, theta)
        if ext is None:
            return None
        w_max, w_min = ext
        x = aff.poly(b4, theta)
        g1 = _horner(x, w_max) - aff.hi
        g2 = _horner(x, w_min) - aff.lo
        (a1, b1), (a2, b2) = aff.grad(w_max), aff.grad(w_min)
        det = a1 * b2 - a2 * b1
        if det == 0.0 or not math.isfinite(det):
            return None
        step_b4 = (g1 * b2 - g2 * b1) / det
        step_theta = (a1 * g2 - a2 * g1) / det
        b4, theta = b4 - step_b4, theta - step_theta
        if abs(step_theta) <= THETA_TOL and abs(step_b4) <= THETA_TOL * max(1.0, abs(b4)):
            # KKT: direction·e_θ = λ1 ∇x(ω_max) − λ2 ∇x(ω_min), λ1, λ2 >= 0.
            lam1 = -direction * a2 / det
            lam2 = -direction * a1 / det
            if lam1 < 0.0 or lam2 < 0.0:
                return None
            return RangeEnd(theta, b4, EndKind.CORNER)
    return None


def _feasible(problem: SingleStepProblem, theta: float) -> bool:
    """True when some b4 keeps the band at θ0_fin = ``theta`` (the exact b4 interval is non-empty)."""
    return problem.exact_b4_interval(theta) is not None


def _bisect(problem: SingleStepProblem, inside: float, outside: float) -> float:
    """The end between a feasible ``inside`` and an infeasible ``outside`` θ0_fin, to THETA_TOL."""
    for _ in range(MAX_BISECT):
        if abs(outside - inside) <= THETA_TOL:
            break
        mid = 0.5 * (inside + outside)
        if _feasible(problem, mid):
            inside = mid
        else:
            outside = mid
    return inside


def _end(problem: SingleStepProblem, aff: _Affine, inner: float, direction: float) -> RangeEnd:
    """The exact end of the θ0_fin range on ``direction``'s side, from the LP's ``inner`` end."""
    strip = _strip_end(problem, aff, direction)
    if strip is not None and _keeps_band(problem, strip.b4, strip.theta0_final):
        return strip
    start = problem.exact_b4_interval(inner)
    if start is None:
        return RangeEnd(inner, math.nan, EndKind.LP)
    b4 = 0.5 * (start.lo + start.hi) if math.isfinite(start.lo + start.hi) else math.nan
    if math.isfinite(b4):
        corner = _corner(aff, b4, inner, direction)
        if corner is not None and _keeps_band(problem, corner.b4, corner.theta0_final):
            return corner
    # Bisection between the feasible inner end and a θ beyond the end: the strip's edge (F lies in the
    # strip), else steps doubling outward.
    outside = strip.theta0_final if strip is not None else inner + direction
    step = 1.0
    while _feasible(problem, outside) and step < 1e6:
        step *= 2.0
        outside = inner + direction * step
    return RangeEnd(_bisect(problem, inner, outside), math.nan, EndKind.BISECTION)


def theta0_range_ends(
    problem: SingleStepProblem, inner: Interval, window: Interval | None = None
) -> tuple[RangeEnd, RangeEnd]:
    """The exact ends (low, high) of the single-step θ0_fin range [rad], within ``window`` if given.

    ``inner`` is a range known to lie (nearly) inside, the LP's (its ends start Newton's method).
    Call for a problem with a non-empty range and no singular or degenerate end (the caller, the
    feasibility map, handles those first). A window edge is an end when the exact b4 interval there is
    non-empty (the LP's end on it).
    """
    aff = _Affine(problem)
    ends: list[RangeEnd] = []
    for direction, lp_end in ((-1.0, inner.lo), (1.0, inner.hi)):
        edge = None if window is None else (window.lo if direction < 0.0 else window.hi)
        if edge is not None and math.isfinite(edge) and abs(lp_end - edge) <= THETA_TOL * max(1.0, abs(edge)):
            if _feasible(problem, edge):
                ends.append(RangeEnd(edge, math.nan, EndKind.WINDOW))
                continue
        end = _end(problem, aff, lp_end, direction)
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
