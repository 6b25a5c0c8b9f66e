"""The planar free-floating robot: a base (body 0) and a two-link arm (bodies 1, 2).

Conventions follow the seed paper (Table 1, eqs. (4), (A.2)): body i has mass ``m``, inertia ``I``
about its own centre of mass, ``l`` = distance from joint i to its CM and ``r`` = distance from its CM
to joint i+1 (for body 2: to the end effector; for the base: from the base CM to joint 1). SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

from solver.errors import InputError
from solver.validation import check_real

__all__ = ["Body", "Coefficients", "System"]

_BODY_NAMES = ("base", "link 1", "link 2")


@dataclass(frozen=True)
class Body:
    """One rigid body: ``mass`` [kg] > 0, ``inertia`` [kg m²] > 0 about its CM, ``l``, ``r`` [m] >= 0."""

    mass: float
    inertia: float
    l: float  # noqa: E741 - the paper's name
    r: float


@dataclass(frozen=True)
class Coefficients:
    """Derived constants of a system (paper A.2 and eq. 4).

    ``alpha0..alpha3`` [kg m²] weigh the angular-momentum constraint
    α0 dθ0 + (α1 + α3 cos q2) dθ1 + (α2 + α3 cos q2) dθ2 = 0; ``a``, ``b``, ``c`` [m] give the end
    effector relative to the system CM; ``r_min``, ``r_max`` [m] bound its reachable annulus.
    """

    alpha0: float
    alpha1: float
    alpha2: float
    alpha3: float
    a: float
    b: float
    c: float
    r_min: float
    r_max: float

    def f1(self, c2: float) -> float:
        """dθ0/dθ1 with q2 held at cos q2 = ``c2`` (paper eq. 12): −(α1 + α2 + 2 α3 c2)/α0."""
        return -(self.alpha1 + self.alpha2 + 2.0 * self.alpha3 * c2) / self.alpha0

    def f2(self, c2: float) -> float:
        """dθ0/dq2 with θ1 held, at cos q2 = ``c2`` (paper eq. 16): −(α2 + α3 c2)/α0."""
        return -(self.alpha2 + self.alpha3 * c2) / self.alpha0

    def delta_theta02(self, q2_in: float, q2_fin: float) -> float:
        """The path-independent q2 part of the base rotation (docs/method.md fact 3) [rad]."""
        return -(self.alpha2 * (q2_fin - q2_in) + self.alpha3 * (math.sin(q2_fin) - math.sin(q2_in))) / (
            self.alpha0
        )


@dataclass(frozen=True)
class System:
    """A validated base + two-link arm. Construction refuses invalid parameters with :class:`InputError`.

    The planning method needs the arm mounted at the base CM (``bodies[0].r == 0``, hence a = 0);
    other systems are refused with a message saying so.
    """

    bodies: tuple[Body, Body, Body]

    def __post_init__(self) -> None:
        if not isinstance(self.bodies, tuple | list) or len(self.bodies) != 3:
            n = len(self.bodies) if isinstance(self.bodies, tuple | list) else self.bodies
            raise InputError("bodies", n, "exactly 3 bodies are needed: base, link 1, link 2")
        checked = []
        for i, body in enumerate(self.bodies):
            if not isinstance(body, Body):
                raise InputError(f"bodies[{i}]", body, "must be a Body")
            mass = check_real(f"bodies[{i}].mass", body.mass)
            inertia = check_real(f"bodies[{i}].inertia", body.inertia)
            length = check_real(f"bodies[{i}].l", body.l)
            reach = check_real(f"bodies[{i}].r", body.r)
            if mass <= 0.0:
                raise InputError(
                    f"bodies[{i}].mass", body.mass, f"the {_BODY_NAMES[i]}'s mass must be > 0 kg"
                )
            if inertia <= 0.0:
                raise InputError(
                    f"bodies[{i}].inertia", body.inertia, f"the {_BODY_NAMES[i]}'s inertia must be > 0 kg m²"
                )
            if length < 0.0:
                raise InputError(f"bodies[{i}].l", body.l, "lengths must be >= 0 m")
            if reach < 0.0:
                raise InputError(f"bodies[{i}].r", body.r, "lengths must be >= 0 m")
            checked.append(Body(mass, inertia, length, reach))
        if checked[0].r != 0.0:
            raise InputError(
                "bodies[0].r",
                self.bodies[0].r,
                "this method needs the arm mounted at the base CM (r0 = 0, so a = 0); "
                "the paper's transform has no closed form otherwise",
            )
        object.__setattr__(self, "bodies", (checked[0], checked[1], checked[2]))
        coeffs = self.coefficients
        if not (coeffs.b > 0.0 and coeffs.c > 0.0):
            raise InputError(
                "bodies",
                (coeffs.b, coeffs.c),
                "the arm must have non-zero reach: b and c (eq. 4) must both be > 0 m",
            )
        if coeffs.alpha3 <= 0.0:
            field = "bodies[2].l" if checked[2].l == 0.0 else "bodies[1].l"
            raise InputError(
                field,
                (self.bodies[2] if field == "bodies[2].l" else self.bodies[1]).l,
                "the coupling α3 (A.2) must be > 0: link 2's CM must be offset from joint 2 (l2 > 0) and "
                "joint 2 from the base CM (l1 + r1 > 0); the transform divides by α3",
            )

    @classmethod
    def table1(cls) -> System:
        """The paper's Table 1 system (the default)."""
        return cls(
            (
                Body(mass=400.0, inertia=66.67, l=1.0, r=0.0),
                Body(mass=40.0, inertia=3.33, l=0.5, r=0.5),
                Body(mass=30.0, inertia=2.50, l=0.5, r=0.5),
            )
        )

    @cached_property
    def coefficients(self) -> Coefficients:
        """α0..α3, a, b, c and the workspace radii of this system."""
        b0, b1, b2 = self.bodies
        m0, m1, m2 = b0.mass, b1.mass, b2.mass
        total = m0 + m1 + m2
        alpha0 = b0.inertia
        alpha1 = b1.inertia + (m0 * m1 * b1.l**2 + m1 * m2 * b1.r**2 + m0 * m2 * (b1.l + b1.r) ** 2) / total
        alpha2 = b2.inertia + m2 * (m0 + m1) * b2.l**2 / total
        alpha3 = (m1 * m2 * b1.r * b2.l + m0 * m2 * b2.l * (b1.l + b1.r)) / total
        a = b0.r * m0 / total
        b = (b1.r * (m0 + m1) + b1.l * m0) / total
        c = b2.l * (m0 + m1) / total + b2.r
        return Coefficients(alpha0, alpha1, alpha2, alpha3, a, b, c, abs(b - c), b + c)
