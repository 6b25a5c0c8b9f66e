"""The robot: three rigid bodies (base, link 1, link 2) and the constants derived from them."""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, Strict

from schemas._base import ApiModel, ResponseModel

__all__ = ["TABLE1", "BodySpec", "DerivedConstants", "SystemResponse", "SystemSpec"]

Mass = Annotated[float, Strict(), Field(ge=1e-3, le=1e7, allow_inf_nan=False)]
Inertia = Annotated[float, Strict(), Field(ge=1e-6, le=1e9, allow_inf_nan=False)]
Length = Annotated[float, Strict(), Field(ge=0.0, le=100.0, allow_inf_nan=False)]


class BodySpec(ApiModel):
    """One rigid body of the robot (paper Table 1 conventions)."""

    mass_kg: Mass = Field(description="Mass of the body [kg], from 0.001 to 1e7.")
    inertia_kgm2: Inertia = Field(
        description="Moment of inertia about the body's own centre of mass [kg m²], from 1e-6 to 1e9."
    )
    l_m: Length = Field(
        description="Distance from joint i to the body's centre of mass [m], 0 to 100 "
        "(for the base: not used by the method)."
    )
    r_m: Length = Field(
        description="Distance from the body's centre of mass to joint i+1 [m], 0 to 100 (for link 2: "
        "to the end effector). The base's r_m must be 0: the method needs the arm mounted at the "
        "base's centre of mass."
    )


class SystemSpec(ApiModel):
    """A planar free-floating robot: base (body 0) and a two-link arm (bodies 1 and 2)."""

    bodies: list[BodySpec] = Field(
        min_length=3,
        max_length=3,
        description="Exactly three bodies, in order: base, link 1, link 2.",
    )

    @classmethod
    def table1(cls) -> SystemSpec:
        """The paper's Table 1 system (the default)."""
        return TABLE1


TABLE1 = SystemSpec(
    bodies=[
        BodySpec(mass_kg=400.0, inertia_kgm2=66.67, l_m=1.0, r_m=0.0),
        BodySpec(mass_kg=40.0, inertia_kgm2=3.33, l_m=0.5, r_m=0.5),
        BodySpec(mass_kg=30.0, inertia_kgm2=2.50, l_m=0.5, r_m=0.5),
    ]
)


class DerivedConstants(ResponseModel):
    """Constants derived from the bodies (paper A.2 and eq. 4)."""

    alpha0_kgm2: float = Field(description="α0 [kg m²], weight of dθ0 in the momentum constraint.")
    alpha1_kgm2: float = Field(description="α1 [kg m²], weight of dθ1 in the momentum constraint.")
    alpha2_kgm2: float = Field(description="α2 [kg m²], weight of dθ2 in the momentum constraint.")
    alpha3_kgm2: float = Field(description="α3 [kg m²], weight of the cos q2 coupling terms.")
    a_m: float = Field(description="a [m]: end-effector offset carried by the base angle θ0 (eq. 4).")
    b_m: float = Field(description="b [m]: end-effector offset carried by the link 1 angle θ1 (eq. 4).")
    c_m: float = Field(description="c [m]: end-effector offset carried by the link 2 angle θ2 (eq. 4).")
    r_min_m: float = Field(description="R_min = |b − c| [m]: inner radius of the reachable annulus.")
    r_max_m: float = Field(description="R_max = b + c [m]: outer radius of the reachable annulus.")


class SystemResponse(ResponseModel):
    """A system and its derived constants."""

    system: SystemSpec = Field(description="The system's bodies, as validated.")
    derived: DerivedConstants = Field(description="The constants derived from the bodies.")
