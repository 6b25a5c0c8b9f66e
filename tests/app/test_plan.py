"""POST /v1/plan through the test client and a live server: the paper's examples and the variants."""

from __future__ import annotations

import copy
import math
from typing import Any

import httpx
import pytest

import solver
from schemas.examples import PLAN_EXAMPLES, THETA0_EXAMPLE_C_DEG
from tests.app.reference import assert_plan_matches, close, direct_plan, joint

A = PLAN_EXAMPLES["A"]["value"]


def post_plan(client: httpx.Client, body: dict[str, Any]) -> httpx.Response:
    """POST /v1/plan."""
    return client.post("/v1/plan", json=body)


@pytest.mark.parametrize("name", ["A", "B", "C", "A_min_peak_torque"])
def test_paper_examples_answer_the_core_values(client: httpx.Client, name: str) -> None:
    """Examples A, B, C (the paper's b4) and A optimised carry exactly what solver.plan gives."""
    response = post_plan(client, PLAN_EXAMPLES[name]["value"])
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "application/json"
    assert_plan_matches(response.json(), direct_plan(name))


def test_example_c_holds_the_elbow(client: httpx.Client) -> None:
    """Example C is the locked-elbow step: q2 ≡ 0 and θ0_fin = f1(1)·45°."""
    body = post_plan(client, PLAN_EXAMPLES["C"]["value"]).json()
    assert body["segments"][0]["kind"] == "locked_elbow"
    assert body["segments"][0]["q2_star_deg"] == 0.0
    assert max(abs(v) for v in body["trajectory"]["q2_deg"]) == 0.0
    assert body["theta0_final_deg"] == pytest.approx(THETA0_EXAMPLE_C_DEG, abs=1e-9)
    assert body["b4"] == 0.0


def test_end_effector_start_matches_joint_start(test_client: httpx.Client) -> None:
    """A start given by its end effector plans like the joint form it resolves to."""
    k = solver.System.table1().coefficients
    start = joint(A["start"])
    x, y = solver.forward_kinematics(solver.System.table1(), start.theta0, start.theta1, start.theta2)
    body = copy.deepcopy(A)
    body["start"] = {"theta0_deg": -50.0, "end_effector_m": [float(x), float(y)], "elbow": "positive"}
    ee = post_plan(test_client, body)
    assert ee.status_code == 200, ee.text
    jf = post_plan(test_client, A).json()
    assert k.r_min < math.hypot(float(x), float(y)) < k.r_max
    assert close(ee.json()["trajectory"]["theta1_deg"], jf["trajectory"]["theta1_deg"])


def test_free_final_attitude(client: httpx.Client) -> None:
    """goal.theta0_deg null: the planner chooses θ0_fin (as solver.plan with AttitudeWindow.free())."""
    value = PLAN_EXAMPLES["free_attitude"]["value"]
    response = post_plan(client, value)
    assert response.status_code == 200, response.text
    goal = joint({**value["goal"], "theta0_deg": 0.0})
    expected = solver.plan(
        joint(value["start"]),
        goal,
        objective=solver.Objective.MIN_TORQUE_SQUARED,
        goal_attitude=solver.AttitudeWindow.free(),
    )
    assert_plan_matches(response.json(), expected)


def test_attitude_window_and_min_time(test_client: httpx.Client) -> None:
    """theta0_window_deg bounds θ0_fin; min_time under torque limits reports the shortest duration."""
    value = PLAN_EXAMPLES["attitude_window"]["value"]
    response = post_plan(test_client, value)
    assert response.status_code == 200, response.text
    body = response.json()
    assert -10.0 - 1e-6 <= body["theta0_final_deg"] <= 10.0 + 1e-6
    assert max(body["peak_torque_nm"]) <= 0.5 * (1 + 1e-6)
    expected = solver.plan(
        joint(value["start"]),
        joint({**value["goal"], "theta0_deg": 0.0}),
        objective=solver.Objective.MIN_TIME,
        limits=solver.Limits(torque=(0.5, 0.5)),
        goal_attitude=solver.AttitudeWindow(math.radians(-10.0), math.radians(10.0)),
    )
    assert_plan_matches(body, expected)


def test_three_step_plan_lists_its_segments(client: httpx.Client) -> None:
    """A three-step plan: no b4, no coefficients, the three steps with their durations and q2*."""
    value = PLAN_EXAMPLES["three_step"]["value"]
    response = post_plan(client, value)
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["method"] == "three_step"
    assert body["b4"] is None and body["coefficients"] == []
    kinds = [s["kind"] for s in body["segments"]]
    assert "locked_elbow" in kinds
    assert sum(s["duration_s"] for s in body["segments"]) == pytest.approx(body["duration_s"])
    expected = solver.plan(joint(value["start"]), joint(value["goal"]), method=solver.Method.THREE_STEP)
    assert_plan_matches(body, expected)


def test_samples_sets_every_array_length(test_client: httpx.Client) -> None:
    """Every trajectory array has ``samples`` entries, at both ends of the range."""
    for n in (2, 20001):
        body = post_plan(test_client, {**A, "samples": n}).json()
        assert {len(v) for v in body["trajectory"].values()} == {n}


def test_joint_rate_limit_in_degrees(test_client: httpx.Client) -> None:
    """Rate limits are given in deg/s: a limit below the plan's peak refuses it with limits_infeasible."""
    peak = post_plan(test_client, A).json()["peak_joint_rate_deg_s"]
    ok = post_plan(test_client, {**A, "limits": {"joint_rate_deg_s": [peak[0] * 1.01, peak[1] * 1.01]}})
    assert ok.status_code == 200, ok.text
    low = post_plan(test_client, {**A, "limits": {"joint_rate_deg_s": [peak[0] * 0.5, peak[1]]}})
    assert low.status_code == 422
    assert low.json()["code"] == "limits_infeasible"
