"""Limits of a request: actuator limits (torque, joint rate), the arm's joint ranges and the keep-out disc.

``RangeLimitsSpec`` (the ranges and the disc) is what ``/v1/feasibility`` takes; ``LimitsSpec`` adds the
actuator limits for ``/v1/plan``. Rules JSON Schema cannot express (lo < hi, a q2 range on one elbow
branch, the start and the goal inside every range and outside the disc, the elbow outside the disc) are
checked by the solver and refused with a 422 ``validation_error`` naming the field (``limits.q2_deg``, ...),
its value in the field's unit and the rule, with the error type ``limits_rule``.
"""

from __future__ import annotations

from typing import Annotated

from pydantic import Field, Strict

from schemas._base import ApiModel, Degrees, ResponseModel

__all__ = [
    "JOINT_RATE_RANGE_DEG_S",
    "Q2_LIMIT_DEG",
    "TORQUE_RANGE_NM",
    "LimitsSpec",
    "MarginsOut",
    "RangeLimitsSpec",
]

#: The physically meaningful torque limits [N m]: micro-newton-metres to mega-newton-metres. Beyond
#: them, min_time durations leave floating point (1e-160 N m overflowed before this range).
TORQUE_RANGE_NM = (1e-6, 1e6)
#: The meaningful joint rate limits [deg/s]: within the solver's [1e-6, 1e3] rad/s (solver.problem
#: RATE_RANGE), so that a schema-valid limit is never refused by the solver (1e-6 deg/s was).
JOINT_RATE_RANGE_DEG_S = (6e-5, 5.7e4)
#: The elbow angle q2 is measured in [−180°, 180°]; a q2 range lies inside it.
Q2_LIMIT_DEG = 180.0

Torque = Annotated[float, Strict(), Field(ge=TORQUE_RANGE_NM[0], le=TORQUE_RANGE_NM[1], allow_inf_nan=False)]
Rate = Annotated[
    float,
    Strict(),
    Field(ge=JOINT_RATE_RANGE_DEG_S[0], le=JOINT_RATE_RANGE_DEG_S[1], allow_inf_nan=False),
]
ElbowAngle = Annotated[float, Strict(), Field(ge=-Q2_LIMIT_DEG, le=Q2_LIMIT_DEG, allow_inf_nan=False)]
Metres = Annotated[float, Strict(), Field(ge=0.0, allow_inf_nan=False)]


class RangeLimitsSpec(ApiModel):
    """The arm's joint ranges and the keep-out disc around the base; null (or absent): none."""

    q1_deg: Annotated[list[Degrees], Field(min_length=2, max_length=2)] | None = Field(
        default=None,
        description="Range [lo, hi] of the shoulder angle q1 = θ1 − θ0 [deg] along the whole motion, "
        "lo < hi, each within ±3600°; the start's q1 (and the goal's, when its θ0 is fixed) must lie "
        "inside. Checked at 20001 instants of every plan. Rules JSON Schema cannot express (lo < hi, the "
        "endpoints inside) are refused with a 422 on limits.q1_deg (error type limits_rule).",
    )
    q2_deg: Annotated[list[ElbowAngle], Field(min_length=2, max_length=2)] | None = Field(
        default=None,
        description="Range [lo, hi] of the elbow angle q2 = θ2 − θ1 [deg] along the whole motion, lo < hi, "
        "each within [−180°, 180°], on one elbow branch: inside [0, 180] (elbow positive) or [−180, 0] "
        "(elbow negative), the branch of the start and the goal, whose q2 must lie inside. Kept exactly "
        "(the certificate). Rules JSON Schema cannot express (lo < hi, one branch, the endpoints' branch "
        "and q2 inside) are refused with a 422 on limits.q2_deg (error type limits_rule).",
    )
    keep_out_radius_m: Metres | None = Field(
        default=None,
        description="Radius [m] >= 0 of a disc about the base's centre of mass that the elbow and the end "
        "effector stay out of along the whole motion (kept exactly). The elbow is always l1 + r1 (link "
        "1's length) from it: a larger radius, or one the start's or the goal's end effector is inside, "
        "is refused with a 422 on limits.keep_out_radius_m (error type limits_rule).",
    )


class LimitsSpec(RangeLimitsSpec):
    """Actuator limits, joint ranges and the keep-out disc; null (or absent) means unlimited."""

    torque_nm: Annotated[list[Torque], Field(min_length=2, max_length=2)] | None = Field(
        default=None,
        description=f"Torque limits [|τ1|, |τ2|] [N m], each from {TORQUE_RANGE_NM[0]:g} to "
        f"{TORQUE_RANGE_NM[1]:g}; needed by objective min_time.",
    )
    joint_rate_deg_s: Annotated[list[Rate], Field(min_length=2, max_length=2)] | None = Field(
        default=None,
        description=f"Joint rate limits [|q̇1|, |q̇2|] [deg/s], each from {JOINT_RATE_RANGE_DEG_S[0]:g} to "
        f"{JOINT_RATE_RANGE_DEG_S[1]:g}.",
    )


class MarginsOut(ResponseModel):
    """How close the motion comes to each range and to the keep-out circle (negative: outside)."""

    q1_deg: float | None = Field(
        description="Smallest distance of q1 to the nearer end of limits.q1_deg over the motion [deg] "
        "(measured at 20001 instants); null without a q1 range."
    )
    q2_deg: float | None = Field(
        description="Smallest distance of q2 to the nearer end of limits.q2_deg over the motion [deg] "
        "(exact); null without a q2 range."
    )
    keep_out_m: float | None = Field(
        description="Smallest distance of the elbow and the end effector from the base's centre of mass, "
        "minus limits.keep_out_radius_m [m] (exact); null without a keep-out disc."
    )
