"""The atlas specification: the JSON a user writes (pydantic; units in the field names, as in the API).

An atlas is the product of a start set, a goal set and a set of attitude targets, each case asked of
:func:`solver.feasibility` or :func:`solver.plan`. A set is a grid (end-effector positions over a
region of the workspace on one elbow branch, or joint-angle ranges) or an explicit list. A grid axis is
one number, a list of numbers, or ``{"lo": .., "hi": .., "n": ..}`` (n evenly spaced values).
"""

from __future__ import annotations

import json
import math
from typing import Annotated, Any, Literal

import numpy as np
import numpy.typing as npt
from pydantic import Discriminator, Field, Strict, Tag, ValidationError, model_validator

from schemas import LimitsSpec, StartConfiguration, SystemSpec
from schemas._base import ApiModel, Degrees, FiniteFloat, Pair
from schemas.configuration import Elbow, Position
from schemas.system import TABLE1
from solver import Method, Objective

__all__ = [
    "DEFAULT_CHUNK_SIZE",
    "AtlasSpec",
    "AtlasSpecError",
    "Attitude",
    "Axis",
    "Compute",
    "DeltaAttitude",
    "EndEffectorGrid",
    "FeasibilityCompute",
    "FreeAttitude",
    "GoalList",
    "GoalSet",
    "JointGrid",
    "PlanCompute",
    "Range",
    "StartEndEffectorGrid",
    "StartJointGrid",
    "StartList",
    "StartSet",
    "WindowAttitude",
    "axis_values",
    "parse_spec",
]

#: Cases per chunk (one Dask task and one Parquet file each) unless the spec says otherwise.
DEFAULT_CHUNK_SIZE = 2000

#: Largest number of values on one grid axis.
MAX_AXIS = 100_000


class AtlasSpecError(ValueError):
    """An atlas specification that cannot be run; the message names the field, the value and the rule."""


class Range(ApiModel):
    """``n`` evenly spaced values from ``lo`` to ``hi`` (both included; n = 1 gives lo)."""

    lo: FiniteFloat = Field(description="First value (in the unit of the axis).")
    hi: FiniteFloat = Field(description="Last value, >= lo.")
    n: Annotated[int, Strict()] = Field(ge=1, le=MAX_AXIS, description=f"Number of values, 1 to {MAX_AXIS}.")

    @model_validator(mode="after")
    def _ordered(self) -> Range:
        if self.lo > self.hi:
            raise ValueError(f"needs lo <= hi (lo = {self.lo:g}, hi = {self.hi:g})")
        if not math.isfinite(self.hi - self.lo):  # the spacing of the values would be NaN
            raise ValueError(f"hi − lo must be a finite number (lo = {self.lo:g}, hi = {self.hi:g})")
        return self


def _axis_form(value: Any) -> str:
    if isinstance(value, list):
        return "values"
    if isinstance(value, dict | Range):
        return "range"
    return "value"


#: A grid axis: one number, a non-empty list of numbers, or a :class:`Range`.
Axis = Annotated[
    Annotated[FiniteFloat, Tag("value")]
    | Annotated[list[FiniteFloat], Field(min_length=1, max_length=MAX_AXIS), Tag("values")]
    | Annotated[Range, Tag("range")],
    Discriminator(_axis_form),
]


def axis_values(axis: Axis) -> npt.NDArray[np.float64]:
    """The values of a grid axis, in its unit."""
    if isinstance(axis, Range):
        return np.linspace(axis.lo, axis.hi, axis.n)
    if isinstance(axis, list):
        return np.asarray(axis, dtype=float)
    return np.asarray([axis], dtype=float)


# ---------------------------------------------------------------- goal sets (no attitude: see Attitude)


class EndEffectorGrid(ApiModel):
    """End-effector positions on the grid x_m × y_m, on one elbow branch."""

    kind: Literal["end_effector_grid"] = Field(description="End-effector grid.")
    x_m: Axis = Field(description="x of the end effector relative to the system's CM [m].")
    y_m: Axis = Field(description="y of the end effector relative to the system's CM [m].")
    elbow: Elbow = Field(description="Elbow branch: the sign of q2 = θ2 − θ1.")
    skip_outside: Annotated[bool, Strict()] = Field(
        default=False,
        description="Drop grid points outside the reachable annulus R_min <= r <= R_max (otherwise any "
        "such point is an error).",
    )


class JointGrid(ApiModel):
    """Link angles on the grid θ1 × θ2 (absolute angles)."""

    kind: Literal["joint_grid"] = Field(description="Joint-angle grid.")
    theta1_deg: Axis = Field(description="Absolute angle of link 1 [deg].")
    theta2_deg: Axis = Field(description="Absolute angle of link 2 [deg].")


class JointPoint(ApiModel):
    """A goal's link angles [deg]."""

    theta1_deg: Degrees = Field(description="Absolute angle of link 1 [deg].")
    theta2_deg: Degrees = Field(description="Absolute angle of link 2 [deg].")


class EndEffectorPoint(ApiModel):
    """A goal's end-effector position [m] and elbow branch."""

    end_effector_m: Position = Field(description="End-effector position [x, y] [m] relative to the CM.")
    elbow: Elbow = Field(description="Elbow branch: the sign of q2 = θ2 − θ1.")


def _point_form(value: Any) -> str:
    if isinstance(value, dict):
        return "end_effector" if "end_effector_m" in value else "joint"
    return "end_effector" if isinstance(value, EndEffectorPoint) else "joint"


#: A goal pose: end-effector form exactly when ``end_effector_m`` is present, as in the API.
GoalPoint = Annotated[
    Annotated[EndEffectorPoint, Tag("end_effector")] | Annotated[JointPoint, Tag("joint")],
    Discriminator(_point_form),
]


class GoalList(ApiModel):
    """An explicit list of goal poses (joint or end-effector form, without θ0: see ``attitude``)."""

    kind: Literal["list"] = Field(description="Explicit list.")
    configurations: list[GoalPoint] = Field(
        min_length=1, max_length=MAX_AXIS, description="The goal poses, at least one."
    )


GoalSet = Annotated[EndEffectorGrid | JointGrid | GoalList, Field(discriminator="kind")]
"""The goal set: positions only; the final attitude comes from the spec's ``attitude``."""


# ---------------------------------------------------------------- start sets


class StartEndEffectorGrid(EndEffectorGrid):
    """Start poses: base attitudes θ0 × end-effector positions x_m × y_m, on one elbow branch."""

    theta0_deg: Axis = Field(default=0.0, description="Start base attitude θ0 [deg] (default 0).")


class StartJointGrid(JointGrid):
    """Start poses: θ0 × θ1 × θ2 (absolute angles)."""

    theta0_deg: Axis = Field(default=0.0, description="Start base attitude θ0 [deg] (default 0).")


class StartList(ApiModel):
    """An explicit list of start configurations, in the HTTP API's forms."""

    kind: Literal["list"] = Field(description="Explicit list.")
    configurations: list[StartConfiguration] = Field(
        min_length=1, max_length=MAX_AXIS, description="The start configurations, at least one."
    )


StartSet = Annotated[StartEndEffectorGrid | StartJointGrid | StartList, Field(discriminator="kind")]
"""The start set: a grid or an explicit list."""


# ---------------------------------------------------------------- attitude targets


class DeltaAttitude(ApiModel):
    """Fixed final attitudes: θ0_fin = θ0_in + Δθ0 for each Δθ0 of the axis (one case each)."""

    kind: Literal["delta"] = Field(description="Δθ0 targets.")
    delta_theta0_deg: Axis = Field(description="Requested base rotations Δθ0 [deg].")


class WindowAttitude(ApiModel):
    """A free final attitude within θ0_in + [lo, hi]."""

    kind: Literal["window"] = Field(description="A window around the start attitude.")
    delta_theta0_window_deg: Pair = Field(description="[lo, hi] [deg] relative to θ0_in, lo <= hi.")

    @model_validator(mode="after")
    def _ordered(self) -> WindowAttitude:
        lo, hi = self.delta_theta0_window_deg
        if lo > hi:
            raise ValueError(f"delta_theta0_window_deg needs lo <= hi (got [{lo:g}, {hi:g}])")
        return self


class FreeAttitude(ApiModel):
    """A free final attitude (the planner chooses it; feasibility reports the reachable range)."""

    kind: Literal["free"] = Field(description="Free final attitude.")


Attitude = Annotated[DeltaAttitude | WindowAttitude | FreeAttitude, Field(discriminator="kind")]
"""What each goal asks of the final base attitude."""


# ---------------------------------------------------------------- what to compute


class FeasibilityCompute(ApiModel):
    """Ask :func:`solver.feasibility` of each case: verdict, bounds, θ0_fin range, b4 interval."""

    kind: Literal["feasibility"] = Field(description="Feasibility report.")


class PlanCompute(ApiModel):
    """Ask :func:`solver.plan` of each case: status, b4, θ0_fin, peak torques and rates, ∫τ², duration."""

    kind: Literal["plan"] = Field(description="Plan.")
    objective: Objective = Field(
        default=Objective.MIN_PEAK_TORQUE, description="What the optimiser minimises."
    )
    duration_s: Annotated[float, Strict()] = Field(
        default=10.0, ge=0.01, le=1e5, allow_inf_nan=False, description="Manoeuvre duration [s]."
    )
    b4: Annotated[float, Strict()] | None = Field(
        default=None, ge=-1e9, le=1e9, allow_inf_nan=False, description="b4, with objective fixed_b4 only."
    )
    method: Method = Field(default=Method.AUTO, description="auto, single_step or three_step.")
    limits: LimitsSpec = Field(default=LimitsSpec(), description="Actuator limits.")
    u_degree: Annotated[int, Strict()] = Field(default=4, ge=4, le=8, description="Degree of u(w), 4 to 8.")
    w_extra: Annotated[int, Strict()] = Field(default=0, ge=0, le=4, description="Extra w(t) terms, 0 to 4.")

    @model_validator(mode="after")
    def _objective_needs(self) -> PlanCompute:
        if (self.objective is Objective.FIXED_B4) != (self.b4 is not None):
            raise ValueError("b4 is needed by, and only allowed with, objective fixed_b4")
        if self.objective is Objective.MIN_TIME and self.limits.torque_nm is None:
            raise ValueError("objective min_time needs limits.torque_nm")
        return self


Compute = Annotated[FeasibilityCompute | PlanCompute, Field(discriminator="kind")]
"""What each case computes."""


class AtlasSpec(ApiModel):
    """A reachability atlas: every (start, goal, attitude target) of the three sets, one case each."""

    system: SystemSpec = Field(default=TABLE1, description="The robot; default: the paper's Table 1 system.")
    start: StartSet = Field(description="The start set (grid or list).")
    goal: GoalSet = Field(description="The goal set (grid or list; positions only).")
    attitude: Attitude = Field(
        default=FreeAttitude(kind="free"), description="Final-attitude targets: delta, window or free."
    )
    compute: Compute = Field(
        default=FeasibilityCompute(kind="feasibility"), description="feasibility (default) or plan."
    )
    chunk_size: Annotated[int, Strict()] = Field(
        default=DEFAULT_CHUNK_SIZE,
        ge=1,
        le=1_000_000,
        description="Cases per chunk (one task, one Parquet file); thousands keep the task overhead small.",
    )

    def canonical_json(self) -> str:
        """The spec as canonical JSON (sorted keys, every default spelled out): stored with the dataset
        and compared on a rerun."""
        return json.dumps(self.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))


#: Union tags pydantic puts in error locations; the field path leaves them out.
_TAGS = frozenset(
    {"end_effector_grid", "joint_grid", "list", "delta", "window", "free", "feasibility", "plan"}
    | {"value", "values", "range", "joint", "end_effector", "EndEffectorPoint", "JointPoint"}
)


def _location(loc: tuple[int | str, ...]) -> str:
    parts: list[str] = []
    for part in loc:
        if isinstance(part, int):
            parts.append(f"[{part}]")
        elif part not in _TAGS:
            parts.append(f".{part}" if parts else part)
    return "".join(parts) or "(spec)"


def parse_spec(text: str, where: str = "spec") -> AtlasSpec:
    """The spec in ``text`` (JSON); an :class:`AtlasSpecError` naming every invalid field otherwise.

    The case sets are checked against the system too (see :func:`atlas.cases.build_cases`)."""
    try:
        json.loads(text)
    except ValueError as error:
        raise AtlasSpecError(f"{where}: not valid JSON: {error}") from None
    try:
        return AtlasSpec.model_validate_json(text)
    except ValidationError as error:
        seen: dict[str, str] = {}
        for e in error.errors(include_url=False):
            field = _location(tuple(e["loc"]))
            message = e["msg"].removeprefix("Value error, ")
            value = json.dumps(e.get("input"), default=str)
            if len(value) > 60:
                value = value[:57] + "..."
            seen.setdefault(field, f"{field}: {message} (got {value})")
        raise AtlasSpecError(f"{where}: " + "; ".join(seen.values())) from None
