"""Robot configurations in the two forms a request may use: joint form and end-effector form.

A start configuration fixes the base attitude θ0. A goal configuration may instead leave it free
(``theta0_deg: null``) or free within a window (``theta0_window_deg: [lo, hi]``). The form is chosen
by the presence of ``end_effector_m``.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Discriminator, Field, Strict, Tag, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from schemas._base import ANGLE_LIMIT_DEG, ApiModel, Degrees

__all__ = [
    "CONFIGURATION_TAGS",
    "GOAL_ATTITUDE_RULE",
    "Elbow",
    "EndEffectorConfiguration",
    "GoalConfiguration",
    "GoalEndEffectorConfiguration",
    "GoalJointConfiguration",
    "JointConfiguration",
    "StartConfiguration",
]

#: The tags of the configuration unions; validation errors drop them from the field path.
CONFIGURATION_TAGS = frozenset({"joint", "end_effector"})

Coordinate = Annotated[float, Strict(), Field(ge=-1e3, le=1e3, allow_inf_nan=False)]
Position = Annotated[list[Coordinate], Field(min_length=2, max_length=2)]
Window = Annotated[list[Degrees], Field(min_length=2, max_length=2)]


class Elbow(StrEnum):
    """The elbow branch: the sign of the relative elbow angle q2 = θ2 − θ1."""

    POSITIVE = "positive"
    NEGATIVE = "negative"

    @property
    def sign(self) -> Literal[1, -1]:
        """+1 for positive, −1 for negative."""
        return 1 if self is Elbow.POSITIVE else -1


_THETA0 = "Base attitude θ0 [deg], absolute."
_THETA1 = "Absolute angle of link 1, θ1 [deg]."
_THETA2 = "Absolute angle of link 2, θ2 [deg] (the elbow angle is q2 = θ2 − θ1)."
_EE = "End-effector position [x, y] [m] relative to the system's centre of mass, each within ±1000 m."
_ELBOW = "Elbow branch: the sign of q2 = θ2 − θ1 (positive: q2 >= 0, negative: q2 <= 0)."
_GOAL_THETA0 = (
    "Final base attitude θ0_fin [deg]; null leaves it free (the planner chooses it). Omit it only when "
    "theta0_window_deg is given."
)


class JointConfiguration(ApiModel):
    """Joint form: the absolute angles of base, link 1 and link 2."""

    theta0_deg: Degrees = Field(description=_THETA0)
    theta1_deg: Degrees = Field(description=_THETA1)
    theta2_deg: Degrees = Field(description=_THETA2)


class EndEffectorConfiguration(ApiModel):
    """End-effector form: the base attitude, the end-effector position and the elbow branch."""

    theta0_deg: Degrees = Field(description=_THETA0)
    end_effector_m: Position = Field(description=_EE)
    elbow: Elbow = Field(description=_ELBOW)


def _field_error(loc: str, kind: str, message: str, value: Any) -> ValidationError:
    return ValidationError.from_exception_data(
        "GoalConfiguration",
        [InitErrorDetails(type=PydanticCustomError(kind, message), loc=(loc,), input=value)],
    )


#: The rule joining the goal's attitude fields, in JSON Schema: theta0_deg (a number or null) or a
#: theta0_window_deg array, not both a number and an array. (lo <= hi cannot be written in JSON Schema:
#: the window's description states it.)
GOAL_ATTITUDE_RULE: dict[str, Any] = {
    "if": {"required": ["theta0_window_deg"], "properties": {"theta0_window_deg": {"type": "array"}}},
    "then": {"properties": {"theta0_deg": {"type": "null"}}},
    "else": {"required": ["theta0_deg"]},
}


class _GoalAttitude(ApiModel):
    """The goal's attitude fields and the rule joining them."""

    model_config = ConfigDict(json_schema_extra=GOAL_ATTITUDE_RULE)

    theta0_deg: Degrees | None = Field(default=None, description=_GOAL_THETA0)
    theta0_window_deg: Window | None = Field(
        default=None,
        description=f"Final base attitude window [lo, hi] [deg], lo <= hi, |value| <= {ANGLE_LIMIT_DEG:g}°: "
        "θ0_fin is left free within it. Give it instead of theta0_deg (or with theta0_deg null). "
        "The order lo <= hi is a rule JSON Schema cannot express: a reversed window is refused (422, "
        "error type window_order).",
    )

    @model_validator(mode="after")
    def _one_attitude(self) -> _GoalAttitude:
        window = self.theta0_window_deg
        if window is not None:
            if self.theta0_deg is not None:
                raise _field_error(
                    "theta0_deg",
                    "attitude_conflict",
                    "give either theta0_deg or theta0_window_deg, not both",
                    self.theta0_deg,
                )
            if window[0] > window[1]:
                raise _field_error("theta0_window_deg", "window_order", "needs lo <= hi", window)
        elif "theta0_deg" not in self.model_fields_set:
            raise _field_error(
                "theta0_deg",
                "missing",
                "Field required: a final attitude [deg], null for a free one, or theta0_window_deg instead",
                None,
            )
        return self

    @property
    def attitude_free(self) -> bool:
        """True when θ0_fin is left to the planner (null or a window)."""
        return self.theta0_deg is None


class GoalJointConfiguration(_GoalAttitude):
    """Joint-form goal: link angles, and a fixed, free or windowed final base attitude."""

    theta1_deg: Degrees = Field(description=_THETA1)
    theta2_deg: Degrees = Field(description=_THETA2)


class GoalEndEffectorConfiguration(_GoalAttitude):
    """End-effector-form goal: position and elbow branch, and a fixed, free or windowed final attitude."""

    end_effector_m: Position = Field(description=_EE)
    elbow: Elbow = Field(description=_ELBOW)


def _form(value: Any) -> str:
    """Which form a configuration is given in: end-effector form exactly when it has ``end_effector_m``."""
    if isinstance(value, dict):
        return "end_effector" if "end_effector_m" in value else "joint"
    if isinstance(value, EndEffectorConfiguration | GoalEndEffectorConfiguration):
        return "end_effector"
    return "joint"


StartConfiguration = Annotated[
    Annotated[JointConfiguration, Tag("joint")] | Annotated[EndEffectorConfiguration, Tag("end_effector")],
    Discriminator(_form),
]
"""A start configuration: joint form, or end-effector form when ``end_effector_m`` is present."""

GoalConfiguration = Annotated[
    Annotated[GoalJointConfiguration, Tag("joint")]
    | Annotated[GoalEndEffectorConfiguration, Tag("end_effector")],
    Discriminator(_form),
]
"""A goal configuration: joint form, or end-effector form when ``end_effector_m`` is present."""
