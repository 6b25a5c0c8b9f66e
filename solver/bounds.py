"""Physical bounds on the base rotation Δθ0 = θ0_fin − θ0_in (paper section 3; docs/method.md fact 4).

The paper's bounds (eqs. 12–22, with the tighter (20)–(21)) hold for any path. The tight bounds hold
for every manoeuvre with θ1 monotonic (any rest-to-rest quintic step, and the three-step manoeuvre),
and every value in them is attained by a three-step manoeuvre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from solver.joint_limits import XBand
from solver.kinematics import JointConfig
from solver.model import System

__all__ = ["BaseRotationBounds", "BoundCheck", "Interval", "Side", "base_rotation_bounds", "narrowing"]

#: Tolerance [rad] within which a Δθ0 on a tight bound counts as attained.
BOUND_TOL = 1e-9


@dataclass(frozen=True)
class Interval:
    """A closed interval [lo, hi] (lo <= hi)."""

    lo: float
    hi: float

    @classmethod
    def spanning(cls, *values: float) -> Interval:
        """The smallest interval containing all ``values``."""
        return cls(min(values), max(values))

    def __add__(self, other: Interval) -> Interval:
        return Interval(self.lo + other.lo, self.hi + other.hi)

    def contains(self, value: float, tol: float = 0.0) -> bool:
        """True if lo − tol <= value <= hi + tol."""
        return self.lo - tol <= value <= self.hi + tol

    @property
    def width(self) -> float:
        """hi − lo."""
        return self.hi - self.lo


class Side(Enum):
    """Which side of an interval a value lies on."""

    INSIDE = "inside"
    BELOW = "below"
    ABOVE = "above"


@dataclass(frozen=True)
class BoundCheck:
    """Where a requested Δθ0 lies relative to the tight bounds, and by how much it misses [rad]."""

    side: Side
    excess: float
    delta_theta0: float
    tight: Interval

    @property
    def within(self) -> bool:
        """True if the request is within reach of a monotonic manoeuvre."""
        return self.side is Side.INSIDE

    def describe(self) -> str:
        """A readable sentence with the bound in degrees."""
        d = math.degrees
        if self.side is Side.INSIDE:
            return (
                f"Δθ0 = {d(self.delta_theta0):.6g}° lies within the tight bounds "
                f"[{d(self.tight.lo):.6g}°, {d(self.tight.hi):.6g}°]"
            )
        which = "lower" if self.side is Side.BELOW else "upper"
        extreme = self.tight.lo if self.side is Side.BELOW else self.tight.hi
        return (
            f"Δθ0 = {d(self.delta_theta0):.6g}° lies {d(self.excess):.6g}° beyond the {which} tight bound "
            f"{d(extreme):.6g}° (reachable: [{d(self.tight.lo):.6g}°, {d(self.tight.hi):.6g}°]); "
            "no manoeuvre with monotonic θ1 reaches it"
        )


@dataclass(frozen=True)
class BaseRotationBounds:
    """Bounds on Δθ0 for one pair of endpoints, all in radians.

    ``paper``: eqs. (15) + (19) with (20)–(21); ``tight``: fact 4, attained; ``delta_theta02``: the exact
    q2 contribution (fact 3); ``delta_theta1`` and ``delta_q2`` the endpoint differences.
    """

    paper: Interval
    tight: Interval
    delta_theta01: Interval
    delta_theta02: float
    delta_theta1: float
    delta_q2: float

    def check(self, delta_theta0: float, tol: float = BOUND_TOL) -> BoundCheck:
        """Classify ``delta_theta0`` against the tight bounds (within ``tol`` counts as inside)."""
        if delta_theta0 < self.tight.lo - tol:
            return BoundCheck(Side.BELOW, self.tight.lo - delta_theta0, delta_theta0, self.tight)
        if delta_theta0 > self.tight.hi + tol:
            return BoundCheck(Side.ABOVE, delta_theta0 - self.tight.hi, delta_theta0, self.tight)
        return BoundCheck(Side.INSIDE, 0.0, delta_theta0, self.tight)


def base_rotation_bounds(
    system: System, start: JointConfig, goal: JointConfig, band: XBand | None = None
) -> BaseRotationBounds:
    """The paper's and the tight bounds on Δθ0 for moving from ``start`` to ``goal`` (joint form).

    q2 is taken in (−π, π] at both ends and moves without wrapping, so it crosses 0 exactly when its
    sign changes and never crosses 180°. ``band``: the range of x = cos q2 the joint ranges and the
    keep-out disc allow (docs/method.md fact 8; None: [−1, 1]); f1 then ranges over [f1(hi), f1(lo)]
    in both bounds, and f2 over the cosines of the paper's (19)–(21) that lie in the band.
    """
    k = system.coefficients
    band = band if band is not None else XBand()
    d_theta1 = goal.theta1 - start.theta1
    q2_in, q2_fin = start.q2, goal.q2
    d_q2 = q2_fin - q2_in

    # Paper (14)-(15): f1 ranges over [f1(1), f1(-1)] whatever the path (over the band with limits).
    theta01 = Interval.spanning(k.f1(band.hi) * d_theta1, k.f1(band.lo) * d_theta1)
    # Paper (19)-(21): f2 over the cos q2 values the path may visit (within the band with limits:
    # docs/method.md fact 8; the endpoints lie in the band, so it only cuts the ends at ±1).
    c_in, c_fin = math.cos(q2_in), math.cos(q2_fin)
    crosses_zero = q2_in * q2_fin < 0.0
    c2_max = min(1.0 if crosses_zero else max(c_in, c_fin), max(band.hi, c_in, c_fin))
    c2_min = max(min(c_in, c_fin), min(band.lo, c_in, c_fin))
    paper02 = Interval.spanning(k.f2(c2_max) * d_q2, k.f2(c2_min) * d_q2)
    d02 = k.delta_theta02(q2_in, q2_fin)
    tight = Interval(theta01.lo + d02, theta01.hi + d02)
    return BaseRotationBounds(
        paper=theta01 + paper02,
        tight=tight,
        delta_theta01=theta01,
        delta_theta02=d02,
        delta_theta1=d_theta1,
        delta_q2=d_q2,
    )


def narrowing(plain: BaseRotationBounds, limited: BaseRotationBounds) -> str:
    """'narrow(s) the tight bounds from [..] to [..]' in degrees: what joint ranges do to them."""
    d = math.degrees
    return (
        f"narrow the tight bounds from [{d(plain.tight.lo):.6g}°, {d(plain.tight.hi):.6g}°] to "
        f"[{d(limited.tight.lo):.6g}°, {d(limited.tight.hi):.6g}°]"
    )
