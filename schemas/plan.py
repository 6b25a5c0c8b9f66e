"""POST /v1/plan: the planning request and the planned manoeuvre."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import ConfigDict, Field, Strict, ValidationError, model_validator
from pydantic_core import InitErrorDetails, PydanticCustomError

from schemas._base import ApiModel, Integer, ResponseModel
from schemas.configuration import GoalConfiguration, StartConfiguration
from schemas.limits import LimitsSpec, MarginsOut
from schemas.system import TABLE1, SystemSpec
from solver import Method, Objective, SegmentKind

__all__ = [
    "B4_LIMIT",
    "MAX_SAMPLES",
    "PLAN_REQUEST_RULES",
    "BoundsDeg",
    "CertificateOut",
    "CycleOptions",
    "PlanRequest",
    "PlanResponse",
    "RefinementOut",
    "SegmentOut",
    "SolverOut",
    "TrajectoryOut",
]

#: Largest number of trajectory samples one request may ask for.
MAX_SAMPLES = 20001

#: Largest |b4| a request may give [kg m²/rad³]; /v1/feasibility reports b4 ranges clipped to it.
B4_LIMIT = 1e9


class CycleOptions(ApiModel):
    """Multi-cycle manoeuvres and what the goal's θ0 means (shared by plan and feasibility requests)."""

    allow_cycles: Annotated[bool, Strict()] = Field(
        default=True,
        description="Let method auto plan a multi-cycle manoeuvre (θ1 reversing) for a goal attitude beyond "
        "the tight bounds; false refuses it (outside_physical_bounds), as without cycles.",
    )
    max_sweep_deg: Annotated[float, Strict()] = Field(
        default=180.0,
        ge=0.001,
        le=360.0,
        allow_inf_nan=False,
        description="Largest travel of θ1 in any one step of a multi-cycle manoeuvre [deg], 0.001 to 360; "
        "bounds the rotation per cycle.",
    )
    attitude: Literal["angle", "orientation"] = Field(
        default="angle",
        description="angle: the goal's theta0_deg exactly; orientation: theta0_deg plus any multiple of "
        "360° (the cheapest is planned; theta0_final_deg says which, unwrapped).",
    )


def _error(loc: tuple[str, ...], kind: str, message: str, value: object) -> ValidationError:
    return ValidationError.from_exception_data(
        "PlanRequest", [InitErrorDetails(type=PydanticCustomError(kind, message), loc=loc, input=value)]
    )


def _objective_is(name: str) -> dict[str, Any]:
    return {"required": ["objective"], "properties": {"objective": {"const": name}}}


#: The rules joining a plan request's fields, in JSON Schema (PlanRequest._objective_needs enforces them):
#: fixed_b4 needs a number b4 and the paper's family, other objectives leave b4 null; refine needs
#: min_torque_squared; min_time needs limits.torque_nm.
PLAN_REQUEST_RULES: list[dict[str, Any]] = [
    {
        "if": _objective_is(Objective.FIXED_B4.value),
        "then": {
            "required": ["b4"],
            "properties": {"b4": {"type": "number"}, "u_degree": {"const": 4}, "w_extra": {"const": 0}},
        },
        "else": {"properties": {"b4": {"type": "null"}}},
    },
    {
        "if": {"required": ["refine"], "properties": {"refine": {"const": True}}},
        "then": _objective_is(Objective.MIN_TORQUE_SQUARED.value),
    },
    {
        "if": {"required": ["method"], "properties": {"method": {"const": Method.MULTI_STEP.value}}},
        "then": {"not": _objective_is(Objective.FIXED_B4.value)},
    },
    {
        "if": {"required": ["attitude"], "properties": {"attitude": {"const": "orientation"}}},
        "then": {
            "properties": {
                "goal": {
                    "not": {"required": ["theta0_window_deg"]},
                    "required": ["theta0_deg"],
                    "properties": {"theta0_deg": {"type": "number"}},
                }
            }
        },
    },
    {
        "if": _objective_is(Objective.MIN_TIME.value),
        "then": {
            "required": ["limits"],
            "properties": {
                "limits": {"required": ["torque_nm"], "properties": {"torque_nm": {"type": "array"}}}
            },
        },
    },
]


class PlanRequest(CycleOptions):
    """A planning request: from ``start`` to ``goal`` in ``duration_s`` seconds.

    Cross-field rules (also in the document, as ``allOf`` of if/then): objective fixed_b4 needs b4 (and
    u_degree 4, w_extra 0), the other objectives leave b4 null; refine needs min_torque_squared;
    min_time needs limits.torque_nm; method multi_step needs an objective other than fixed_b4. Attitude
    orientation needs the goal's theta0_deg, a number (not theta0_window_deg, not null).
    """

    model_config = ConfigDict(json_schema_extra=lambda schema: schema.update(allOf=PLAN_REQUEST_RULES))

    system: SystemSpec = Field(default=TABLE1, description="The robot; default: the paper's Table 1 system.")
    start: StartConfiguration = Field(description="Start configuration (joint or end-effector form).")
    goal: GoalConfiguration = Field(
        description="Goal configuration (joint or end-effector form); its theta0_deg may be null (free final "
        "attitude) or replaced by theta0_window_deg."
    )
    duration_s: Annotated[float, Strict()] = Field(
        default=10.0,
        ge=0.01,
        le=1e5,
        allow_inf_nan=False,
        description="Manoeuvre duration [s], 0.01 to 1e5 (ignored by objective min_time, which reports the "
        "shortest one).",
    )
    objective: Objective = Field(
        default=Objective.MIN_PEAK_TORQUE,
        description="What the optimiser minimises: min_peak_torque, min_torque_squared, min_time (needs "
        "limits.torque_nm) or fixed_b4 (needs b4).",
    )
    b4: Annotated[float, Strict()] | None = Field(
        default=None,
        ge=-B4_LIMIT,
        le=B4_LIMIT,
        allow_inf_nan=False,
        description=f"Leading coefficient b4 of the quartic u(w) [kg m²/rad³, w in rad], |b4| <= "
        f"{B4_LIMIT:g}; required by, and only allowed with, objective fixed_b4.",
    )
    method: Method = Field(
        default=Method.AUTO,
        description="auto (single step, else three steps, else cycles beyond the tight bounds), single_step "
        "(only one smooth step), three_step or multi_step (cycles, then a three-step final approach).",
    )
    limits: LimitsSpec = Field(
        default=LimitsSpec(), description="Actuator limits, joint ranges and the keep-out disc."
    )
    samples: Integer = Field(
        default=201,
        ge=2,
        le=MAX_SAMPLES,
        description=f"Number of evenly spaced trajectory samples returned, 2 to {MAX_SAMPLES}.",
    )
    u_degree: Integer = Field(
        default=4,
        ge=4,
        le=8,
        description="Degree n of the polynomial u(w) of a single step, 4 to 8 (n − 3 free coefficients); "
        "4 is the paper's quartic.",
    )
    w_extra: Integer = Field(
        default=0,
        ge=0,
        le=4,
        description="Free coefficients of w(t) = θ1(t) on top of the rest-to-rest quintic, 0 to 4 (degree "
        "5 + w_extra); 0 is the paper's quintic.",
    )
    refine: Annotated[bool, Strict()] = Field(
        default=False,
        description="Polish the polynomial plan by direct collocation of the free-floating dynamics "
        "(objective min_torque_squared only); the certificate is then the momentum residual, not exact. "
        "The collocation imposes the limits itself: when the polynomial plan breaks them (or they narrow "
        "the tight bounds past the request, or the solver gives up under them), it starts from the plan "
        "without limits, and the answer is the refusal if the refined plan breaks them too.",
    )

    @model_validator(mode="after")
    def _objective_needs(self) -> PlanRequest:
        if self.objective is Objective.FIXED_B4 and self.b4 is None:
            raise _error(("b4",), "missing", "Field required: objective fixed_b4 needs a value for b4", None)
        if self.objective is not Objective.FIXED_B4 and self.b4 is not None:
            raise _error(
                ("b4",), "unused_b4", "b4 is only used with objective fixed_b4; leave it null", self.b4
            )
        if self.objective is Objective.FIXED_B4 and (self.u_degree, self.w_extra) != (4, 0):
            raise _error(
                ("u_degree",),
                "paper_family_only",
                "objective fixed_b4 uses the paper's family: u_degree 4, w_extra 0",
                self.u_degree,
            )
        if self.refine and self.objective is not Objective.MIN_TORQUE_SQUARED:
            raise _error(("refine",), "refine_objective", "refine needs objective min_torque_squared", True)
        if self.attitude == "orientation" and (
            self.goal.theta0_window_deg is not None or self.goal.theta0_deg is None
        ):
            raise _error(
                ("attitude",), "orientation_window", "attitude orientation needs the goal's theta0_deg (a "
                "number), not theta0_window_deg nor a free attitude", self.attitude,
            )  # fmt: skip
        if self.method is Method.MULTI_STEP and self.objective is Objective.FIXED_B4:
            raise _error(
                ("method",), "multi_step_fixed_b4", "multi_step cannot use objective fixed_b4", "multi_step"
            )
        if self.objective is Objective.MIN_TIME and self.limits.torque_nm is None:
            raise _error(
                ("limits", "torque_nm"),
                "missing",
                "Field required: objective min_time needs torque limits",
                None,
            )
        return self


class BoundsDeg(ResponseModel):
    """Bounds on the base rotation Δθ0 = θ0_fin − θ0_in [deg]."""

    paper: list[float] = Field(description="The paper's bounds [lo, hi] [deg] (any path).")
    tight: list[float] = Field(
        description="The tight bounds [lo, hi] [deg]: attained, for every manoeuvre with θ1 monotonic."
    )


class CertificateOut(ResponseModel):
    """The exact range of x = cos q2 over the whole motion (the restriction |x| <= 1)."""

    x_min: float = Field(description="Smallest x = cos q2 along the motion (dimensionless).")
    x_max: float = Field(description="Largest x = cos q2 along the motion (dimensionless).")
    exact: bool = Field(description="True when computed from the polynomial's extrema, not from a grid.")


class SegmentOut(ResponseModel):
    """One rest-to-rest step of the manoeuvre."""

    kind: SegmentKind = Field(
        description="quartic: the paper's smooth step; locked_elbow: q2 held at q2* while θ1 moves; "
        "elbow: θ1 held while q2 moves; polynomial: a step of a richer family (u_degree, w_extra); "
        "collocation: a refined step."
    )
    start_s: float = Field(description="Start time of the step [s].")
    duration_s: float = Field(description="Duration of the step [s].")
    q2_start_deg: float = Field(description="Elbow angle q2 at the step's start [deg].")
    q2_end_deg: float = Field(description="Elbow angle q2 at the step's end [deg].")
    q2_star_deg: float | None = Field(
        description="The held elbow angle q2* [deg] of a locked_elbow step; null for the other kinds."
    )
    theta0_end_deg: float = Field(description="Base attitude θ0 at the step's end [deg].")


class TrajectoryOut(ResponseModel):
    """The motion at ``samples`` evenly spaced instants; every array has ``samples`` entries."""

    t_s: list[float] = Field(description="Instants [s], from 0 to duration_s.")
    theta0_deg: list[float] = Field(description="Base attitude θ0 [deg].")
    theta1_deg: list[float] = Field(description="Link 1 angle θ1 [deg].")
    theta2_deg: list[float] = Field(description="Link 2 angle θ2 [deg].")
    q1_deg: list[float] = Field(description="Shoulder joint angle q1 = θ1 − θ0 [deg].")
    q2_deg: list[float] = Field(description="Elbow joint angle q2 = θ2 − θ1 [deg].")
    q1_rate_deg_s: list[float] = Field(description="Shoulder joint rate q̇1 [deg/s].")
    q2_rate_deg_s: list[float] = Field(description="Elbow joint rate q̇2 [deg/s].")
    tau1_nm: list[float] = Field(description="Shoulder torque τ1 [N m].")
    tau2_nm: list[float] = Field(description="Elbow torque τ2 [N m].")
    x_e_m: list[float] = Field(description="End-effector x [m], relative to the system's centre of mass.")
    y_e_m: list[float] = Field(description="End-effector y [m], relative to the system's centre of mass.")


class SolverOut(ResponseModel):
    """What ran to produce the plan."""

    name: str = Field(description='Solver name: "closed_form" (no numerical solve) or "ipopt".')
    status: str = Field(description='The solver\'s own status string, e.g. "Solve_Succeeded" or "not_run".')
    iterations: int = Field(description="Solver iterations (0 for closed form).")
    solve_time_ms: float = Field(description="Solver wall time [ms].")


class RefinementOut(ResponseModel):
    """How the refinement (``refine: true``) ended."""

    converged: bool = Field(
        description="True when the collocation converged (the plan is refined); false: the plan is the "
        "unrefined polynomial one."
    )
    message: str = Field(description="The refinement's outcome, readable.")


class PlanResponse(ResponseModel):
    """A planned manoeuvre (status ok). Refusals are problem details (422/503), never a 200."""

    status: Literal["ok"] = Field(description='Always "ok" in a 200 answer.')
    method: Literal["single_step", "three_step", "multi_step"] = Field(
        description="How the manoeuvre is built."
    )
    duration_s: float = Field(description="Total duration [s] (for min_time: the shortest one).")
    theta0_final_deg: float = Field(description="Final base attitude θ0_fin [deg].")
    b4: float | None = Field(
        description="Leading coefficient b4 of the quartic u(w) [kg m²/rad³]; null for a three-step plan."
    )
    coefficients: list[float] = Field(
        description="[b_n, …, b1, b0] of u(w), n = u_degree (the paper's [b4, b3, b2, b1, b0]; w = θ1 in "
        "rad, u in kg m² rad); empty for a three-step or refined plan."
    )
    segments: list[SegmentOut] = Field(
        description="The steps, in order (one for a single step, up to three for three steps, every step "
        "of a multi-step plan)."
    )
    cycles: int = Field(description="Number of cycles of a multi-step plan (0 for the other methods).")
    cycle_rotation_deg: list[float] = Field(
        description="Base rotation of each cycle [deg] (the closed loop's ∮ f1 dθ1), in order; empty without "
        "cycles."
    )
    bounds_deg: BoundsDeg = Field(description="Bounds on Δθ0 = θ0_fin − θ0_in [deg].")
    certificate: CertificateOut = Field(
        description="Range of x = cos q2 over the motion: exact for polynomial plans; sampled (exact false) "
        "for a refined plan, whose own certificate is its momentum residual."
    )
    peak_torque_nm: list[float] = Field(description="Peak [|τ1|, |τ2|] [N m].")
    peak_joint_rate_deg_s: list[float] = Field(description="Peak [|q̇1|, |q̇2|] [deg/s].")
    margins: MarginsOut = Field(
        description="How close the motion comes to each joint range and to the keep-out circle (null "
        "where the request gives none)."
    )
    trajectory: TrajectoryOut = Field(description="The sampled motion.")
    solver: SolverOut = Field(description="Solver statistics.")
    refinement: RefinementOut | None = Field(
        default=None,
        description="For refine: true, whether the refinement converged; null when no refinement was asked.",
    )
