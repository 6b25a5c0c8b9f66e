"""The pydantic models on their own: forms, defaults, the goal's attitude rules, strictness."""

from __future__ import annotations

import math
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pydantic import ValidationError

from schemas import (
    TABLE1,
    EndEffectorConfiguration,
    FeasibilityRequest,
    GoalEndEffectorConfiguration,
    GoalJointConfiguration,
    JointConfiguration,
    PlanRequest,
    ProblemDetail,
    SystemSpec,
)
from schemas.examples import FEASIBILITY_EXAMPLES, PLAN_EXAMPLES, SYSTEM_EXAMPLES
from solver import Method, Objective

JOINT = {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0}
GOAL = {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0}


def errors_of(data: dict[str, Any]) -> list[tuple[tuple[str | int, ...], str]]:
    """(location, type) of each validation error of a plan request."""
    with pytest.raises(ValidationError) as info:
        PlanRequest.model_validate(data)
    return [(tuple(e["loc"]), e["type"]) for e in info.value.errors()]


def test_defaults() -> None:
    """system Table 1, 10 s, min_peak_torque, auto, no limits, 201 samples."""
    r = PlanRequest.model_validate({"start": JOINT, "goal": GOAL})
    assert r.system == TABLE1
    assert (r.duration_s, r.objective, r.method, r.samples, r.b4) == (
        10.0,
        Objective.MIN_PEAK_TORQUE,
        Method.AUTO,
        201,
        None,
    )
    assert r.limits.torque_nm is None and r.limits.joint_rate_deg_s is None


def test_the_form_follows_end_effector_m() -> None:
    """A configuration with end_effector_m is end-effector form; else joint form."""
    r = PlanRequest.model_validate(
        {"start": {"theta0_deg": 0.0, "end_effector_m": [1.0, 0.5], "elbow": "negative"}, "goal": GOAL}
    )
    assert isinstance(r.start, EndEffectorConfiguration) and r.start.elbow.sign == -1
    assert isinstance(r.goal, GoalJointConfiguration)
    r = PlanRequest.model_validate(
        {"start": JOINT, "goal": {"theta0_deg": None, "end_effector_m": [1.0, 0.5], "elbow": "positive"}}
    )
    assert isinstance(r.start, JointConfiguration)
    assert isinstance(r.goal, GoalEndEffectorConfiguration) and r.goal.attitude_free


def test_goal_attitude_rules() -> None:
    """theta0_deg: a number, null (free) or absent with a window; never both; windows ordered."""
    free = PlanRequest.model_validate({"start": JOINT, "goal": {**GOAL, "theta0_deg": None}})
    assert free.goal.attitude_free and free.goal.theta0_window_deg is None
    window = {"theta1_deg": -60.0, "theta2_deg": 30.0, "theta0_window_deg": [-5.0, 5.0]}
    assert PlanRequest.model_validate({"start": JOINT, "goal": window}).goal.theta0_window_deg == [-5.0, 5.0]
    assert errors_of({"start": JOINT, "goal": {"theta1_deg": -60.0, "theta2_deg": 30.0}}) == [
        (("goal", "joint", "theta0_deg"), "missing")
    ]
    assert errors_of({"start": JOINT, "goal": {**window, "theta0_deg": 1.0}}) == [
        (("goal", "joint", "theta0_deg"), "attitude_conflict")
    ]
    assert errors_of({"start": JOINT, "goal": {**window, "theta0_window_deg": [5.0, -5.0]}}) == [
        (("goal", "joint", "theta0_window_deg"), "window_order")
    ]
    with pytest.raises(ValidationError):
        PlanRequest.model_validate({"start": {**JOINT, "theta0_deg": None}, "goal": GOAL})


def test_objective_rules() -> None:
    """fixed_b4 needs b4, other objectives refuse it, min_time needs torque limits."""
    assert errors_of({"start": JOINT, "goal": GOAL, "objective": "fixed_b4"}) == [(("b4",), "missing")]
    assert errors_of({"start": JOINT, "goal": GOAL, "b4": 1.0}) == [(("b4",), "unused_b4")]
    assert errors_of({"start": JOINT, "goal": GOAL, "objective": "min_time"}) == [
        (("limits", "torque_nm"), "missing")
    ]
    ok = PlanRequest.model_validate(
        {"start": JOINT, "goal": GOAL, "objective": "min_time", "limits": {"torque_nm": [1, 2]}}
    )
    assert ok.limits.torque_nm == [1.0, 2.0]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf, "1", True, None])
def test_numbers_are_strict_and_finite(bad: Any) -> None:
    """NaN, infinities, strings, booleans and null are refused where a number is required."""
    assert errors_of({"start": {**JOINT, "theta1_deg": bad}, "goal": GOAL})[0][0] == (
        "start",
        "joint",
        "theta1_deg",
    )


def test_unknown_fields_are_refused_everywhere() -> None:
    """extra="forbid" on every request model."""
    for data in (
        {"start": JOINT, "goal": GOAL, "extra": 1},
        {"start": {**JOINT, "extra": 1}, "goal": GOAL},
        {"start": JOINT, "goal": GOAL, "limits": {"extra": 1}},
        {
            "start": JOINT,
            "goal": GOAL,
            "system": {"bodies": SYSTEM_EXAMPLES["table1"]["value"]["bodies"], "x": 1},
        },
    ):
        assert [t for _, t in errors_of(data)] == ["extra_forbidden"]


def test_system_needs_three_bodies() -> None:
    """Two bodies or four are refused at system.bodies."""
    bodies = SYSTEM_EXAMPLES["table1"]["value"]["bodies"]
    for n in (2, 4):
        with pytest.raises(ValidationError) as info:
            SystemSpec.model_validate({"bodies": (bodies * 2)[:n]})
        assert info.value.errors()[0]["loc"] == ("bodies",)


def test_all_examples_validate() -> None:
    """Every example in the OpenAPI document is a valid request."""
    for example in PLAN_EXAMPLES.values():
        PlanRequest.model_validate(example["value"])
    for example in FEASIBILITY_EXAMPLES.values():
        FeasibilityRequest.model_validate(example["value"])
    for example in SYSTEM_EXAMPLES.values():
        SystemSpec.model_validate(example["value"])


def test_problem_detail_leaves_out_absent_members() -> None:
    """A problem without errors serialises without the optional members."""
    p = ProblemDetail(type="about:blank", title="Not Found", status=404, detail="x", code="not_found")
    assert set(p.model_dump(exclude_none=True)) == {"type", "title", "status", "detail", "code"}


@given(
    st.floats(min_value=-3600, max_value=3600),
    st.floats(min_value=-3600, max_value=3600),
    st.integers(min_value=2, max_value=20001),
)
def test_valid_numbers_round_trip(theta: float, other: float, samples: int) -> None:
    """Any in-range angles and sample counts validate and survive a JSON round trip unchanged."""
    data = {
        "start": {**JOINT, "theta0_deg": theta},
        "goal": {**GOAL, "theta1_deg": other},
        "samples": samples,
    }
    r = PlanRequest.model_validate(data)
    again = PlanRequest.model_validate_json(r.model_dump_json())
    assert again == r


def test_segment_kinds_are_the_solvers() -> None:
    """SegmentOut.kind is solver.SegmentKind: the document lists exactly the solver's kinds."""
    from app.main import create_app
    from app.settings import Settings
    from solver import SegmentKind

    components = create_app(Settings(warmup=False)).openapi()["components"]["schemas"]
    assert components["SegmentKind"]["enum"] == [k.value for k in SegmentKind]
    assert components["SegmentOut"]["properties"]["kind"]["$ref"].endswith("/SegmentKind")


def test_plan_response_has_an_optional_refinement() -> None:
    """refinement: {converged, message} or null (issue 11, item 6), absent from the required fields."""
    from schemas import PlanResponse, RefinementOut

    schema = PlanResponse.model_json_schema()
    assert "refinement" in schema["properties"] and "refinement" not in schema["required"]
    assert set(RefinementOut.model_fields) == {"converged", "message"}
