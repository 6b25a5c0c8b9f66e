"""The robot: three rigid bodies (base, link 1, link 2) and the constants derived from them."""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import ConfigDict, Field, Strict, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from schemas._base import ApiModel, ResponseModel

__all__ = ["MIN_ARM_LENGTH_M", "TABLE1", "BodySpec", "DerivedConstants", "SystemResponse", "SystemSpec"]

#: The shortest arm length that counts as non-zero [m]: the method needs reach b > 0 and coupling
#: α3 > 0 (A.2), i.e. link 2's l_m > 0 and link 1's l_m + r_m > 0; below a micrometre they underflow.
MIN_ARM_LENGTH_M = 1e-6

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


#: What each body adds to BodySpec, by position (JSON Schema prefixItems, enforced by SystemSpec).
_BODY_RULES: tuple[dict[str, Any], ...] = (
    {"properties": {"r_m": {"maximum": 0.0}}, "description": "The base: r_m must be 0."},
    {
        "anyOf": [
            {"properties": {"l_m": {"minimum": MIN_ARM_LENGTH_M}}},
            {"properties": {"r_m": {"minimum": MIN_ARM_LENGTH_M}}},
        ],
        "description": f"Link 1: l_m or r_m at least {MIN_ARM_LENGTH_M:g} m (joint 2 off the base CM).",
    },
    {
        "properties": {"l_m": {"minimum": MIN_ARM_LENGTH_M}},
        "description": f"Link 2: l_m at least {MIN_ARM_LENGTH_M:g} m (its CM off joint 2).",
    },
)


def _system_schema(schema: dict[str, Any]) -> None:
    """The bodies by position: BodySpec each, with the rules of the base and of each link."""
    bodies = schema["properties"]["bodies"]
    bodies["prefixItems"] = [{"allOf": [dict(bodies["items"]), rule]} for rule in _BODY_RULES]


def _body_error(index: int, name: str, kind: str, message: str, value: object) -> InitErrorDetails:
    return InitErrorDetails(type=PydanticCustomError(kind, message), loc=("bodies", index, name), input=value)


class SystemSpec(ApiModel):
    """A planar free-floating robot: base (body 0) and a two-link arm (bodies 1 and 2)."""

    model_config = ConfigDict(json_schema_extra=_system_schema)

    bodies: list[BodySpec] = Field(
        min_length=3,
        max_length=3,
        description="Exactly three bodies, in order: base, link 1, link 2. The base's r_m must be 0 (the "
        f"arm is mounted at its CM); the arm needs reach: link 2's l_m >= {MIN_ARM_LENGTH_M:g} m, and link "
        f"1's l_m or r_m >= {MIN_ARM_LENGTH_M:g} m (so that b, c and α3 are > 0).",
    )

    def __hash__(self) -> int:
        """The hash of the bodies (frozen, like the model). Hashable, the ``TABLE1`` default of
        the requests is shared by pydantic rather than deep-copied into every request (~0.03 ms)."""
        return hash(tuple(self.bodies))

    @model_validator(mode="after")
    def _arm_rules(self) -> SystemSpec:
        base, link1, link2 = self.bodies
        errors: list[InitErrorDetails] = []
        if base.r_m != 0.0:
            errors.append(
                _body_error(
                    0,
                    "r_m",
                    "base_offset",
                    "the base's r_m must be 0: the arm is mounted at its CM",
                    base.r_m,
                )
            )
        if link1.l_m < MIN_ARM_LENGTH_M and link1.r_m < MIN_ARM_LENGTH_M:
            errors.append(
                _body_error(
                    1,
                    "l_m",
                    "arm_reach",
                    f"link 1 needs l_m or r_m >= {MIN_ARM_LENGTH_M:g} m: joint 2 must be off the base CM "
                    "(reach b and coupling α3 > 0)",
                    link1.l_m,
                )
            )
        if link2.l_m < MIN_ARM_LENGTH_M:
            errors.append(
                _body_error(
                    2,
                    "l_m",
                    "arm_reach",
                    f"link 2 needs l_m >= {MIN_ARM_LENGTH_M:g} m: its CM must be off joint 2 "
                    "(coupling α3 > 0)",
                    link2.l_m,
                )
            )
        if errors:
            raise ValidationError.from_exception_data("SystemSpec", errors)
        return self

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
