"""Richer smooth families: u(w) of degree n = 4..8 and w(t) of degree 5 + k, k = 0..4.

Both are written in normalised variables, ξ = (w − w_in)/h ∈ ℝ (h = Δθ1 ≠ 0) and τ = t/T ∈ [0, 1]:

- w(t) = w_in + h s(τ), s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ + τ³(1 − τ)³ Σ_{j<k} c_j (2τ − 1)^j. Every member is
  rest to rest (s(0) = 0, s(1) = 1, s' = s'' = 0 at both ends); for k > 0, s may leave [0, 1] or turn
  back (w(t) non-monotonic).
- U(ξ) = u(w) = H(ξ) + ξ²(1 − ξ)² Σ_{j<n−3} a_j (2ξ − 1)^j, H the cubic Hermite interpolant of the
  boundary values (u and du/dξ = −h v at both ends). For n = 4, a_0 = b4 h⁴ (the paper's quartic).

v = −du/dw holds identically, so the momentum constraint du + v dw = 0 holds for every member; the
restriction variable x = (v − α1)/(2 α3) is affine in (a, θ0_fin). The families are nested (a member
of (n, k) is one of (n + 1, k) and (n, k + 1) with a zero coefficient), so the optimal cost cannot
increase with n or k; the optimiser keeps its warm start when IPOPT ends at a worse local minimum, so
the costs it returns cannot increase either along a chain of warm starts.

The exact certificate generalises :mod:`solver.certificate`: the range of w visited is
[w_in + h min s, w_in + h max s], from the real roots of s'(τ) = τ²(1 − τ)² r(τ) (r has degree k), and
the extrema of x (a polynomial of degree n − 1 in ξ) over that range are at its ends or at the real
roots of U''(ξ).

The optimiser (:func:`optimise_family`) builds one CasADi/IPOPT NLP per structure (n, k, objective,
which limits are given, grid sizes), caches it and re-solves it per request from a warm start (the
paper-family solution, extra coefficients zero). The torques are those of :mod:`solver.dynamics`
applied to CasADi expressions. The paper's family itself (n = 4, k = 0) is left to
:func:`solver.optimise.optimise_single_step`, so that it gives exactly that optimiser's plans.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt
from numpy.polynomial import polynomial as npoly

from solver.bounds import BaseRotationBounds
from solver.certificate import Certificate
from solver.dynamics import arm_loads, elbow_rates
from solver.errors import InputError
from solver.kinematics import JointConfig
from solver.model import Coefficients
from solver.motion import Motion, motion_from_paths
from solver.nlp import Nlp, Run, balanced_duration, cached, plan_status, solver_builds
from solver.optimise import peak_grid
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.result import Method, Plan, PlanResult, PlanStatus, SolverStats
from solver.segments import Segment, SegmentKind, Trajectory
from solver.single_step import SingleStepProblem
from solver.transform import theta0_of_u, x_of_v
from solver.validation import check_choice

__all__ = [
    "U_DEGREES",
    "W_EXTRAS",
    "FamilyCertificate",
    "FamilyOutcome",
    "FamilyPath",
    "FamilySegment",
    "FamilyShape",
    "FamilyStart",
    "build_family_plan",
    "dense_cost",
    "family_solver_builds",
    "optimise_family",
]

FloatArray = npt.NDArray[np.float64]

#: Allowed degrees of u(w) and numbers of extra w(t) coefficients.
U_DEGREES = (4, 5, 6, 7, 8)
W_EXTRAS = (0, 1, 2, 3, 4)

#: Limits are enforced on the grid this much inside, so that the dense check after the solve passes.
LIMIT_SAFETY = 1e-3

#: Least numbers of NLP nodes for the richer families (``SolverSettings`` values are used when larger):
#: Gauss–Legendre nodes for ∫(τ1² + τ2²) dt, uniform (then peak-refined) instants for the peak
#: objectives (more free coefficients can hide a peak between coarse instants), and the fixed grid of
#: w on which |x| <= 1 − margin is imposed (the nodes' own w values are added to it).
MIN_QUADRATURE_NODES = 31
MIN_PEAK_NODES = 101
MIN_X_GRID = 21

#: Scale of the w(t) coefficients in the NLP (τ³(1 − τ)³ peaks at 1/64).
_W_SCALE = 16.0

#: A solution is kept over the warm start only if it is not worse by more than this (relative).
_KEEP_TOL = 1e-12

_N_PARAMS = 22

#: Stop after a few consecutive iterations at the acceptable level: the richer NLPs reach dual
#: infeasibility ~1e-9 quickly and then stall on round-off short of a 1e-10 tolerance.
_IPOPT_EXTRA: dict[str, Any] = {"ipopt.acceptable_iter": 3}
#: IPOPT's tolerance for the richer families is at least this: tighter changes their optimal cost by
#: less than 1e-11 (relative) and costs iterations.
_TOL_FLOOR = 1e-8

_QUINTIC = (0.0, 0.0, 0.0, 10.0, -15.0, 6.0)
#: Ascending coefficients in ξ of the cubic Hermite basis h00, h10, h01, h11 on [0, 1].
_HERMITE = (
    (1.0, 0.0, -3.0, 2.0),
    (0.0, 1.0, -2.0, 1.0),
    (0.0, 0.0, 3.0, -2.0),
    (0.0, 0.0, -1.0, 1.0),
)


# --------------------------------------------------------------------------------------------------
# Shapes and the polynomial algebra (arithmetic only: floats, numpy arrays and CasADi expressions)


@dataclass(frozen=True)
class FamilyShape:
    """A family: ``u_degree`` n (4..8; n − 3 free u-coefficients) and ``w_extra`` k (0..4 free
    w(t)-coefficients). ``FamilyShape(4, 0)`` is the paper's family. Invalid values raise
    :class:`~solver.errors.InputError` naming the field."""

    u_degree: int = 4
    w_extra: int = 0

    def __post_init__(self) -> None:
        for name, allowed in (("u_degree", U_DEGREES), ("w_extra", W_EXTRAS)):
            object.__setattr__(self, name, check_choice(name, getattr(self, name), allowed))

    @property
    def u_free(self) -> int:
        """Number of free coefficients of u(w): n − 3."""
        return self.u_degree - 3

    @property
    def is_paper(self) -> bool:
        """True for the paper's family (quartic u, quintic w)."""
        return self.u_degree == 4 and self.w_extra == 0


def horner(coeffs: Sequence[Any], x: Any) -> Any:
    """Σ coeffs[i] xⁱ (ascending coefficients), by Horner's rule."""
    out: Any = coeffs[-1]
    for c in reversed(coeffs[:-1]):
        out = out * x + c
    return out


def derivative(coeffs: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of the derivative (at least one coefficient)."""
    out = [coeffs[i] * float(i) for i in range(1, len(coeffs))]
    return out if out else [0.0 * coeffs[0]]


@lru_cache(maxsize=16)
def _bubble(power: int, count: int, length: int) -> tuple[tuple[float, ...], ...]:
    """Ascending coefficients (padded to ``length``) of y^power (1 − y)^power (2y − 1)^j, j < count."""
    base = npoly.polymul(npoly.polypow([0.0, 1.0], power), npoly.polypow([1.0, -1.0], power))
    cols = []
    for j in range(count):
        c = npoly.polymul(base, npoly.polypow([-1.0, 2.0], j))
        padded = np.zeros(length)
        padded[: c.size] = c
        cols.append(tuple(float(v) for v in padded))
    return tuple(cols)


@lru_cache(maxsize=8)
def _rate_basis(w_extra: int) -> FloatArray:
    """Row j: ascending coefficients (length k + 1) of 3(1 − 2τ) φ_j + τ(1 − τ) φ_j', φ_j = (2τ − 1)^j."""
    rows = np.zeros((w_extra, w_extra + 1))
    tau = npoly.Polynomial([0.0, 1.0])
    for j in range(w_extra):
        phi = npoly.Polynomial([-1.0, 2.0]) ** j
        row = (3.0 * (1.0 - 2.0 * tau) * phi + tau * (1.0 - tau) * phi.deriv()).coef
        rows[j, : row.size] = row
    rows.setflags(write=False)
    return rows


def u_coefficients(u_degree: int, ends: Sequence[Any], free: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of U(ξ) (degree ``u_degree``) for ``ends`` = (u_in, dU/dξ(0), u_fin,
    dU/dξ(1)) and the ``free`` coefficients a_j (n − 3 of them)."""
    length = u_degree + 1
    out: list[Any] = [0.0] * length
    for basis, value in zip(_HERMITE, ends, strict=True):
        for i, b in enumerate(basis):
            if b != 0.0:
                out[i] = out[i] + b * value
    for col, a in zip(_bubble(2, u_degree - 3, length), free, strict=True):
        for i, b in enumerate(col):
            if b != 0.0:
                out[i] = out[i] + b * a
    return out


def s_coefficients(w_extra: int, free: Sequence[Any]) -> list[Any]:
    """Ascending coefficients of s(τ) (degree 5 + ``w_extra``) for the ``free`` coefficients c_j."""
    length = 6 + w_extra
    out: list[Any] = [*_QUINTIC, *([0.0] * w_extra)]
    for col, c in zip(_bubble(3, w_extra, length), free, strict=True):
        for i, b in enumerate(col):
            if b != 0.0:
                out[i] = out[i] + b * c
    return out


@dataclass(frozen=True)
class _Profile:
    """Everything the torques need along a step, at given instants (numpy or CasADi)."""

    xi: Any
    x: Any
    s2: Any
    d_w: Any
    dd_w: Any
    d_q2: Any
    dd_q2: Any
    dd_theta0: Any
    tau1: Any
    tau2: Any
    d_q1: Any


def _profile(
    k: Coefficients,
    h: Any,
    sigma: Any,
    duration: Any,
    ucoef: Sequence[Any],
    scoef: Sequence[Any],
    tau: Any,
    root: Callable[[Any], Any],
) -> _Profile:
    """The step at instants τ = t/T: w(t), x(w(t)), q2 and its derivatives, θ̈0, torques, q̇1.

    ``root(y)`` is √y for y >= 0 (numpy or CasADi flavour); s2 = σ root(1 − x²).
    """
    ds_coef = derivative(scoef)
    xi = horner(scoef, tau)
    d_w = h * horner(ds_coef, tau) / duration
    dd_w = h * horner(derivative(ds_coef), tau) / (duration * duration)
    du = derivative(ucoef)
    ddu = derivative(du)
    scale = 1.0 / (2.0 * k.alpha3)  # dx/dv
    x = x_of_v(k, -horner(du, xi) / h)
    x_w = -horner(ddu, xi) / (h * h) * scale
    x_ww = -horner(derivative(ddu), xi) / (h * h * h) * scale
    s2 = sigma * root(1.0 - x * x)
    d_q2, dd_q2 = elbow_rates(x, x_w, x_ww, s2, d_w, dd_w)
    dd_theta0, tau1, tau2, d_q1 = arm_loads(k, x, s2, d_w, dd_w, d_q2, dd_q2)
    return _Profile(xi, x, s2, d_w, dd_w, d_q2, dd_q2, dd_theta0, tau1, tau2, d_q1)


def _np_root(y: Any) -> Any:
    return np.sqrt(np.maximum(y, 0.0))


def _ca_root(y: Any) -> Any:
    return ca.sqrt(ca.fmax(y, 1e-12))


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


def _candidates(coeffs: FloatArray, lo: float, hi: float) -> FloatArray:
    """The real parts of all roots of the polynomial ``coeffs`` (ascending) that lie in [lo, hi].

    Extra candidates (real parts of complex roots) are harmless: evaluating a polynomial at more
    points of the interval cannot hide its extremes, and near-double real roots are never lost.
    Leading terms below 1e-14 of the polynomial's size on the interval are dropped first (they move
    its values there by less than that, and would make the companion matrix overflow).
    """
    c = np.asarray(coeffs, dtype=float)
    reach = max(1.0, abs(lo), abs(hi))
    size = np.abs(c) * reach ** np.arange(c.size)
    if not np.all(np.isfinite(size)) or float(np.max(size, initial=0.0)) == 0.0:
        return np.zeros(0)
    keep = np.flatnonzero(size > 1e-14 * float(np.max(size)))
    c = c[: int(keep[-1]) + 1]
    if c.size <= 1:
        return np.zeros(0)
    roots = npoly.polyroots(c)
    re = np.real(roots)
    return np.asarray(re[(re >= lo) & (re <= hi) & np.isfinite(re)], dtype=float)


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
            r += np.asarray(self.w_free, dtype=float) @ _rate_basis(k)
        return r

    def _rate_roots(self) -> FloatArray:
        return _candidates(self._reduced_rate(), 0.0, 1.0)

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
        xis = np.concatenate(([s_lo, s_hi, 0.0, 1.0], _candidates(ddu, s_lo, s_hi)))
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
        prof = _profile(
            k, p.h, float(p.sigma), self.duration, p.u_coefficients, p.s_coefficients, tau, _np_root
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


# --------------------------------------------------------------------------------------------------
# The optimiser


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


@dataclass(frozen=True)
class FamilyOutcome:
    """Result of :func:`optimise_family`.

    ``cost`` is the objective measured on the core's dense grid (:meth:`Trajectory.effort` for
    min_torque_squared [N² m² s]; the largest peak |τi|/reference for min_peak_torque, the reference being
    the torque limit or 1 N m; the shortest duration [s] for min_time); NaN without a path.
    ``nlp_cost`` is the objective as the NLP measured it. ``duration`` is the shortest one for
    ``min_time``. ``kept_warm_start``: IPOPT ended worse than the warm start (a member of this family
    too), so the warm start was kept.
    """

    status: PlanStatus
    detail: str
    shape: FamilyShape
    theta0_final: float
    duration: float
    cost: float
    nlp_cost: float
    path: FamilyPath | None
    certificate: FamilyCertificate | None
    stats: SolverStats
    kept_warm_start: bool = False

    @property
    def success(self) -> bool:
        """True when the status is OK (then ``path`` and ``certificate`` are set)."""
        return self.status is PlanStatus.OK and self.path is not None

    def segment(self, q2_start: float, q2_end: float) -> FamilySegment:
        """The step as an evaluable segment (only for a successful outcome)."""
        if self.path is None:
            raise ValueError("no path: the optimisation did not succeed")
        return FamilySegment(self.path, self.duration, self.theta0_final, q2_start, q2_end)


def dense_cost(segment: Segment, objective: Objective, limits: Limits) -> float:
    """The objective of ``segment`` on the core's dense grid (see :attr:`FamilyOutcome.cost`)."""
    trajectory = Trajectory((segment,))
    if objective is Objective.MIN_TORQUE_SQUARED:
        return trajectory.effort()
    if objective is Objective.MIN_TIME:
        return trajectory.duration
    (peak1, peak2), _ = trajectory.peaks()
    ref = limits.torque if limits.torque is not None else (1.0, 1.0)
    return max(peak1 / ref[0], peak2 / ref[1])


@dataclass(frozen=True)
class _Structure:
    shape: FamilyShape
    objective: Objective
    torque_limits: bool
    rate_limits: bool
    grid: int
    quadrature_nodes: int  # Gauss–Legendre nodes of ∫τ² (0: none)
    peak_nodes: int  # time nodes passed as parameters, for peaks and limits (0: none)


def _gauss_legendre(n: int) -> tuple[FloatArray, FloatArray]:
    """Gauss–Legendre nodes and weights on [0, 1]."""
    x, w = np.polynomial.legendre.leggauss(n)
    return np.asarray(0.5 * (x + 1.0), dtype=float), np.asarray(0.5 * w, dtype=float)


class _Nlp:
    """One cached IPOPT solver per structure, its check function and a lock (one user at a time).

    Variables: z = (a / a_scale (n − 3), c / W_SCALE (k), θ0_fin, P (epigraph value)).
    Parameters: the _N_PARAMS values, then ``key.peak_nodes`` time nodes τ (when there are any).

    ∫(τ1² + τ2²) dt uses ``key.quadrature_nodes`` Gauss–Legendre nodes, which cluster at the ends where
    the richer families' torques ramp up from zero, and integrate the smooth torque profiles to near
    machine precision. Peak objectives (the squared epigraph P >= (τj/ref_j)²; min_time also
    P >= (q̇j/q̇max_j)⁴, so that T* = T P^¼) and the limits hold on the parameter nodes: uniform first,
    then refined onto the peaks of the first solution.
    """

    def __init__(self, key: _Structure, settings: SolverSettings) -> None:
        self.key = key
        shape = key.shape
        self.peak = key.objective is not Objective.MIN_TORQUE_SQUARED
        self.n_z = shape.u_free + shape.w_extra + 2
        z = ca.SX.sym("z", self.n_z)
        p = ca.SX.sym("p", _N_PARAMS + key.peak_nodes)
        member = _member(key, z, p)
        tref1, tref2, _rref1, _rref2, tlim1, tlim2, rlim1, rlim2 = (p[14 + i] for i in range(8))
        duration = p[12]
        epi = z[self.n_z - 1]
        upper = p[13]
        xis: list[Any] = [ca.DM(np.arange(1, key.grid + 1) / (key.grid + 1))]
        obj: Any = epi
        grid_cost: Any = epi
        g: list[Any] = []  # <= 0
        if key.quadrature_nodes:
            nodes, weights = _gauss_legendre(key.quadrature_nodes)
            quad = member(ca.DM(nodes))
            xis.append(quad.xi)
            obj = duration * ca.dot(ca.DM(weights), quad.tau1 * quad.tau1 + quad.tau2 * quad.tau2)
            grid_cost = obj
        if key.peak_nodes:
            prof = member(p[_N_PARAMS:])
            xis.append(prof.xi)
            tau1, tau2, rate1, rate2 = prof.tau1, prof.tau2, prof.d_q1, prof.d_q2
            if self.peak:
                if key.objective is Objective.MIN_TIME:
                    terms = [(tau1 / tlim1) ** 2, (tau2 / tlim2) ** 2]
                    if key.rate_limits:
                        terms += [(rate1 / rlim1) ** 4, (rate2 / rlim2) ** 4]
                else:
                    terms = [(tau1 / tref1) ** 2, (tau2 / tref2) ** 2]
                g += [t - epi for t in terms]
                grid_cost = ca.mmax(ca.vertcat(*terms))
            if key.objective is not Objective.MIN_TIME:
                if key.torque_limits:
                    g += [(tau1 / tlim1) ** 2 - 1.0, (tau2 / tlim2) ** 2 - 1.0]
                if key.rate_limits:
                    g += [(rate1 / rlim1) ** 2 - 1.0, (rate2 / rlim2) ** 2 - 1.0]
        xs = member.x(ca.vertcat(*xis))
        gg = ca.vertcat(xs - upper, -xs - upper, *g)
        self.nlp = Nlp(
            f"ffplan_family_{shape.u_degree}_{shape.w_extra}_{key.objective.value}",
            {"x": z, "p": p, "f": obj, "g": gg},
            {**settings.ipopt_options(), **_IPOPT_EXTRA, "ipopt.tol": max(settings.tol, _TOL_FLOOR)},
        )
        self.lock = self.nlp.lock
        #: (grid objective, largest constraint value) at (z, p)
        self.check = ca.Function("check", [z, p], [grid_cost, ca.mmax(gg)])


@dataclass(frozen=True)
class _Member:
    """The symbolic family member of an NLP: its profile at given nodes, and x at given ξ."""

    k: Coefficients
    h: Any
    sigma: Any
    duration: Any
    ucoef: list[Any]
    scoef: list[Any]

    def __call__(self, nodes: Any) -> _Profile:
        return _profile(self.k, self.h, self.sigma, self.duration, self.ucoef, self.scoef, nodes, _ca_root)

    def x(self, xi: Any) -> Any:
        """x = cos q2 at ξ."""
        return x_of_v(self.k, -horner(derivative(self.ucoef), xi) / self.h)


def _member(key: _Structure, z: Any, p: Any) -> _Member:
    shape = key.shape
    k = Coefficients(p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0, 0.0, 0.0)
    _w_in, h, u_in, v_in, v_fin, u_fin_rest, sigma, a_scale, duration = (p[4 + i] for i in range(9))
    a = [z[i] * a_scale for i in range(shape.u_free)]
    c = [z[shape.u_free + j] * _W_SCALE for j in range(shape.w_extra)]
    theta0_final = z[shape.u_free + shape.w_extra]
    u_fin = k.alpha0 * theta0_final + u_fin_rest
    ucoef = u_coefficients(shape.u_degree, (u_in, -h * v_in, u_fin, -h * v_fin), a)
    return _Member(k, h, sigma, duration, ucoef, s_coefficients(shape.w_extra, c))


def family_solver_builds() -> int:
    """How many family NLPs have been built in this process (a solver is never built per request)."""
    return solver_builds("family")


def _nlp(key: _Structure, settings: SolverSettings) -> _Nlp:
    return cached("family", (key, settings), lambda ks: _Nlp(*ks))


def _a_scale(problem: SingleStepProblem) -> float:
    """Scale of the u-coefficients: a unit change of a_j / a_scale moves x by order one."""
    return 2.0 * problem.k.alpha3 * abs(problem.h) * 5.0


def optimise_family(
    problem: SingleStepProblem,
    shape: FamilyShape,
    *,
    objective: Objective,
    warm: FamilyStart,
    limits: Limits,
    duration: float,
    window: AttitudeWindow | None = None,
    settings: SolverSettings | None = None,
) -> FamilyOutcome:
    """Choose every free coefficient of ``shape`` (and θ0_fin within ``window`` when given) for
    ``objective``, starting from ``warm``.

    ``problem`` must be a regular single step (no singular end, same elbow sign, θ1 moving); other
    problems get the structural status back. The paper's family (n = 4, k = 0) is not solved here but
    by :func:`solver.optimise.optimise_single_step` (its closed forms), refused with InputError.
    The result carries the exact certificate; a solution that fails it is not a success. When IPOPT
    ends worse than the warm start (a local minimum), the warm start is kept, so a family never
    returns a worse step than the member of a smaller family it started from.
    """
    settings = settings if settings is not None else SolverSettings()
    if shape.is_paper:
        raise InputError(
            "u_degree", shape.u_degree, "the paper's family is optimised by optimise_single_step"
        )
    if objective is Objective.FIXED_B4:
        raise InputError("objective", objective.value, "the richer families optimise every coefficient")
    if objective is Objective.MIN_TIME and limits.torque is None:
        raise InputError("limits.torque", None, "objective min_time needs torque limits")
    structure = problem.structure()
    if not structure.ok:
        return _failed(structure.status, structure.detail, shape, warm, duration)
    if problem.singular_start or problem.singular_end:
        which = "start" if problem.singular_start else "goal"
        return _failed(PlanStatus.SINGULAR_ENDPOINT, f"q2 is 0 or π at the {which}", shape, warm, duration)
    return _optimise(problem, shape, objective, warm, limits, duration, window, settings)


def _optimise(
    problem: SingleStepProblem,
    shape: FamilyShape,
    objective: Objective,
    warm: FamilyStart,
    limits: Limits,
    duration: float,
    window: AttitudeWindow | None,
    settings: SolverSettings,
) -> FamilyOutcome:
    peak = objective is not Objective.MIN_TORQUE_SQUARED
    limited = limits.torque is not None or limits.joint_rate is not None
    key = _Structure(
        shape=shape,
        objective=objective,
        torque_limits=limits.torque is not None,
        rate_limits=limits.joint_rate is not None,
        grid=max(settings.grid, MIN_X_GRID),
        quadrature_nodes=0 if peak else max(settings.time_grid, MIN_QUADRATURE_NODES),
        peak_nodes=max(settings.time_grid, MIN_PEAK_NODES) if peak or limited else 0,
    )
    nlp = _nlp(key, settings)
    k = problem.k
    a_scale = _a_scale(problem)
    ends = max(abs(math.cos(problem.q2_in)), abs(math.cos(problem.q2_fin)))
    tref = limits.torque if limits.torque is not None else (1.0, 1.0)
    rlim = limits.joint_rate if limits.joint_rate is not None else (1.0, 1.0)
    safe = 1.0 - LIMIT_SAFETY

    def base(margin: float) -> list[float]:
        return [
            k.alpha0, k.alpha1, k.alpha2, k.alpha3,
            problem.start.theta1, problem.h, problem.u_in, problem.v_in, problem.v_fin, problem.u_fin_rest,
            float(problem.sigma), a_scale, t_nlp,
            1.0 - min(margin, 0.5 * (1.0 - ends)),
            tref[0], tref[1], rlim[0], rlim[1],
            tref[0] * safe, tref[1] * safe, rlim[0] * safe, rlim[1] * safe,
        ]  # fmt: skip

    t_lo, t_hi = (problem.goal.theta0, problem.goal.theta0) if window is None else (window.lo, window.hi)
    u0, w0 = warm.padded(shape)
    z0 = [
        *(a / a_scale for a in u0),
        *(c / _W_SCALE for c in w0),
        min(max(warm.theta0_final, t_lo), t_hi),
        0.0,
    ]
    # the epigraph value P is unused (fixed at 0) for min_torque_squared
    lbx = [-ca.inf] * (nlp.n_z - 2) + [t_lo, 0.0]
    ubx = [ca.inf] * (nlp.n_z - 2) + [t_hi, ca.inf if nlp.peak else 0.0]
    uniform = np.linspace(0.0, 1.0, key.peak_nodes).tolist()
    run = Run()
    margin = settings.margin
    cert: FamilyCertificate | None = None
    t_nlp = duration  # the duration the NLP sees: rescaled when the optimum does not depend on it
    if objective is Objective.MIN_TIME or not limited:
        p0 = _warm_epigraph(problem, shape, (u0, w0, float(z0[-2])), duration, tref, rlim, limits)
        t_nlp = balanced_duration(duration, p0)
    z = np.asarray(z0, dtype=float)
    for _attempt in range(2):  # the second attempt only if the exact certificate fails the first
        params = base(margin) + uniform
        first = z.tolist()  # the warm start, then the first attempt's optimum
        with nlp.lock:
            for stage in range(2 if key.peak_nodes else 1):
                if stage == 1:
                    seg1 = FamilySegment(_path_of(problem, shape, z, a_scale), t_nlp, 0.0, 0.0, 0.0)
                    grid = peak_grid(seg1, key.peak_nodes, tref, rlim, key.rate_limits)
                    params = base(margin) + grid.tolist()
                start = first if stage == 0 else z.tolist()
                if nlp.peak:
                    start[-1] = 1.01 * float(nlp.check(start, params)[0]) + 1e-9
                solve = run.add(
                    nlp.nlp.solve(settings.deadline, x0=start, p=params, lbx=lbx, ubx=ubx, ubg=0.0)
                )
                z = solve.x
                if not solve.converged:
                    break
            cost0, gmax0 = (float(v) for v in nlp.check(z0, params))
            nlp_cost, gmax = (float(v) for v in nlp.check(z, params))
        if not solve.converged:
            break
        z[nlp.n_z - 2] = min(max(float(z[nlp.n_z - 2]), t_lo), t_hi)  # IPOPT may relax bounds by ~1e-8
        cert = _path_of(problem, shape, z, a_scale).certify()
        if cert.satisfied:
            break
        margin = 10.0 * margin + 1e-3
    # For ∫τ² the Gauss–Legendre cost is the dense one (to ~1e-9), so a clearly better NLP optimum than
    # the warm start needs no dense check (both measured by the NLP, at its duration).
    decisive = objective is Objective.MIN_TORQUE_SQUARED and nlp_cost < cost0 * (1.0 - 1e-6)
    ratio = t_nlp / duration  # torques scale as 1/T², ∫τ² dt as 1/T³ (docs/method.md fact 5)
    if objective is Objective.MIN_PEAK_TORQUE:
        nlp_cost = math.sqrt(nlp_cost) * ratio**2
    elif objective is Objective.MIN_TIME:
        nlp_cost = t_nlp * nlp_cost**0.25
    else:
        nlp_cost *= ratio**3
    solver_stats = replace(run.stats, objective=nlp_cost)
    theta0_final = float(z[nlp.n_z - 2])

    def outcome(status: PlanStatus, detail: str, **more: Any) -> FamilyOutcome:
        fields: dict[str, Any] = {"path": None, "certificate": None, "duration": duration, "cost": math.nan}
        fields.update(more)
        return FamilyOutcome(
            status, detail, shape, theta0_final, nlp_cost=nlp_cost, stats=solver_stats, **fields
        )

    status, detail = plan_status(run.status, limited=limited)
    if status is PlanStatus.OK and (not np.all(np.isfinite(z)) or gmax > 1e-6):
        status, detail = PlanStatus.SOLVER_FAILED, f"IPOPT: {run.status}, constraint violation {gmax:.3g}"
    if status is not PlanStatus.OK:
        return outcome(status, detail)
    path = _path_of(problem, shape, z, a_scale)
    assert cert is not None
    if not cert.satisfied:
        detail = (
            f"the optimum fails the exact certificate (x in [{cert.x_min:.6g}, {cert.x_max:.6g}] over "
            f"θ1 in [{math.degrees(cert.w_min):.6g}°, {math.degrees(cert.w_max):.6g}°])"
        )
        return outcome(PlanStatus.SOLVER_FAILED, detail, certificate=cert)
    seg, cost = _finish(problem, path, objective, limits, duration)
    kept = False
    # The warm start is a feasible member too: keep it if it is better on the dense grid.
    if gmax0 <= 0.0 and not decisive:
        warm_path = FamilyPath.of(problem, shape, u0, w0, float(z0[nlp.n_z - 2]))
        warm_cert = warm_path.certify()
        if warm_cert.satisfied:
            warm_seg, warm_cost = _finish(problem, warm_path, objective, limits, duration)
            if warm_cost < cost * (1.0 - _KEEP_TOL):
                path, cert, seg, cost, kept = warm_path, warm_cert, warm_seg, warm_cost, True
                theta0_final = warm_seg.theta0_end
    detail = "kept the warm start (IPOPT ended worse on the dense grid)" if kept else ""
    return outcome(
        PlanStatus.OK,
        detail,
        path=path,
        certificate=cert,
        duration=seg.duration,
        cost=cost,
        kept_warm_start=kept,
    )


def _warm_epigraph(
    problem: SingleStepProblem,
    shape: FamilyShape,
    warm: tuple[tuple[float, ...], tuple[float, ...], float],
    duration: float,
    tref: tuple[float, float],
    rlim: tuple[float, float],
    limits: Limits,
) -> float:
    """The squared peak ratio max (τj/refj)² (and (q̇j/q̇max_j)⁴ under rate limits) of the warm start
    (u-, w-coefficients, θ0_fin) at ``duration`` on the dense grid; inf when it cannot be flown."""
    path = FamilyPath.of(problem, shape, *warm)
    if not path.certify().satisfied:
        return math.inf
    (t1, t2), (r1, r2) = Trajectory((FamilySegment(path, duration, 0.0, 0.0, 0.0),)).peaks()
    with np.errstate(over="ignore"):
        terms = [np.square(t1 / tref[0]), np.square(t2 / tref[1])]
        if limits.joint_rate is not None:
            terms += [np.power(r1 / rlim[0], 4), np.power(r2 / rlim[1], 4)]
    return float(np.max(terms))


def _finish(
    problem: SingleStepProblem, path: FamilyPath, objective: Objective, limits: Limits, duration: float
) -> tuple[FamilySegment, float]:
    """The segment of ``path`` (at its shortest duration for min_time) and its dense cost."""
    theta0_final = (path.u(1.0) - problem.u_fin_rest) / problem.k.alpha0
    seg = FamilySegment(path, duration, theta0_final, problem.q2_in, problem.q2_fin)
    if objective is Objective.MIN_TIME:
        shortest = Trajectory((seg,)).shortest_duration(limits.torque, limits.joint_rate)
        seg = FamilySegment(path, shortest, theta0_final, problem.q2_in, problem.q2_fin)
    return seg, dense_cost(seg, objective, limits)


def _path_of(problem: SingleStepProblem, shape: FamilyShape, z: FloatArray, a_scale: float) -> FamilyPath:
    a = [float(z[i]) * a_scale for i in range(shape.u_free)]
    c = [float(z[shape.u_free + j]) * _W_SCALE for j in range(shape.w_extra)]
    return FamilyPath.of(problem, shape, a, c, float(z[shape.u_free + shape.w_extra]))


def _failed(
    status: PlanStatus, detail: str, shape: FamilyShape, warm: FamilyStart, duration: float
) -> FamilyOutcome:
    return FamilyOutcome(
        status, detail, shape, warm.theta0_final, duration, math.nan, math.nan, None, None, SolverStats()
    )


# --------------------------------------------------------------------------------------------------
# Plans


def build_family_plan(
    problem: SingleStepProblem, outcome: FamilyOutcome, samples: int, bounds: BaseRotationBounds
) -> PlanResult:
    """The plan of a successful outcome (like :meth:`SingleStepProblem.build`): one segment, sampled.

    ``coefficients`` are those of u(w) (highest power first, absolute w); ``b4`` is set for n = 4.
    """
    if not outcome.success or outcome.path is None or outcome.certificate is None:
        cert_x = None if outcome.certificate is None else outcome.certificate.as_certificate()
        message = f"{outcome.status.message}: {outcome.detail}"
        return PlanResult(outcome.status, message, bounds, certificate=cert_x, solver=outcome.stats)
    segment = outcome.segment(problem.q2_in, problem.q2_fin)
    trajectory = Trajectory((segment,))
    peak_torque, peak_rate = trajectory.peaks()
    cert = outcome.certificate.as_certificate()
    coefficients = outcome.path.absolute_u()
    plan = Plan(
        method=Method.SINGLE_STEP,
        start=problem.start,
        goal=JointConfig(outcome.theta0_final, problem.goal.theta1, problem.goal.theta2),
        trajectory=trajectory,
        samples=trajectory.sample(samples),
        certificate=cert,
        peak_torque=peak_torque,
        peak_joint_rate=peak_rate,
        b4=coefficients[0] if outcome.shape.u_degree == 4 else None,
        coefficients=coefficients,
    )
    return PlanResult(
        PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert, solver=outcome.stats
    )
