"""POST /v1/feasibility: the paper's examples against solver.feasibility, and unreachable poses."""

from __future__ import annotations

import math
from typing import Any

import httpx
import pytest

import solver
from schemas.examples import FEASIBILITY_EXAMPLES
from tests.app.reference import close, joint

FIELDS = {
    "delta_theta0_deg",
    "delta_theta1_deg",
    "delta_q2_deg",
    "bounds_deg",
    "within_bounds",
    "single_step",
    "three_step",
    "multi_step",
    "verdict",
    "reason",
}


def deg_pair(interval: solver.Interval | None) -> list[float] | None:
    """An interval in degrees."""
    return None if interval is None else [math.degrees(interval.lo), math.degrees(interval.hi)]


def assert_report_matches(body: dict[str, Any], report: solver.FeasibilityReport) -> None:
    """The HTTP answer carries the values of the solver's report."""
    assert set(body) == FIELDS
    if report.delta_theta0 is None:
        assert body["delta_theta0_deg"] is None
    else:
        assert close(body["delta_theta0_deg"], math.degrees(report.delta_theta0))
    assert close(body["delta_theta1_deg"], math.degrees(report.delta_theta1))
    assert close(body["delta_q2_deg"], math.degrees(report.delta_q2))
    assert close(body["bounds_deg"]["paper"], deg_pair(report.bounds.paper))
    assert close(body["bounds_deg"]["tight"], deg_pair(report.bounds.tight))
    assert body["within_bounds"] is report.within_bounds
    single = report.single_step
    assert body["single_step"]["feasible"] is single.feasible
    if single.theta0_final_range is None:
        assert body["single_step"]["theta0_final_range_deg"] is None
    else:
        assert close(body["single_step"]["theta0_final_range_deg"], deg_pair(single.theta0_final_range))
    if single.b4_range is None:
        assert body["single_step"]["b4_range"] is None
    else:
        assert close(body["single_step"]["b4_range"], [single.b4_range.lo, single.b4_range.hi])
    assert body["three_step"] == {"feasible": report.three_step_feasible}
    assert body["verdict"] == report.verdict.value
    assert body["reason"] == report.reason


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_paper_examples(client: httpx.Client, name: str) -> None:
    """Examples A, B, C answer what solver.feasibility says."""
    value = FEASIBILITY_EXAMPLES[name]["value"]
    response = client.post("/v1/feasibility", json=value)
    assert response.status_code == 200, response.text
    report = solver.feasibility(solver.System.table1(), joint(value["start"]), joint(value["goal"]))
    assert_report_matches(response.json(), report)
    assert response.json()["verdict"] == "single_step"


def test_free_attitude_has_no_b4_range(client: httpx.Client) -> None:
    """goal.theta0_deg null: Δθ0 and b4_range are null, θ0_fin range absolute."""
    value = FEASIBILITY_EXAMPLES["free_attitude"]["value"]
    body = client.post("/v1/feasibility", json=value).json()
    goal = joint({**value["goal"], "theta0_deg": 0.0})
    report = solver.feasibility(
        solver.System.table1(), joint(value["start"]), goal, goal_attitude=solver.AttitudeWindow.free()
    )
    assert_report_matches(body, report)
    assert body["delta_theta0_deg"] is None and body["single_step"]["b4_range"] is None


def test_window_and_three_step_verdicts(test_client: httpx.Client) -> None:
    """A window beyond one step's reach gives three_step; beyond the tight bounds, infeasible."""
    start = FEASIBILITY_EXAMPLES["A"]["value"]["start"]
    goal = {"theta1_deg": -60.0, "theta2_deg": 30.0}
    three = test_client.post(
        "/v1/feasibility", json={"start": start, "goal": {**goal, "theta0_window_deg": [32.0, 34.0]}}
    ).json()
    assert three["verdict"] == "three_step" and three["within_bounds"] is True
    far = test_client.post(
        "/v1/feasibility",
        json={"start": start, "goal": {**goal, "theta0_deg": 60.0}, "allow_cycles": False},
    ).json()
    assert far["verdict"] == "infeasible" and far["within_bounds"] is False
    assert far["three_step"]["feasible"] is False


def test_unreachable_pose_is_an_answer(client: httpx.Client) -> None:
    """An end effector out of reach: 200 with verdict infeasible and a reason naming the field."""
    response = client.post("/v1/feasibility", json=FEASIBILITY_EXAMPLES["unreachable"]["value"])
    assert response.status_code == 200, response.text
    body = response.json()
    assert set(body) == FIELDS
    assert body["verdict"] == "infeasible"
    assert body["within_bounds"] is False
    assert body["single_step"]["feasible"] is False and body["three_step"]["feasible"] is False
    assert "goal.end_effector_m" in body["reason"] and "annulus" in body["reason"]
    assert body["delta_theta0_deg"] == 50.0
    assert body["bounds_deg"] is None


def test_end_effector_form_matches_joint_form(test_client: httpx.Client) -> None:
    """A goal given by its end effector answers like the joint form it resolves to."""
    value = FEASIBILITY_EXAMPLES["A"]["value"]
    g = joint(value["goal"])
    x, y = solver.forward_kinematics(solver.System.table1(), g.theta0, g.theta1, g.theta2)
    ee_goal = {"theta0_deg": 0.0, "end_effector_m": [float(x), float(y)], "elbow": "positive"}
    body = test_client.post("/v1/feasibility", json={"start": value["start"], "goal": ee_goal}).json()
    expected = solver.feasibility(
        solver.System.table1(), joint(value["start"]), solver.EndEffectorConfig(0.0, float(x), float(y), 1)
    )
    assert_report_matches(body, expected)
