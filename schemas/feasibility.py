"""POST /v1/feasibility: can a request be flown, and how?"""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from schemas._base import ResponseModel
from schemas.configuration import GoalConfiguration, StartConfiguration
from schemas.limits import RangeLimitsSpec
from schemas.plan import BoundsDeg, CycleOptions
from schemas.system import TABLE1, SystemSpec

__all__ = ["FeasibilityRequest", "FeasibilityResponse", "MultiStepOut", "SingleStepOut", "ThreeStepOut"]


class FeasibilityRequest(CycleOptions):
    """The endpoints of a manoeuvre (the same fields as a plan request's system, start and goal, its
    allow_cycles, max_sweep_deg and attitude, and the ranges of its limits)."""

    system: SystemSpec = Field(default=TABLE1, description="The robot; default: the paper's Table 1 system.")
    start: StartConfiguration = Field(description="Start configuration (joint or end-effector form).")
    goal: GoalConfiguration = Field(
        description="Goal configuration (joint or end-effector form); its theta0_deg may be null (free final "
        "attitude) or replaced by theta0_window_deg."
    )
    limits: RangeLimitsSpec = Field(
        default=RangeLimitsSpec(),
        description="The joint ranges and the keep-out disc (a plan request's limits without its torque and "
        "rate limits): the bounds and the single-step range are reported with them applied.",
    )


class SingleStepOut(ResponseModel):
    """What one smooth step can do."""

    feasible: bool = Field(description="True when one smooth step reaches the goal (within its window).")
    theta0_final_range_deg: list[float] | None = Field(
        description="Range [lo, hi] of final attitudes θ0_fin [deg] (absolute, not Δ) that one single step "
        "reaches (within the goal's window, if any); null when none is known."
    )
    b4_range: list[float] | None = Field(
        description="Feasible interval [lo, hi] of b4 [kg m²/rad³] for the requested θ0_fin, within the "
        "|b4| <= 1e9 that POST /v1/plan accepts (so every value in it can be asked for); null when θ0_fin "
        "is free or no single step reaches it with such a b4."
    )


class ThreeStepOut(ResponseModel):
    """What the three-step manoeuvre can do."""

    feasible: bool = Field(description="True when a three-step manoeuvre reaches the goal.")


class MultiStepOut(ResponseModel):
    """What multi-cycle manoeuvres can do."""

    feasible: bool = Field(description="True when some number of cycles reaches the goal.")
    cycles: int | None = Field(
        description="The least number of cycles that reaches the goal (0 within the tight bounds); null when "
        "none does or cycles are not allowed."
    )
    max_rotation_per_cycle_deg: float | None = Field(
        description="Largest base rotation of one cycle [deg] for the system, the elbow range and "
        "max_sweep_deg; null when cycles are not allowed or a pose is unreachable."
    )


class FeasibilityResponse(ResponseModel):
    """The feasibility report. An unreachable pose is an answer (verdict infeasible), not an error."""

    delta_theta0_deg: float | None = Field(
        description="Requested base rotation Δθ0 = θ0_fin − θ0_in [deg]; null when the final "
        "attitude is free or a window."
    )
    delta_theta1_deg: float | None = Field(
        description="Link 1 rotation Δθ1 [deg]; null when a pose is unreachable."
    )
    delta_q2_deg: float | None = Field(
        description="Elbow rotation Δq2 [deg]; null when a pose is unreachable."
    )
    bounds_deg: BoundsDeg | None = Field(
        description="Bounds on Δθ0 [deg] (paper and tight); null when a pose is unreachable."
    )
    within_bounds: bool = Field(description="True when the requested Δθ0 (or window) meets the tight bounds.")
    single_step: SingleStepOut = Field(description="What one smooth step can do.")
    three_step: ThreeStepOut = Field(description="What the three-step manoeuvre can do.")
    multi_step: MultiStepOut = Field(description="What multi-cycle manoeuvres can do.")
    verdict: Literal["single_step", "three_step", "multi_step", "infeasible"] = Field(
        description="How the request can be flown: one smooth step, three steps, cycles (beyond the tight "
        "bounds), or not at all."
    )
    reason: str = Field(description="A readable sentence explaining the verdict.")
