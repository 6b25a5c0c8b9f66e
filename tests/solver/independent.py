"""Independent reference computations for the numerical-core tests.

Everything here is written from the seed paper (eqs. 3, 4, 7, 10–12, 16, 23–25, A.2, A.3; Table 1) and from
``docs/method.md`` (the project's notes on the method), not from the code under test: the coefficients, the
end-effector map, a body-by-body model of the three bodies, the quartic u(w) solved as a 4x4 linear system,
numerical integrations of the momentum equation and a finite-difference Lagrangian. The only solver objects
used are the ones that must be driven (``System``, ``JointConfig``, ``Trajectory``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.integrate import solve_ivp

import solver
from solver import JointConfig, System
from solver.segments import Trajectory

FloatArray = npt.NDArray[np.float64]

#: A body as (mass [kg], inertia [kg m²], l [m], r [m]), the columns of the paper's Table 1.
BodyParams = tuple[float, float, float, float]
SystemParams = tuple[BodyParams, BodyParams, BodyParams]

#: The paper's Table 1 (body 0 = base, 1, 2 = links): m, I, l, r.
TABLE1: SystemParams = (
    (400.0, 66.67, 1.0, 0.0),
    (40.0, 3.33, 0.5, 0.5),
    (30.0, 2.50, 0.5, 0.5),
)


def deg(x: float) -> float:
    """Degrees to radians."""
    return math.radians(x)


@dataclass(frozen=True)
class Ref:
    """Reference coefficients of paper (A.2) and eq. (4)."""

    alpha0: float
    alpha1: float
    alpha2: float
    alpha3: float
    a: float
    b: float
    c: float

    def f1(self, c2: float) -> float:
        """Paper eq. (12): dθ0/dθ1 with q2 held."""
        return -(self.alpha1 + self.alpha2 + 2.0 * self.alpha3 * c2) / self.alpha0

    def f2(self, c2: float) -> float:
        """Paper eq. (16): dθ0/dq2 with θ1 held."""
        return -(self.alpha2 + self.alpha3 * c2) / self.alpha0

    def delta_theta02(self, q2_in: float, q2_fin: float) -> float:
        """∫ f2(cos q2) dq2 from q2_in to q2_fin (closed form; docs/method.md fact 3)."""
        return -(self.alpha2 * (q2_fin - q2_in) + self.alpha3 * (math.sin(q2_fin) - math.sin(q2_in))) / (
            self.alpha0
        )

    def tight(self, d_theta1: float, q2_in: float, q2_fin: float) -> tuple[float, float]:
        """docs/method.md fact 4: [min, max of f1(±1) Δθ1] + Δθ02."""
        e1, e2 = self.f1(1.0) * d_theta1, self.f1(-1.0) * d_theta1
        d02 = self.delta_theta02(q2_in, q2_fin)
        return min(e1, e2) + d02, max(e1, e2) + d02


def reference_coefficients(params: SystemParams) -> Ref:
    """α0..α3 from (A.2), a, b, c from the paper's expressions under eq. (4)."""
    (m0, i0, _, r0), (m1, i1, l1, r1), (m2, i2, l2, r2) = params
    total = m0 + m1 + m2
    return Ref(
        alpha0=i0,
        alpha1=i1 + (m0 * m1 * l1**2 + m1 * m2 * r1**2 + m0 * m2 * (l1 + r1) ** 2) / total,
        alpha2=i2 + m2 * (m0 + m1) * l2**2 / total,
        alpha3=(m1 * m2 * r1 * l2 + m0 * m2 * l2 * (l1 + r1)) / total,
        a=r0 * m0 / total,
        b=(r1 * (m0 + m1) + l1 * m0) / total,
        c=l2 * (m0 + m1) / total + r2,
    )


def make_system(params: SystemParams) -> System:
    """The solver's System for the given parameters."""
    bodies = tuple(solver.Body(mass=m, inertia=i, l=l_, r=r) for (m, i, l_, r) in params)
    return System((bodies[0], bodies[1], bodies[2]))


def end_effector(ref: Ref, theta0: float, theta1: float, theta2: float) -> tuple[float, float]:
    """Paper eq. (4)."""
    x = ref.a * math.cos(theta0) + ref.b * math.cos(theta1) + ref.c * math.cos(theta2)
    y = ref.a * math.sin(theta0) + ref.b * math.sin(theta1) + ref.c * math.sin(theta2)
    return x, y


# --------------------------------------------------------------------------------------------------
# A body-by-body model of the three bodies, with the system CM at the origin.


def _lever_matrix(params: SystemParams) -> FloatArray:
    """K with position_j = Σ_i K[j, i] e(θ_i) for the CMs of bodies 0, 1, 2 and the end effector (row 3),
    e(θ) = (cos θ, sin θ), chosen so that Σ m_j position_j = 0."""
    (m0, _, _, r0), (m1, _, l1, r1), (m2, _, l2, r2) = params
    total = m0 + m1 + m2
    # Relative to the base CM: joint 1 = r0 e0, CM1 = r0 e0 + l1 e1, CM2 = r0 e0 + (l1 + r1) e1 + l2 e2.
    rel = np.array(
        [
            [0.0, 0.0, 0.0],
            [r0, l1, 0.0],
            [r0, l1 + r1, l2],
            [r0, l1 + r1, l2 + r2],
        ]
    )
    base = -(m1 * rel[1] + m2 * rel[2]) / total  # the base CM, so that the system CM is the origin
    return np.asarray(rel + base, dtype=float)


def multibody_points(params: SystemParams, theta: FloatArray) -> FloatArray:
    """Positions (4 x 2): CM of base, link 1, link 2 and the end effector."""
    k = _lever_matrix(params)
    e = np.stack([np.cos(theta), np.sin(theta)], axis=1)  # 3 x 2
    return np.asarray(k @ e, dtype=float)


def multibody_energy_and_momentum(
    params: SystemParams, theta: FloatArray, d_theta: FloatArray
) -> tuple[float, float]:
    """Kinetic energy and angular momentum about the CM, body by body: Σ ½ m |v|² + ½ I ω², Σ m p×v + I ω."""
    k = _lever_matrix(params)
    e_perp = np.stack([-np.sin(theta), np.cos(theta)], axis=1)
    pos = multibody_points(params, theta)[:3]
    vel = (k @ (e_perp * d_theta[:, None]))[:3]
    masses = np.array([p[0] for p in params])
    inertias = np.array([p[1] for p in params])
    energy = 0.5 * float(np.sum(masses * np.sum(vel**2, axis=1)) + np.sum(inertias * d_theta**2))
    cross = pos[:, 0] * vel[:, 1] - pos[:, 1] * vel[:, 0]
    momentum = float(np.sum(masses * cross) + np.sum(inertias * d_theta))
    return energy, momentum


# --------------------------------------------------------------------------------------------------
# The paper's transformation (A.3) and the quartic (24), solved directly.


def uvw(ref: Ref, theta0: float, theta1: float, theta2: float) -> tuple[float, float, float]:
    """Paper (A.3)."""
    u = ref.alpha0 * theta0 + ref.alpha2 * theta2 - ref.alpha3 * math.sin(theta1 - theta2)
    v = ref.alpha1 + 2.0 * ref.alpha3 * math.cos(theta1 - theta2)
    return u, v, theta1


def quartic_coefficients(
    ref: Ref, start: JointConfig, goal_theta1: float, goal_theta2: float, theta0_fin: float, b4: float
) -> FloatArray:
    """[b4, b3, b2, b1, b0] of u(w) (paper 24) meeting u and v = −u' (paper 7, 25) at both ends.

    Solved in s = w − w_in (which leaves b4 unchanged), then expanded to absolute w.
    """
    u0, v0, w0 = uvw(ref, start.theta0, start.theta1, start.theta2)
    u1, v1, w1 = uvw(ref, theta0_fin, goal_theta1, goal_theta2)
    h = w1 - w0
    # unknowns c3, c2, c1, c0 of u = b4 s⁴ + c3 s³ + c2 s² + c1 s + c0
    mat = np.array(
        [
            [0.0, 0.0, 0.0, 1.0],  # u(0) = u0
            [h**3, h**2, h, 1.0],  # u(h) = u1
            [0.0, 0.0, 1.0, 0.0],  # u'(0) = −v0
            [3 * h**2, 2 * h, 1.0, 0.0],  # u'(h) = −v1
        ]
    )
    rhs = np.array([u0, u1 - b4 * h**4, -v0, -v1 - 4 * b4 * h**3])
    c3, c2, c1, c0 = np.linalg.solve(mat, rhs)
    shifted = np.polynomial.Polynomial([c0, c1, c2, c3, b4])
    absolute = shifted(np.polynomial.Polynomial([-w0, 1.0]))  # substitute s = w − w0
    coef = np.zeros(5)
    coef[: absolute.coef.size] = absolute.coef
    return np.asarray(coef[::-1], dtype=float)


def x_of_w(ref: Ref, coefficients: FloatArray, w: FloatArray) -> FloatArray:
    """x(w) = (v − α1)/(2 α3) with v = −u'(w) (paper 23, 25)."""
    b4, b3, b2, b1, _ = coefficients
    v = -(4 * b4 * w**3 + 3 * b3 * w**2 + 2 * b2 * w + b1)
    return np.asarray((v - ref.alpha1) / (2.0 * ref.alpha3), dtype=float)


def b4_interval_on_grid(
    ref: Ref,
    start: JointConfig,
    goal_theta1: float,
    goal_theta2: float,
    theta0_fin: float,
    n: int = 4001,
    band: tuple[float, float] = (-1.0, 1.0),
) -> tuple[float, float]:
    """The b4 keeping |x| <= 1 at n grid points of [w_in, w_fin] (x is affine in b4: docs/method.md fact 1).

    Returns (lo, hi); lo > hi means empty. Because the grid is a subset of the segment, an empty grid
    interval proves that no b4 works for this θ0_fin (a non-empty one does not prove the opposite).
    ``band``: keep x within [lo, hi] instead (joint ranges, docs/method.md fact 8).
    """
    w = np.linspace(start.theta1, goal_theta1, n)[1:-1]
    base = x_of_w(ref, quartic_coefficients(ref, start, goal_theta1, goal_theta2, theta0_fin, 0.0), w)
    one = x_of_w(ref, quartic_coefficients(ref, start, goal_theta1, goal_theta2, theta0_fin, 1.0), w)
    slope = one - base
    flat = slope == 0.0  # x does not depend on b4 there (e.g. at the midpoint of the segment)
    if np.any(base[flat] < band[0]) or np.any(base[flat] > band[1]):
        return math.inf, -math.inf
    s, b = slope[~flat], base[~flat]
    ends = np.stack([(band[0] - b) / s, (band[1] - b) / s])
    return float(np.max(np.min(ends, axis=0))), float(np.min(np.max(ends, axis=0)))


# --------------------------------------------------------------------------------------------------
# Numerical integration of the momentum equation (paper eq. 3).


def base_rate_from_arm(
    ref: Ref, theta1: FloatArray, theta2: FloatArray, d1: FloatArray, d2: FloatArray
) -> FloatArray:
    """θ̇0 from α0 θ̇0 + (α1 + α3 cos q2) θ̇1 + (α2 + α3 cos q2) θ̇2 = 0."""
    c2 = np.cos(theta2 - theta1)
    return np.asarray(
        -((ref.alpha1 + ref.alpha3 * c2) * d1 + (ref.alpha2 + ref.alpha3 * c2) * d2) / ref.alpha0
    )


def integrate_base_ivp(
    ref: Ref, trajectory: Trajectory, theta0_start: float, t_eval: FloatArray
) -> FloatArray:
    """θ0(t) by solve_ivp (DOP853, rtol = atol = 1e-11), driven by θ1, θ2 and their rates d_theta1, d_theta2
    from ``trajectory.evaluate``. Each segment is integrated on its own time range (the jerk may jump between
    segments)."""

    def rhs(t: float, y: FloatArray) -> list[float]:
        m = trajectory.evaluate(np.array([t]))
        return [float(base_rate_from_arm(ref, m.theta1, m.theta2, m.d_theta1, m.d_theta2)[0])]

    out = np.full(t_eval.shape, np.nan)
    theta0, t0 = theta0_start, 0.0
    for seg in trajectory.segments:
        t1 = t0 + seg.duration
        mask = (t_eval >= t0) & (t_eval <= t1)
        sol = solve_ivp(
            rhs,
            (t0, t1),
            [theta0],
            method="DOP853",
            rtol=1e-11,
            atol=1e-11,
            t_eval=t_eval[mask],
            dense_output=True,
        )
        assert sol.success, sol.message
        out[mask] = sol.y[0]
        theta0 = float(sol.sol(t1)[0])
        t0 = t1
    assert not np.any(np.isnan(out))
    return out


#: 16-point Gauss–Legendre rule on [0, 1].
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(16)
_GL_NODES = 0.5 * (_GL_NODES + 1.0)
_GL_WEIGHTS = 0.5 * _GL_WEIGHTS


def integrate_base_quadrature(
    ref: Ref, trajectory: Trajectory, theta0_start: float, panels: int = 200
) -> tuple[FloatArray, FloatArray]:
    """θ0 at the panel ends of each segment by composite 16-point Gauss–Legendre quadrature of θ̇0
    (vectorised; the momentum equation does not involve θ0, so integrating it is a quadrature)."""
    times = [np.array([0.0])]
    values = [np.array([theta0_start])]
    theta0, t0 = theta0_start, 0.0
    for seg in trajectory.segments:
        edges = np.linspace(t0, t0 + seg.duration, panels + 1)
        width = np.diff(edges)
        nodes = (edges[:-1, None] + width[:, None] * _GL_NODES[None, :]).ravel()
        m = trajectory.evaluate(nodes)
        rate = base_rate_from_arm(ref, m.theta1, m.theta2, m.d_theta1, m.d_theta2).reshape(panels, -1)
        increments = (rate * _GL_WEIGHTS[None, :]).sum(axis=1) * width
        times.append(edges[1:])
        values.append(theta0 + np.cumsum(increments))
        theta0 = float(values[-1][-1])
        t0 += seg.duration
    return np.concatenate(times), np.concatenate(values)


# --------------------------------------------------------------------------------------------------
# The Lagrangian check of the joint torques.


def kinetic_energy(ref: Ref, theta: FloatArray, d_theta: FloatArray) -> FloatArray:
    """T = ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos(θ2 − θ1) θ̇1 θ̇2) (docs/method.md; checked in test_model
    against the body-by-body model)."""
    return np.asarray(
        0.5
        * (
            ref.alpha0 * d_theta[0] ** 2
            + ref.alpha1 * d_theta[1] ** 2
            + ref.alpha2 * d_theta[2] ** 2
            + 2.0 * ref.alpha3 * np.cos(theta[2] - theta[1]) * d_theta[1] * d_theta[2]
        )
    )


def _state(trajectory: Trajectory, t: FloatArray) -> tuple[FloatArray, FloatArray]:
    m = trajectory.evaluate(t)
    return np.stack([m.theta0, m.theta1, m.theta2]), np.stack([m.d_theta0, m.d_theta1, m.d_theta2])


def generalized_forces_fd(ref: Ref, trajectory: Trajectory, t: FloatArray, dt: float = 1e-4) -> FloatArray:
    """Q_i = d/dt ∂T/∂θ̇_i − ∂T/∂θ_i (3 x len(t)), every derivative by central finite differences:
    ∂/∂θ̇ with step 0.1 (exact for a quadratic, up to rounding), ∂/∂θ with step 1e-5, d/dt with step ``dt``
    along the motion."""
    eps_v, eps = 0.1, 1e-5

    def momenta(tt: FloatArray) -> FloatArray:
        th, dth = _state(trajectory, tt)
        out = np.empty_like(dth)
        for i in range(3):
            step = np.zeros((3, 1))
            step[i] = eps_v
            out[i] = (kinetic_energy(ref, th, dth + step) - kinetic_energy(ref, th, dth - step)) / (2 * eps_v)
        return out

    p_dot = (momenta(t + dt) - momenta(t - dt)) / (2 * dt)
    th, dth = _state(trajectory, t)
    grad = np.empty_like(th)
    for i in range(3):
        step = np.zeros((3, 1))
        step[i] = eps
        grad[i] = (kinetic_energy(ref, th + step, dth) - kinetic_energy(ref, th - step, dth)) / (2 * eps)
    return np.asarray(p_dot - grad)


# --------------------------------------------------------------------------------------------------
# The paper's examples (section 4; joint form from docs/method.md, which reproduces the paper's bounds).


@dataclass(frozen=True)
class PaperCase:
    """One of the paper's examples: joint-form endpoints [deg], the paper's end-effector form
    (θ0 [deg], xE [m], yE [m], elbow), (Δθ1, Δq2) [deg], the paper's Δθ0 bounds [deg] and its b4."""

    name: str
    start_deg: tuple[float, float, float]
    goal_deg: tuple[float, float, float]
    start_ee: tuple[float, float, float, int]
    goal_ee: tuple[float, float, float, int]
    deltas_deg: tuple[float, float]
    paper_bounds_deg: tuple[float, float]
    b4: float


PAPER_CASES = {
    "A": PaperCase(
        "A", (-50.0, 30.0, 60.0), (0.0, -60.0, 30.0), (-50.0, 1.26, 1.28, 1), (0.0, 1.28, -0.29, 1),
        (-90.0, 60.0), (8.9, 91.8), -15.0,
    ),
    "B": PaperCase(
        "B", (0.0, 50.0, 40.0), (0.0, 80.0, -90.0), (0.0, 1.32, 1.31, -1), (0.0, 0.16, -0.09, -1),
        (30.0, -160.0), (-42.3, 45.2), 10.0,
    ),
    # The goal θ0 of C is f1(1)·45° (see paper_endpoints); the paper prints it rounded as −50.18°.
    "C": PaperCase(
        "C", (0.0, 0.0, 0.0), (math.nan, 45.0, 45.0), (0.0, 1.86, 0.0, 1), (-50.18, 1.32, 1.32, 1),
        (45.0, 0.0), (-50.2, -14.0), 0.0,
    ),
}  # fmt: skip


def joint(angles_deg: tuple[float, float, float]) -> JointConfig:
    """A JointConfig from degrees."""
    return JointConfig(*(deg(a) for a in angles_deg))


def paper_endpoints(name: str) -> tuple[JointConfig, JointConfig]:
    """The joint-form endpoints of case ``name``; for C the goal θ0 is the exact extreme f1(1)·45°, computed
    here from the α's of (A.2)."""
    case = PAPER_CASES[name]
    start = joint(case.start_deg)
    if name == "C":
        ref = reference_coefficients(TABLE1)
        return start, JointConfig(ref.f1(1.0) * deg(45.0), deg(45.0), deg(45.0))
    return start, joint(case.goal_deg)
