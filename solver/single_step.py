"""One smooth step (paper section 2): the quintic w(t) and the quartic u(w) for given b4 and θ0_fin.

:class:`SingleStepProblem` holds the endpoints and exposes the affine map (b4, θ0_fin) → x(w)
(docs/method.md fact 1) that the feasibility map and the optimiser build on; it builds the plan of a
step with given b4 and θ0_fin (the paper's mode, :func:`solver.planner.plan_single_step`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from solver.bounds import BOUND_TOL, BaseRotationBounds, Interval
from solver.certificate import BAND_TOL, SINGULAR_TOL, Certificate, certify
from solver.joint_limits import XBand, x_band, x_range_margins
from solver.kinematics import JointConfig
from solver.model import System
from solver.polynomial import QuarticPath
from solver.result import Method, Plan, PlanResult, PlanStatus
from solver.segments import LockedElbowSegment, QuarticSegment, Segment, Trajectory
from solver.transform import u_of, v_of_x

if TYPE_CHECKING:
    from solver.problem import Limits

__all__ = ["SingleStepProblem", "band_names"]

FloatArray = npt.NDArray[np.float64]

#: |Δθ1| below this [rad] means θ1 does not move.
ROTATION_TOL = 1e-12
#: An end of the segment whose x = cos q2 is this close to an end of the band sits on it (a spare
#: candidate costs nothing: only a switch inside the feasible interval would, and there is none).
SIDE_TOL = 1e-9


def exact_cos_range(q2_a: float, q2_b: float) -> tuple[float, float]:
    """min and max of cos q2 as q2 moves monotonically from ``q2_a`` to ``q2_b`` (|q2| <= π)."""
    lo_q, hi_q = min(q2_a, q2_b), max(q2_a, q2_b)
    c_max = 1.0 if lo_q <= 0.0 <= hi_q else max(math.cos(q2_a), math.cos(q2_b))
    c_min = -1.0 if (lo_q <= -math.pi or hi_q >= math.pi) else min(math.cos(q2_a), math.cos(q2_b))
    return c_min, c_max


def band_names(system: System, limits: Limits) -> str:
    """The limits that narrow the band of x, by name: the q2 range and/or the keep-out radius."""
    d = math.degrees
    names = []
    if limits.q2 is not None:
        names.append(f"the q2 range [{d(limits.q2[0]):.6g}°, {d(limits.q2[1]):.6g}°]")
    if limits.keep_out_radius is not None and (
        limits.q2 is None or x_band(system, replace(limits, q2=None)).lo > x_band(system, limits).lo - 1e-15
    ):
        names.append(f"the keep-out radius {limits.keep_out_radius:.6g} m")
    return " and ".join(names) if names else "the joint ranges"


@dataclass(frozen=True)
class StructuralCheck:
    """Whether one smooth step can join the endpoints at all, before b4 and θ0_fin are chosen."""

    status: PlanStatus
    detail: str

    @property
    def ok(self) -> bool:
        """True if nothing structural prevents a single step."""
        return self.status is PlanStatus.OK


class SingleStepProblem:
    """A single step between fixed (θ1, q2) endpoints; b4 and θ0_fin are the free parameters.

    ``start`` and ``goal`` are joint-form endpoints as returned by
    :func:`~solver.kinematics.resolve_endpoints`; the goal's θ0 is not used. ``band`` is the range of
    x = cos q2 the joint ranges and the keep-out disc allow (:func:`~solver.joint_limits.x_band`; by
    default that of ``limits``, whose q2 range and keep-out radius also name what a refusal breaks).
    """

    def __init__(
        self,
        system: System,
        start: JointConfig,
        goal: JointConfig,
        band: XBand | None = None,
        limits: Limits | None = None,
    ) -> None:
        self.system = system
        self.limits = limits
        if band is None:
            band = x_band(system, limits) if limits is not None else XBand()
        self.band = band
        self.k = system.coefficients
        self.start = start
        self.goal = goal
        self.q2_in = start.theta2 - start.theta1
        self.q2_fin = goal.theta2 - goal.theta1
        self.h = goal.theta1 - start.theta1
        self.sigma = -1 if (self.q2_in < 0.0 or self.q2_fin < 0.0) else 1
        k = self.k
        self.u_in = u_of(k, start.theta0, start.theta2, math.sin(self.q2_in))
        self.v_in = v_of_x(k, math.cos(self.q2_in))
        self.v_fin = v_of_x(k, math.cos(self.q2_fin))
        #: u_fin without its α0 θ0_fin term.
        self.u_fin_rest = k.alpha2 * goal.theta2 + k.alpha3 * math.sin(self.q2_fin)
        c_in, c_fin = math.cos(self.q2_in), math.cos(self.q2_fin)
        self.singular_start = abs(c_in) >= 1.0 - SINGULAR_TOL
        self.singular_end = abs(c_fin) >= 1.0 - SINGULAR_TOL
        self.degenerate = self.singular_start and self.singular_end and abs(self.q2_fin - self.q2_in) <= 1e-9

    @property
    def locked_theta0_final(self) -> float:
        """For a degenerate step (q2 held at 0 or π): the only reachable θ0_fin."""
        return self.start.theta0 + self.k.f1(math.cos(self.q2_in)) * self.h

    def structure(self) -> StructuralCheck:
        """Refuse endpoint pairs no single step joins: θ1 fixed, or q2 changing sign."""
        if abs(self.h) <= ROTATION_TOL:
            return StructuralCheck(PlanStatus.NO_ARM_ROTATION, f"Δθ1 = {math.degrees(self.h):.3g}°")
        if self.q2_in * self.q2_fin < 0.0:
            return StructuralCheck(
                PlanStatus.ELBOW_SIGN_CHANGE,
                f"q2 goes from {math.degrees(self.q2_in):.6g}° to {math.degrees(self.q2_fin):.6g}°",
            )
        return StructuralCheck(PlanStatus.OK, "")

    def path(self, b4: float, theta0_final: float) -> QuarticPath:
        """The quartic u(w) with leading coefficient ``b4`` that ends at ``theta0_final``."""
        u_fin = self.k.alpha0 * theta0_final + self.u_fin_rest
        return QuarticPath.through(
            self.k, self.start.theta1, self.goal.theta1, self.u_in, u_fin, self.v_in, self.v_fin, b4
        )

    def x_affine(self, omega: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(A, B, C) with x(ω) = A b4 + B θ0_fin + C at ω = w − w_in (docs/method.md fact 1)."""
        omega = np.asarray(omega, dtype=float)
        base = np.asarray(self.path(0.0, 0.0).x_only(omega), dtype=float)
        a = np.asarray(self.path(1.0, 0.0).x_only(omega), dtype=float) - base
        b = np.asarray(self.path(0.0, 1.0).x_only(omega), dtype=float) - base
        return a, b, base

    def tangency_b4s(self, theta0_final: float, band: XBand | None = None) -> list[float]:
        """The b4 at which x touches an end of the band (``band``, else the problem's; ±1 without
        ranges) with zero slope inside the segment, sorted (see :meth:`exact_b4_interval`): the only
        values where the certificate can switch. An end of the segment where x sits on an end of the
        band strictly inside (−1, 1) switches where its slope vanishes, which is the same formula at
        that end (docs/method.md fact 8)."""
        band = self.band if band is None else band
        p0 = self.path(0.0, theta0_final).x_polynomial()
        a = self.path(1.0, theta0_final).x_polynomial() - p0
        da, dc = np.polyder(a), np.polyder(p0)
        span_lo, span_hi = min(0.0, self.h), max(0.0, self.h)
        tiny = 1e-9 * max(1.0, abs(self.h))
        out: list[float] = []
        for side in (band.hi, band.lo):
            if abs(side) < 1.0:
                for w in (0.0, self.h):  # x(w) is cos q2 there whatever b4 (fact 1)
                    if abs(_horner(p0, w) - side) <= SIDE_TOL and (slope := _horner(da, w)) != 0.0:
                        out.append(-_horner(dc, w) / slope)
            shifted = p0.copy()
            shifted[-1] -= side
            # A C' − A' (C − x_e), degree <= 5 (A, C cubics), highest power first
            poly = np.convolve(a, dc) - np.convolve(da, shifted)
            nonzero = np.flatnonzero(poly)
            if nonzero.size == 0 or nonzero[0] == poly.size - 1:
                continue
            roots = np.roots(poly[nonzero[0] :])
            real = roots.real[(np.abs(roots.imag) <= tiny) & (roots.real > span_lo) & (roots.real < span_hi)]
            slopes = np.polyval(da, real)
            keep = slopes != 0.0
            out += (-np.polyval(dc, real[keep]) / slopes[keep]).tolist()
        return sorted(out)

    def ends_on_band(self, band: XBand | None = None) -> bool:
        """True when x = cos q2 at the start or the goal lies on an end of ``band`` (else the
        problem's) strictly inside (−1, 1), within SIDE_TOL."""
        band = self.band if band is None else band
        ends = (math.cos(self.q2_in), math.cos(self.q2_fin))
        return any(abs(side) < 1.0 and abs(x - side) <= SIDE_TOL for side in (band.lo, band.hi) for x in ends)

    def exact_b4_interval(
        self, theta0_final: float, inside: float | None = None, band: XBand | None = None
    ) -> Interval | None:
        """The exact interval of b4 whose steps to ``theta0_final`` keep |x| < 1 and x in the band
        (``band``, else the problem's; around ``inside`` if given), or None if there is none.

        x(ω) = A(ω) b4 + C(ω) with cubics A, C. Moving b4 away from a feasible value, x first leaves the
        band [x_lo, x_hi] ([−1, 1] without ranges) where it touches an end of it at an interior ω with
        zero slope: A b4 + C = x_e and A' b4 + C' = 0, so b4 = −C'/A' at a real root ω of
        A C' − A' (C − x_e) = 0 (degree <= 5; docs/method.md facts 1, 8). The interval (convex, by
        fact 1) lies between such values; the midpoints between consecutive ones are tried with the exact
        certificate, and the feasible pieces next to each other joined (a candidate may fall inside the
        interval: an end of the segment on an end of the band makes ω = 0 or h a double root).

        With ``inside`` feasible and no end of the segment on an end of the band, no candidate lies
        inside the interval (max x − x_hi and x_lo − min x are convex in b4 and negative at ``inside``:
        a tangency inside would make one of them zero there), so the interval runs between the
        nearest candidates on either side of ``inside``, with no further certificate.
        """
        band = self.band if band is None else band
        cands = sorted(set(self.tangency_b4s(theta0_final, band)))

        def feasible(b4: float) -> bool:
            if band is self.band:
                return self.certificate(b4, theta0_final).satisfied
            return certify(self.path(b4, theta0_final), band).satisfied

        if inside is not None and not feasible(inside):
            return None
        if inside is not None and not self.ends_on_band(band):
            lo = max((c for c in cands if c < inside), default=-math.inf)
            hi = min((c for c in cands if c > inside), default=math.inf)
            return Interval(lo, hi)
        # piece j lies between cands[j] and cands[j + 1]; piece −1 and the last are unbounded
        ok = [feasible(0.5 * (lo + hi)) for lo, hi in itertools.pairwise(cands)]
        if inside is None:
            if not any(ok):
                return None
            first = last = ok.index(True)
        else:
            first = last = sum(1 for c in cands if c < inside) - 1
        while 0 <= first - 1 < len(ok) and ok[first - 1]:
            first -= 1
        while 0 <= last + 1 < len(ok) and ok[last + 1]:
            last += 1
        lo = cands[first] if first >= 0 else -math.inf
        hi = cands[last + 1] if last + 1 < len(cands) else math.inf
        return Interval(lo, hi)

    def certificate(self, b4: float, theta0_final: float) -> Certificate:
        """The exact certificate of the step (b4, θ0_fin); exact x ≡ ±1 for the locked degenerate step."""
        if self.is_locked(b4, theta0_final):
            c = math.cos(self.q2_in)
            return Certificate(c, c, self.start.theta1, self.start.theta1, True, True, 0.0)
        return certify(self.path(b4, theta0_final), self.band)

    def band_detail(self, cert: Certificate) -> str:
        """Which joint range or keep-out disc a step with |x| < 1 but x outside the band breaks, and by
        how much (q2 in degrees, the keep-out in metres)."""
        limits = self.limits
        if limits is not None:
            # the interior range is what breaks the band (the ends are the validated endpoints)
            broken = x_range_margins(self.system, limits, cert.x_min, cert.x_max).broken(limits)
            if broken:
                return broken
        return (
            f"x = cos q2 ranges over [{cert.x_min:.6g}, {cert.x_max:.6g}], {cert.band_excess:.6g} beyond "
            f"the band [{self.band.lo:.6g}, {self.band.hi:.6g}] the joint ranges allow"
        )

    def is_locked(self, b4: float, theta0_final: float) -> bool:
        """True for the degenerate step q2 ≡ 0 or π: b4 = 0 and θ0_fin at the one value it reaches."""
        return (
            self.degenerate and abs(b4) <= 1e-12 and abs(theta0_final - self.locked_theta0_final) <= BOUND_TOL
        )

    def segment(self, b4: float, theta0_final: float, duration: float) -> Segment:
        """The step as an evaluable segment (call only when the certificate is satisfied)."""
        if self.is_locked(b4, theta0_final):
            return LockedElbowSegment(
                self.k, self.start.theta0, self.start.theta1, self.h, self.q2_in, duration
            )
        return QuarticSegment(
            self.k,
            self.path(b4, theta0_final),
            self.sigma,
            duration,
            theta0_final,
            self.q2_in,
            self.q2_fin,
            theta0_start=self.start.theta0,
        )

    def classify(self, b4: float, theta0_final: float) -> tuple[PlanStatus, str, Certificate]:
        """Status of the step (b4, θ0_fin): OK, or why it cannot be flown, with its certificate."""
        cert = self.certificate(b4, theta0_final)
        if (
            not cert.satisfied
            and cert.band_excess > BAND_TOL
            and certify(self.path(b4, theta0_final)).satisfied
        ):
            # |x| < 1 holds: the joint ranges or the keep-out disc are what the step breaks
            return PlanStatus.LIMITS_INFEASIBLE, self.band_detail(cert), cert
        if not cert.satisfied:
            where = cert.w_at_max if abs(cert.x_max) >= abs(cert.x_min) else cert.w_at_min
            return (
                PlanStatus.RESTRICTION_VIOLATED,
                f"x ranges over [{cert.x_min:.6g}, {cert.x_max:.6g}]; |x| exceeds 1 near "
                f"θ1 = {math.degrees(where):.6g}°",
                cert,
            )
        if not self.is_locked(b4, theta0_final) and (self.singular_start or self.singular_end):
            which = "start" if self.singular_start else "goal"
            return PlanStatus.SINGULAR_ENDPOINT, f"q2 is singular (0 or π) at the {which}", cert
        return PlanStatus.OK, "", cert

    def build(
        self, b4: float, theta0_final: float, duration: float, samples: int, bounds: BaseRotationBounds
    ) -> PlanResult:
        """Plan the step (b4, θ0_fin) over ``duration`` and sample it at ``samples`` instants."""
        status, detail, cert = self.classify(b4, theta0_final)
        if status is not PlanStatus.OK:
            return PlanResult(status, f"{status.message}: {detail}", bounds, certificate=cert)
        segment = self.segment(b4, theta0_final, duration)
        trajectory = Trajectory((segment,))
        peak_torque, peak_rate = trajectory.peaks()
        coefficients = (
            (0.0, 0.0, 0.0, -self.v_in, self.u_in - (-self.v_in) * self.start.theta1)
            if isinstance(segment, LockedElbowSegment)
            else self.path(b4, theta0_final).absolute()
        )
        goal = JointConfig(theta0_final, self.goal.theta1, self.goal.theta2)
        plan = Plan(
            method=Method.SINGLE_STEP,
            start=self.start,
            goal=goal,
            trajectory=trajectory,
            samples=trajectory.sample(samples),
            certificate=cert,
            peak_torque=peak_torque,
            peak_joint_rate=peak_rate,
            b4=float(b4),
            coefficients=tuple(float(c) for c in coefficients),
        )
        return PlanResult(PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert)


def _horner(coeffs: np.ndarray[Any, Any], w: float) -> float:
    """The polynomial ``coeffs`` (highest power first) at the scalar ``w``, in the order of operations
    of :func:`numpy.polyval` (the same float), without its array overhead."""
    y = 0.0
    for c in coeffs.tolist():
        y = y * w + c
    return y
