"""One member of a richer family (:class:`FamilyPath`), its exact certificate, its segment and warm
starts. See :mod:`solver.families`."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from numpy.polynomial import polynomial as npoly

from solver.certificate import Certificate
from solver.errors import InputError
from solver.families.algebra import (
    FamilyShape,
    derivative,
    horner,
    np_root,
    profile,
    rate_basis,
    real_roots_in,
    s_coefficients,
    u_coefficients,
)
from solver.model import Coefficients
from solver.motion import Motion, motion_from_paths
from solver.segments import SegmentKind
from solver.single_step import SingleStepProblem
from solver.transform import theta0_of_u, x_of_v

FloatArray = npt.NDArray[np.float64]

# --------------------------------------------------------------------------------------------------
# One member of a family, its exact certificate and its segment


@dataclass(frozen=True)
class FamilyCertificate:
    """The exact range of x = cos q2 over the range of w a step visits.

    ``w_min``, ``w_max`` [rad]: the visited range of w = θ1 (from the real roots of w'(t)), reached at
    ``t_at_w_min``, ``t_at_w_max`` (as fractions τ = t/T); ``monotonic``: w(t) never turns back.
    ``x_min``, ``x_max`` and where they occur (``w_at_min``, ``w_at_max``) [rad]; ``margin`` = 1 − max|x|;
    ``satisfied``: |x| < 1 over the whole visited range (a smooth q2 exists along the motion).
    """

    x_min: float
    x_max: float
    w_at_min: float
    w_at_max: float
    w_min: float
    w_max: float
    tau_at_w_min: float
    tau_at_w_max: float
    monotonic: bool
    exact: bool
    satisfied: bool
    margin: float

    def as_certificate(self) -> Certificate:
        """The same range as a :class:`~solver.certificate.Certificate` (what a plan carries)."""
        return Certificate(
            x_min=self.x_min,
            x_max=self.x_max,
            w_at_min=self.w_at_min,
            w_at_max=self.w_at_max,
            exact=self.exact,
            satisfied=self.satisfied,
            margin=self.margin,
        )


@dataclass(frozen=True)
class FamilyPath:
    """One member: U(ξ) (``u_coefficients``, ascending in ξ) and s(τ) (``s_coefficients``, ascending
    in τ), with ``u_free`` = (a_j) and ``w_free`` = (c_j) the free coefficients that define them.

    w = ``w_in`` + ``h`` s(τ) [rad]; ``sigma`` is the elbow branch (q2 = σ acos x).
    """

    k: Coefficients
    shape: FamilyShape
    w_in: float
    h: float
    sigma: int
    u_free: tuple[float, ...]
    w_free: tuple[float, ...]
    u_coefficients: tuple[float, ...]
    s_coefficients: tuple[float, ...]

    @classmethod
    def of(
        cls,
        problem: SingleStepProblem,
        shape: FamilyShape,
        u_free: Sequence[float] | FloatArray,
        w_free: Sequence[float] | FloatArray,
        theta0_final: float,
    ) -> FamilyPath:
        """The member of ``shape`` with free coefficients ``u_free``, ``w_free`` ending at θ0_fin."""
        if len(u_free) != shape.u_free or len(w_free) != shape.w_extra:
            raise InputError(
                "coefficients",
                (len(u_free), len(w_free)),
                f"family (n={shape.u_degree}, k={shape.w_extra}) needs {shape.u_free} u- and "
                f"{shape.w_extra} w-coefficients",
            )
        k, h = problem.k, problem.h
        u_fin = k.alpha0 * theta0_final + problem.u_fin_rest
        ends = (problem.u_in, -h * problem.v_in, u_fin, -h * problem.v_fin)
        a = tuple(float(v) for v in u_free)
        c = tuple(float(v) for v in w_free)
        return cls(
            k,
            shape,
            problem.start.theta1,
            h,
            problem.sigma,
            a,
            c,
            tuple(float(v) for v in u_coefficients(shape.u_degree, ends, a)),
            tuple(float(v) for v in s_coefficients(shape.w_extra, c)),
        )

    def u(self, xi: Any) -> Any:
        """u at ξ = (w − w_in)/h."""
        return horner(self.u_coefficients, xi)

    def x(self, xi: Any) -> Any:
        """x = (v − α1)/(2 α3) = cos q2 at ξ (v = −du/dw)."""
        return x_of_v(self.k, -horner(derivative(self.u_coefficients), xi) / self.h)

    def s(self, tau: Any) -> Any:
        """s(τ), so that w = w_in + h s(t/T)."""
        return horner(self.s_coefficients, tau)

    def visited(self) -> tuple[float, float, float, float]:
        """(s_min, s_max, τ at s_min, τ at s_max) over τ ∈ [0, 1], exact from the roots of r(τ),
        s'(τ) = τ²(1 − τ)² r(τ)."""
        return self._visited(self._rate_roots())

    def _visited(self, roots: FloatArray) -> tuple[float, float, float, float]:
        taus = np.concatenate(([0.0, 1.0], roots))
        values = np.asarray(self.s(taus), dtype=float)
        i_lo, i_hi = int(np.argmin(values)), int(np.argmax(values))
        return float(values[i_lo]), float(values[i_hi]), float(taus[i_lo]), float(taus[i_hi])

    def _reduced_rate(self) -> FloatArray:
        """Ascending coefficients of r(τ) = 30 + 3(1 − 2τ) p(τ) + τ(1 − τ) p'(τ), p = Σ c_j (2τ − 1)^j,
        so that s'(τ) = τ²(1 − τ)² r(τ)."""
        k = self.shape.w_extra
        r = np.zeros(k + 1)
        r[0] = 30.0
        if k:
            r += np.asarray(self.w_free, dtype=float) @ rate_basis(k)
        return r

    def _rate_roots(self) -> FloatArray:
        return real_roots_in(self._reduced_rate(), 0.0, 1.0)

    def monotonic(self) -> bool:
        """True when w(t) never turns back (r(τ) >= 0 on (0, 1), checked between its real roots)."""
        return self._monotonic(self._rate_roots())

    def _monotonic(self, roots: FloatArray) -> bool:
        knots = np.unique(np.concatenate(([0.0, 1.0], roots)))
        mids = 0.5 * (knots[1:] + knots[:-1])
        return bool(np.all(horner(self._reduced_rate().tolist(), mids) >= 0.0))

    def certify(self) -> FamilyCertificate:
        """The exact certificate: extrema of x over the visited range of ξ (see the module docstring)."""
        roots = self._rate_roots()
        s_lo, s_hi, tau_lo, tau_hi = self._visited(roots)
        ddu = np.asarray(derivative(derivative(self.u_coefficients)), dtype=float)
        xis = np.concatenate(([s_lo, s_hi, 0.0, 1.0], real_roots_in(ddu, s_lo, s_hi)))
        xs = np.asarray(self.x(xis), dtype=float)
        finite = bool(np.all(np.isfinite(xs)))
        i_min, i_max = int(np.argmin(xs)), int(np.argmax(xs))
        worst = float(np.max(np.abs(xs))) if finite else math.inf
        w_lo, w_hi = sorted((self.w_in + self.h * s_lo, self.w_in + self.h * s_hi))
        tau_w_lo, tau_w_hi = (tau_lo, tau_hi) if self.h > 0.0 else (tau_hi, tau_lo)
        return FamilyCertificate(
            x_min=float(xs[i_min]),
            x_max=float(xs[i_max]),
            w_at_min=self.w_in + self.h * float(xis[i_min]),
            w_at_max=self.w_in + self.h * float(xis[i_max]),
            w_min=w_lo,
            w_max=w_hi,
            tau_at_w_min=tau_w_lo,
            tau_at_w_max=tau_w_hi,
            monotonic=self._monotonic(roots),
            exact=True,
            satisfied=finite and worst < 1.0,
            margin=1.0 - worst,
        )

    def absolute_u(self) -> tuple[float, ...]:
        """Coefficients of u(w), highest power first, in absolute w [rad] (like the paper's
        [b4, b3, b2, b1, b0] for n = 4)."""
        shift = npoly.Polynomial([-self.w_in / self.h, 1.0 / self.h])
        composed = npoly.Polynomial(self.u_coefficients)(shift)
        coef = np.zeros(self.shape.u_degree + 1)
        coef[: composed.coef.size] = composed.coef
        return tuple(float(v) for v in coef[::-1])

    def absolute_w(self, duration: float) -> tuple[float, ...]:
        """Coefficients of w(t) = w_in + h s(t/T), highest power first, t in seconds."""
        scaled = np.array([c / duration**i for i, c in enumerate(self.s_coefficients)]) * self.h
        scaled[0] += self.w_in
        return tuple(float(v) for v in scaled[::-1])

    @property
    def b4(self) -> float:
        """The coefficient of w⁴ in absolute form (for n = 4 the paper's b4)."""
        return self.absolute_u()[-5]


@dataclass(frozen=True)
class FamilySegment:
    """A step of a richer family: w = θ1 = w_in + h s(t/T), u = U(ξ), q2 = σ acos(x(ξ)).

    Compatible with :class:`solver.segments.Segment`; needs a satisfied certificate.
    """

    path: FamilyPath
    duration: float
    theta0_end: float
    q2_start: float
    q2_end: float

    @property
    def kind(self) -> SegmentKind:
        """``SegmentKind.POLYNOMIAL`` once the enum has it; until then ``SegmentKind.QUARTIC``."""
        return SegmentKind.__members__.get("POLYNOMIAL", SegmentKind.QUARTIC)

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t`` in [0, duration]."""
        p, k = self.path, self.path.k
        t = np.asarray(t, dtype=float)
        tau = np.clip(t / self.duration, 0.0, 1.0)
        prof = profile(
            k, p.h, float(p.sigma), self.duration, p.u_coefficients, p.s_coefficients, tau, np_root
        )
        c2 = np.clip(np.asarray(prof.x, dtype=float), -1.0, 1.0)
        s2 = np.asarray(prof.s2, dtype=float)
        q2 = p.sigma * np.arccos(c2)
        theta1 = p.w_in + p.h * np.asarray(prof.xi, dtype=float)
        theta0 = theta0_of_u(k, p.u(prof.xi), theta1 + q2, s2)
        return motion_from_paths(
            k,
            t,
            theta0,
            (theta1, np.asarray(prof.d_w, dtype=float), np.asarray(prof.dd_w, dtype=float)),
            (q2, np.asarray(prof.d_q2, dtype=float), np.asarray(prof.dd_q2, dtype=float)),
            c2,
            s2,
        )


@dataclass(frozen=True)
class FamilyStart:
    """A warm start: free coefficients (padded with zeros to the target family) and θ0_fin [rad]."""

    u_free: tuple[float, ...]
    w_free: tuple[float, ...]
    theta0_final: float

    @classmethod
    def from_b4(cls, problem: SingleStepProblem, b4: float, theta0_final: float) -> FamilyStart:
        """From a paper-family step (b4, θ0_fin): a_0 = b4 h⁴, every other coefficient zero."""
        return cls((float(b4) * problem.h**4,), (), float(theta0_final))

    @classmethod
    def from_path(cls, path: FamilyPath, theta0_final: float) -> FamilyStart:
        """From a member of a (smaller or equal) family."""
        return cls(path.u_free, path.w_free, float(theta0_final))

    def padded(self, shape: FamilyShape) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """The coefficients embedded in ``shape`` (refuses a start from a larger family)."""
        if len(self.u_free) > shape.u_free or len(self.w_free) > shape.w_extra:
            raise InputError("warm_start", (len(self.u_free), len(self.w_free)), "comes from a larger family")
        u = self.u_free + (0.0,) * (shape.u_free - len(self.u_free))
        w = self.w_free + (0.0,) * (shape.w_extra - len(self.w_free))
        return u, w
