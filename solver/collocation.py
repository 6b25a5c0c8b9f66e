"""Legendre–Gauss–Radau collocation of the free-floating dynamics: the scheme, the cached NLP
(through :mod:`solver.nlp`) and the evaluable solution. Used by :mod:`solver.refine`."""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import casadi as ca
import numpy as np
import numpy.typing as npt

from solver.dynamics import base_acceleration, base_rate, joint_torques, momentum
from solver.errors import InputError
from solver.model import Coefficients
from solver.motion import Motion, motion_from_paths
from solver.nlp import Nlp, cached, ipopt_options, solver_builds
from solver.segments import SegmentKind, Trajectory
from solver.validation import check_samples

__all__ = [
    "CollocationSegment",
    "RefineSettings",
    "collocation",
    "refine_solver_builds",
    "segment_of",
    "warm_start",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class RefineSettings:
    """Mesh, solver limits and certificate tolerances of the refinement.

    ``intervals`` N and ``degree`` d (Radau points per interval) set the mesh; ``max_iter`` and
    ``max_cpu_time`` [s] bound IPOPT; ``tol`` is its tolerance. ``check_samples`` instants are used by
    the certificate, which needs a relative momentum residual <= ``momentum_tol``, a θ0 drift <=
    ``drift_tol`` [rad] and boundary errors <= ``boundary_tol``.
    """

    intervals: int = 20
    degree: int = 5
    max_iter: int = 200
    max_cpu_time: float = 2.0
    tol: float = 1e-8
    check_samples: int = 2001
    momentum_tol: float = 1e-4
    drift_tol: float = 1e-6
    boundary_tol: float = 1e-8

    def __post_init__(self) -> None:
        for name, lo, hi in (("intervals", 2, 2000), ("degree", 1, 9), ("max_iter", 1, 100_000)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
                raise InputError(f"refine.{name}", v, f"must be an integer from {lo} to {hi}")
        for name in ("max_cpu_time", "tol", "momentum_tol", "drift_tol", "boundary_tol"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0.0:
                raise InputError(f"refine.{name}", v, "must be a finite number > 0")
        check_samples(self.check_samples, "refine.check_samples")

    def ipopt_options(self) -> dict[str, Any]:
        """The options dictionary for ``casadi.nlpsol(..., "ipopt", ...)``."""
        return ipopt_options(self.max_iter, self.max_cpu_time, self.tol, max(self.tol, 1e-6))


# --------------------------------------------------------------------------------------------------
# The collocation scheme


@dataclass(frozen=True)
class _Scheme:
    """Radau points τ_0 = 0 < τ_1 < ... < τ_d = 1 of one interval, the derivative matrix
    (dℓ_r/dτ at τ_j), the quadrature weights of the d Radau points, and the Lagrange basis."""

    degree: int
    points: FloatArray  # (d + 1,)
    diff: FloatArray  # (d + 1, d + 1): diff[r, j] = ℓ_r'(τ_j)
    weights: FloatArray  # (d,)
    lagrange: FloatArray  # (d + 1, d + 1): row r = ascending coefficients of ℓ_r

    @classmethod
    def radau(cls, degree: int) -> _Scheme:
        """The scheme of ``degree`` Radau points (cached)."""
        return _radau_scheme(degree)

    @classmethod
    def build(cls, degree: int) -> _Scheme:
        """Compute the scheme of ``degree`` Radau points."""
        pts = np.array([0.0, *ca.collocation_points(degree, "radau")], dtype=float)
        n = degree + 1
        diff = np.zeros((n, n))
        for r in range(n):
            basis = _lagrange(pts, r)
            d = np.polyder(basis)
            diff[r, :] = np.polyval(d, pts)
        weights = np.zeros(degree)
        for j in range(degree):
            basis = _lagrange(pts[1:], j)
            integral = np.polyint(basis)
            weights[j] = np.polyval(integral, 1.0) - np.polyval(integral, 0.0)
        lagrange = np.array([_lagrange(pts, r)[::-1] for r in range(n)])
        return cls(degree, pts, diff, weights, lagrange)

    def basis(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Values and τ-derivatives of the d + 1 Lagrange basis polynomials at ``tau``: (len, d + 1)."""
        n = self.degree + 1
        powers = tau[:, None] ** np.arange(n)[None, :]
        slope_powers = np.zeros_like(powers)
        slope_powers[:, 1:] = powers[:, :-1] * np.arange(1, n)[None, :]
        return powers @ self.lagrange.T, slope_powers @ self.lagrange.T


@lru_cache(maxsize=16)
def _radau_scheme(degree: int) -> _Scheme:
    return _Scheme.build(degree)


def node_times(intervals: int, degree: int, duration: float) -> FloatArray:
    """The instants [s] of the mesh nodes: 0, then the Radau points of each interval."""
    scheme = _Scheme.radau(degree)
    local = np.concatenate([kk + scheme.points[1:] for kk in range(intervals)])
    return np.asarray(np.concatenate(([0.0], local)) * (duration / intervals), dtype=float)


def _lagrange(points: FloatArray, r: int) -> FloatArray:
    """Coefficients (highest first) of the Lagrange basis polynomial ℓ_r over ``points``."""
    coeffs = np.array([1.0])
    for m, p in enumerate(points):
        if m != r:
            coeffs = np.polymul(coeffs, np.array([1.0, -p])) / (points[r] - p)
    return np.asarray(coeffs, dtype=float)


#: Rows of the state matrix: angles θ0, θ1, θ2 and scaled rates ρi = T θ̇i.
#: Rows of the state matrix: θ0, θ1, θ2 and their rates (scaled by T).
TH0, TH1, TH2, R0, R1, R2 = range(6)


class _Collocation:
    """One cached NLP for a mesh (N intervals, degree d), with or without limit constraints.

    Variables: X (6 × (N d + 1)) at the mesh nodes (node k d + j is point j of interval k), the rates
    scaled by T; U (2 × N d) the torques at the Radau points. Parameters: α0..α3 and T.
    Constraints: the defects (6 per Radau point, = 0), the joint rates at the Radau points, and with
    ``limited`` also the torques and joint rates of the evaluable motion (:class:`CollocationSegment`)
    midway between consecutive points of each interval, where limits are checked too. With ``ranges``
    (joint ranges or a keep-out disc) the last rows are q1 = θ1 − θ0 at the nodes and those midpoints,
    then q2 = θ2 − θ1 there (:attr:`n_range` each; linear in the states).
    """

    def __init__(
        self, intervals: int, degree: int, limited: bool, settings: RefineSettings, ranges: bool = False
    ) -> None:
        self.intervals, self.degree = intervals, degree
        self.scheme = _Scheme.radau(degree)
        n_nodes = intervals * degree + 1
        self.n_nodes = n_nodes
        xs = ca.SX.sym("X", 6, n_nodes)
        us = ca.SX.sym("U", 2, n_nodes - 1)
        p: Any = ca.SX.sym("p", 5)
        k = Coefficients(p[0], p[1], p[2], p[3], 0.0, 0.0, 0.0, 0.0, 0.0)
        duration = p[4]
        h_step = duration / intervals
        diff = self.scheme.diff
        mids = 0.5 * (self.scheme.points[1:] + self.scheme.points[:-1])
        mid_values, mid_slopes = self.scheme.basis(mids)
        defects: list[Any] = []
        rates: list[Any] = []
        extra_tau: list[Any] = []
        extra_rates: list[Any] = []
        mid_states: list[Any] = []
        cost: Any = 0.0

        def motion_at(x: Any, d_x: Any) -> tuple[Any, Any, Any, Any]:
            """Torques (as the segment computes them) and joint rates q̇1 (from the momentum), q̇2."""
            c2, s2 = ca.cos(x[TH2] - x[TH1]), ca.sin(x[TH2] - x[TH1])
            w1, w2 = x[R1] / duration, x[R2] / duration
            dw1, dw2 = d_x[R1] / duration, d_x[R2] / duration
            dd0 = base_acceleration(k, c2, s2, w1, dw1, w2 - w1, dw2 - dw1)
            tau1, tau2 = joint_torques(k, c2, s2, dd0, w1, dw1, dw2)
            return tau1, tau2, w1 - base_rate(k, c2, w1, w2 - w1), w2 - w1

        for kk in range(intervals):
            base = kk * degree
            local = [xs[:, base + r] for r in range(degree + 1)]
            for j in range(1, degree + 1):
                x = local[j]
                u = us[:, base + j - 1]
                slope = sum((diff[r, j] * local[r] for r in range(degree + 1)), ca.SX.zeros(6, 1))
                d_x = slope / h_step  # time derivative of the state polynomials
                c2 = ca.cos(x[TH2] - x[TH1])
                tau1, tau2, _, _ = motion_at(x, d_x)
                defects += [
                    duration * d_x[TH0] - x[R0],
                    duration * d_x[TH1] - x[R1],
                    duration * d_x[TH2] - x[R2],
                    (u[0] - tau1) * duration**2 / k.alpha1,
                    (u[1] - tau2) * duration**2 / k.alpha1,
                    momentum(k, c2, x[R0], x[R1], x[R2]) / k.alpha1,
                ]
                rates += [(x[R1] - x[R0]) / duration, (x[R2] - x[R1]) / duration]
                cost = cost + self.scheme.weights[j - 1] * h_step * (u[0] * u[0] + u[1] * u[1])
            for m in range(degree if limited or ranges else 0):
                x = sum((mid_values[m, r] * local[r] for r in range(degree + 1)), ca.SX.zeros(6, 1))
                mid_states.append(x)
                if limited:
                    d_x = sum((mid_slopes[m, r] * local[r] for r in range(degree + 1)), ca.SX.zeros(6, 1))
                    tau1, tau2, rate1, rate2 = motion_at(x, d_x / h_step)
                    extra_tau += [tau1, tau2]
                    extra_rates += [rate1, rate2]
        z = ca.vertcat(ca.vec(xs), ca.vec(us))
        self.n_defects = len(defects)
        self.n_extra = len(extra_tau) // 2
        points = [xs[:, i] for i in range(n_nodes)] + mid_states if ranges else []
        self.n_range = len(points)
        q1s = [x[TH1] - x[TH0] for x in points]
        q2s = [x[TH2] - x[TH1] for x in points]
        g = ca.vertcat(*defects, *rates, *extra_tau, *extra_rates, *q1s, *q2s)
        tag = ("_limited" if limited else "") + ("_ranges" if ranges else "")
        self.nlp = Nlp(
            f"ffplan_collocation_{intervals}_{degree}{tag}",
            {"x": z, "p": p, "f": cost, "g": g},
            settings.ipopt_options(),
        )
        self.lock = self.nlp.lock


def refine_solver_builds() -> int:
    """How many collocation NLPs have been built in this process (never one per request)."""
    return solver_builds("collocation")


def collocation(
    intervals: int, degree: int, limited: bool, settings: RefineSettings, ranges: bool = False
) -> _Collocation:
    """The cached collocation NLP of this mesh (with limit rows when ``limited``, range rows when
    ``ranges``), built on first use."""
    key = (intervals, degree, limited, settings, ranges)
    return cached("collocation", key, lambda k: _Collocation(*k))


# --------------------------------------------------------------------------------------------------
# The evaluable solution


@dataclass(frozen=True)
class CollocationSegment:
    """The collocation solution as a step (compatible with :class:`solver.segments.Segment`).

    Within each interval θ0, θ1, θ2 and the rates θ̇1, θ̇2 are the collocation polynomials (degree d);
    accelerations are the derivatives of the rate polynomials; θ̇0, θ̈0 and the torques follow from the
    momentum equation and the inverse dynamics (:func:`solver.motion.motion_from_paths`), which is how
    the NLP defines them, so at the Radau points the torques are the NLP's controls.
    """

    k: Coefficients
    duration: float
    degree: int
    intervals: int
    nodes: FloatArray  # (6, N d + 1): angles [rad] and rates [rad/s]
    controls: FloatArray  # (2, N d): torques at the Radau points [N m]

    @property
    def kind(self) -> SegmentKind:
        """``SegmentKind.COLLOCATION`` once the enum has it; until then ``SegmentKind.QUARTIC``."""
        return SegmentKind.__members__.get("COLLOCATION", SegmentKind.QUARTIC)

    @property
    def q2_start(self) -> float:
        """q2 at the start [rad]."""
        return float(self.nodes[TH2, 0] - self.nodes[TH1, 0])

    @property
    def q2_end(self) -> float:
        """q2 at the end [rad]."""
        return float(self.nodes[TH2, -1] - self.nodes[TH1, -1])

    @property
    def theta0_end(self) -> float:
        """θ0 at the end [rad]."""
        return float(self.nodes[TH0, -1])

    @property
    def node_times(self) -> FloatArray:
        """The instants of the mesh nodes [s]."""
        return node_times(self.intervals, self.degree, self.duration)

    def _polys(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """State values (6, len) and their time derivatives at local instants ``t``."""
        scheme = _Scheme.radau(self.degree)
        step = self.duration / self.intervals
        scaled = np.clip(np.asarray(t, dtype=float), 0.0, self.duration) / step
        # an interval's end is its last Radau point: it belongs to that interval (as in the NLP)
        nearest = np.round(scaled)
        scaled = np.where(np.abs(scaled - nearest) <= 1e-9, nearest, scaled)
        kk = np.clip(np.ceil(scaled).astype(int) - 1, 0, self.intervals - 1)
        tau = scaled - kk
        values, slopes = scheme.basis(tau)
        idx = kk[:, None] * self.degree + np.arange(self.degree + 1)[None, :]
        local = self.nodes[:, idx]  # (6, len, d + 1)
        return np.einsum("slr,lr->sl", local, values), np.einsum("slr,lr->sl", local, slopes) / step

    def break_instants(self) -> FloatArray:
        """Both sides of each boundary between intervals [s]: the accelerations (the rate polynomials'
        slopes), hence the torques, jump there, and a peak may be one of these one-sided limits."""
        step = self.duration / self.intervals
        inner = np.arange(1, self.intervals) * step
        return np.concatenate([inner, inner + 2e-9 * step])  # an end belongs to its interval (_polys)

    def evaluate(self, t: FloatArray) -> Motion:
        """The motion at local instants ``t`` in [0, duration]."""
        t = np.asarray(t, dtype=float)
        val, der = self._polys(t)
        q2 = val[TH2] - val[TH1]
        return motion_from_paths(
            self.k,
            t,
            val[TH0],
            (val[TH1], val[R1], der[R1]),
            (q2, val[R2] - val[R1], der[R2] - der[R1]),
            np.cos(q2),
            np.sin(q2),
        )

    def path_momentum(self, t: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Momentum of the flown path at ``t`` (θ̇i the derivatives of the angle polynomials) [kg m²/s],
        and the sum of the magnitudes of its three terms (its scale)."""
        val, der = self._polys(np.asarray(t, dtype=float))
        c2 = np.cos(val[TH2] - val[TH1])
        k = self.k
        terms = (
            k.alpha0 * der[TH0],
            (k.alpha1 + k.alpha3 * c2) * der[TH1],
            (k.alpha2 + k.alpha3 * c2) * der[TH2],
        )
        return terms[0] + terms[1] + terms[2], np.abs(terms[0]) + np.abs(terms[1]) + np.abs(terms[2])


def segment_of(
    k: Coefficients, duration: float, settings: RefineSettings, z: FloatArray, n_nodes: int
) -> CollocationSegment:
    """The segment of the NLP solution ``z`` (rates unscaled)."""
    n_x = 6 * n_nodes
    nodes = z[:n_x].reshape((6, n_nodes), order="F").copy()
    nodes[[R0, R1, R2], :] /= duration
    controls = z[n_x:].reshape((2, n_nodes - 1), order="F").copy()
    return CollocationSegment(k, duration, settings.degree, settings.intervals, nodes, controls)


def warm_start(initial: Trajectory, times: FloatArray, duration: float) -> tuple[FloatArray, FloatArray]:
    """States (rates scaled by T) at the nodes and torques at the Radau points from ``initial``,
    its time axis stretched to ``duration``."""
    stretch = initial.duration / duration
    m = initial.evaluate(times * stretch)
    x0 = np.vstack(
        (
            m.theta0,
            m.theta1,
            m.theta2,
            m.d_theta0 * stretch * duration,
            m.d_theta1 * stretch * duration,
            m.d_theta2 * stretch * duration,
        )
    )
    u0 = np.vstack((m.tau1[1:], m.tau2[1:])) * stretch**2
    return np.asarray(x0, dtype=float), np.asarray(u0, dtype=float)
