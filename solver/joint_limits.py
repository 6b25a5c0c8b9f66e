"""Joint ranges and the keep-out disc around the base (docs/method.md fact 8).

A q2 range on one elbow branch and a keep-out disc about the base CM are both a range of x = cos q2,
the :class:`XBand` every single-step check compares x with (the LP, the exact certificate, the exact b4
interval, the bounds, the three-step extremes, the NLPs). The shoulder range q1 = θ1 − θ0 involves
θ0(t): the NLPs carry it on their time grids and every plan is checked densely
(:func:`limit_margins`, :data:`DENSE_SAMPLES` instants).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from solver.polynomial import quintic
from solver.segments import ElbowSegment, LockedElbowSegment, QuarticSegment, Trajectory, q1_extent
from solver.transform import theta0_of_u

if TYPE_CHECKING:
    from solver.certificate import Certificate
    from solver.model import Coefficients, System
    from solver.polynomial import QuarticPath
    from solver.problem import Limits

__all__ = [
    "DENSE_SAMPLES",
    "LIMIT_TOL",
    "LimitMargins",
    "XBand",
    "keep_out_x",
    "limit_margins",
    "link_lengths",
    "path_q1",
    "shoulder_q1",
    "x_band",
    "x_range_margins",
]

#: Instants at which the q1 range is checked on every plan.
DENSE_SAMPLES = 20001
#: A plan may touch a limit within this much (rad for angles, m for the keep-out radius).
LIMIT_TOL = 1e-9


@dataclass(frozen=True)
class XBand:
    """The allowed range [lo, hi] of x = cos q2 along a motion (full: [−1, 1], no range and no disc)."""

    lo: float = -1.0
    hi: float = 1.0

    @property
    def is_full(self) -> bool:
        """True when nothing but |x| <= 1 applies."""
        return self.lo <= -1.0 and self.hi >= 1.0

    def contains(self, x: float, tol: float = 0.0) -> bool:
        """True if lo − tol <= x <= hi + tol."""
        return self.lo - tol <= x <= self.hi + tol

    def excess(self, x_min: float, x_max: float) -> float:
        """How far [x_min, x_max] reaches beyond the band (0 when inside)."""
        return max(0.0, self.lo - x_min, x_max - self.hi)


def link_lengths(system: System) -> tuple[float, float]:
    """(L1, L2) [m]: joint 1 to joint 2 (l1 + r1) and joint 2 to the end effector (l2 + r2)."""
    _, b1, b2 = system.bodies
    return b1.l + b1.r, b2.l + b2.r


def keep_out_x(system: System, radius: float) -> float:
    """The least x = cos q2 that keeps the end effector ``radius`` [m] from the base CM (fact 8):
    (ρ² − L1² − L2²)/(2 L1 L2); below −1 when every q2 does."""
    l1, l2 = link_lengths(system)
    return (radius * radius - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)


def x_band(system: System, limits: Limits) -> XBand:
    """The band of x the q2 range and the keep-out disc of ``limits`` allow (fact 8).

    On the branch q2 >= 0, x = cos q2 falls as q2 grows, so [q2_lo, q2_hi] is x ∈ [cos q2_hi, cos q2_lo];
    on q2 <= 0 it rises, x ∈ [cos q2_lo, cos q2_hi]. The disc raises the lower end to :func:`keep_out_x`.
    """
    lo, hi = -1.0, 1.0
    if limits.q2 is not None:
        q_lo, q_hi = limits.q2
        c_lo, c_hi = math.cos(q_lo), math.cos(q_hi)
        lo, hi = (c_hi, c_lo) if q_lo >= 0.0 else (c_lo, c_hi)
    if limits.keep_out_radius is not None:
        lo = max(lo, keep_out_x(system, limits.keep_out_radius))
    return XBand(max(-1.0, lo), min(1.0, hi))


@dataclass(frozen=True)
class LimitMargins:
    """The smallest distance of a motion to each joint range and to the keep-out circle.

    ``q1``, ``q2`` [rad]: min over the motion of the distance to the nearer end of the range (negative:
    outside by that much); ``keep_out`` [m]: min over the motion of the elbow's and the end effector's
    distance from the base CM, minus the radius. None where no such limit was given.
    """

    q1: float | None = None
    q2: float | None = None
    keep_out: float | None = None

    def broken(self, limits: Limits, tol: float = LIMIT_TOL) -> str:
        """What these margins break, with the limit and by how much, or '' (within ``tol``)."""
        d = math.degrees
        out = []
        for name, rng, margin in (("q1", limits.q1, self.q1), ("q2", limits.q2, self.q2)):
            if rng is not None and margin is not None and margin < -tol:
                out.append(
                    f"{name} leaves its range [{d(rng[0]):.6g}°, {d(rng[1]):.6g}°] by {d(-margin):.6g}°"
                )
        if limits.keep_out_radius is not None and self.keep_out is not None and self.keep_out < -tol:
            out.append(
                f"the arm comes {-self.keep_out:.6g} m inside the keep-out radius "
                f"{limits.keep_out_radius:.6g} m"
            )
        return "; ".join(out)


def _q1_range(trajectory: Trajectory, samples: int) -> tuple[float, float]:
    """min and max of q1 over the motion: exact for the steps with a closed form (elbow held, θ1 held:
    :func:`~solver.segments.q1_extent`), the others at ``samples`` instants each, ends included (the
    quartic step's q1 alone, :func:`path_q1`, not its whole motion: 20001 instants in ~0.4 ms)."""
    lo, hi = math.inf, -math.inf
    for seg in trajectory.segments:
        if isinstance(seg, LockedElbowSegment | ElbowSegment):
            a, b = q1_extent(seg)
        elif isinstance(seg, QuarticSegment):  # q1 alone, not the whole motion
            omega = seg.path.h * quintic(np.linspace(0.0, 1.0, samples))[0]
            q = path_q1(seg.k, seg.sigma, seg.path, omega)
            a, b = float(np.min(q)), float(np.max(q))
        else:
            q = seg.evaluate(np.linspace(0.0, seg.duration, samples)).q1
            a, b = float(np.min(q)), float(np.max(q))
        lo, hi = min(lo, a), max(hi, b)
    return lo, hi


def path_q1(k: Coefficients, sigma: int, path: QuarticPath, omega: Any) -> Any:
    """q1 = θ1 − θ0 [rad] along the quartic ``path`` on the branch ``sigma`` at ω."""
    return shoulder_q1(k, sigma, path.w_in + omega, path.u(omega), path.x(omega)[0])


def shoulder_q1(k: Coefficients, sigma: int, theta1: Any, u: Any, x: Any) -> Any:
    """q1 = θ1 − θ0 [rad] at θ1, u and x = cos q2 on the branch ``sigma`` (θ0 from u, A.4; numpy)."""
    c2 = np.clip(x, -1.0, 1.0)
    q2, s2 = sigma * np.arccos(c2), sigma * np.sqrt(1.0 - c2 * c2)  # sin q2 as the motion has it
    return theta1 - theta0_of_u(k, u, theta1 + q2, s2)


def _range_margin(values_lo: float, values_hi: float, rng: tuple[float, float]) -> float:
    return min(values_lo - rng[0], rng[1] - values_hi)


def limit_margins(
    system: System,
    limits: Limits,
    trajectory: Trajectory,
    certificate: Certificate,
    samples: int = DENSE_SAMPLES,
) -> LimitMargins:
    """The :class:`LimitMargins` of a planned motion.

    The q2 and keep-out margins follow from the certificate's range of x (q2 is monotonic in x on one
    branch, and the end effector's distance is √(L1² + L2² + 2 L1 L2 x)): exact for the steps with a
    closed form; a free-form step's q2 is also measured at ``samples`` instants, since it may leave the
    branch. The q1 margin is exact on the steps with a closed form and measured at ``samples`` instants
    of each other step, ends included.
    """
    q1 = None
    if limits.q1 is not None:
        q1 = _range_margin(*_q1_range(trajectory, samples), limits.q1)
    x_part = x_range_margins(system, limits, certificate.x_min, certificate.x_max)
    q2 = x_part.q2
    free = _free_form_q2_range(trajectory, samples) if limits.q2 is not None else None
    if limits.q2 is not None and q2 is not None and free is not None:  # a free-form step may leave the
        q2 = min(q2, _range_margin(*free, limits.q2))  # elbow's branch: q2 itself, not only cos q2
    return LimitMargins(q1, q2, x_part.keep_out)


def _free_form_q2_range(trajectory: Trajectory, samples: int) -> tuple[float, float] | None:
    """min and max of q2 = θ2 − θ1 over the free-form steps (the collocation's) at ``samples`` instants
    each, ends included; None when every step has a closed form. Those steps keep q2 on one branch,
    where x = cos q2 gives q2 exactly; a free-form step may pass q2 = 0 or ±π, where cos q2 does not."""
    lo, hi = math.inf, -math.inf
    for seg in trajectory.segments:
        if not isinstance(seg, LockedElbowSegment | ElbowSegment | QuarticSegment):
            q = seg.evaluate(np.linspace(0.0, seg.duration, samples)).q2
            lo, hi = min(lo, float(np.min(q))), max(hi, float(np.max(q)))
    return (lo, hi) if lo <= hi else None


def x_range_margins(system: System, limits: Limits, x_min: float, x_max: float) -> LimitMargins:
    """The q2 and keep-out :class:`LimitMargins` (exact) of a motion whose x = cos q2 spans
    [``x_min``, ``x_max``] (the q1 margin is None: it needs the motion's θ0)."""
    q2 = keep = None
    x_min = max(-1.0, min(1.0, x_min))
    x_max = max(-1.0, min(1.0, x_max))
    if limits.q2 is not None:
        if limits.q2[0] >= 0.0:  # q2 = acos x: the largest x is the smallest q2
            q2 = _range_margin(math.acos(x_max), math.acos(x_min), limits.q2)
        else:  # q2 = −acos x
            q2 = _range_margin(-math.acos(x_min), -math.acos(x_max), limits.q2)
    if limits.keep_out_radius is not None:
        l1, l2 = link_lengths(system)
        reach = math.sqrt(max(0.0, l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * x_min))
        keep = min(l1, reach) - limits.keep_out_radius
    return LimitMargins(None, q2, keep)
