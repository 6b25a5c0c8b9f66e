"""Requests the planner refuses: 422 problem details with the planner's reason, 503 on timeouts."""

from __future__ import annotations

import copy
import time
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from app import mapping
from app.main import create_app
from app.settings import Settings
from schemas.examples import PLAN_EXAMPLES

A = PLAN_EXAMPLES["A_min_peak_torque"]["value"]
PROBLEM = "application/problem+json"


def with_goal_theta0(theta0_deg: float, **extra: Any) -> dict[str, Any]:
    """Example A with another final attitude."""
    body: dict[str, Any] = copy.deepcopy(A)
    body["goal"]["theta0_deg"] = theta0_deg
    body.update(extra)
    return body


def problem(response: httpx.Response, status: int, code: str) -> dict[str, Any]:
    """The problem details of ``response``, checked for status, media type and code."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == PROBLEM
    body: dict[str, Any] = response.json()
    assert body["status"] == status
    assert body["code"] == code
    assert body["type"] == f"urn:ffplan:problem:{code}"
    assert body["title"] and body["detail"]
    return body


def test_outside_physical_bounds_carries_the_bounds(client: httpx.Client) -> None:
    """Δθ0 = 110° lies beyond the tight bound 86.03°: without cycles (allow_cycles false), 422
    outside_physical_bounds with bounds_deg."""
    far = with_goal_theta0(60.0, allow_cycles=False)
    body = problem(client.post("/v1/plan", json=far), 422, "outside_physical_bounds")
    assert body["bounds_deg"]["tight"] == pytest.approx([13.646997262917397, 86.02635701833388], abs=1e-6)
    assert len(body["bounds_deg"]["paper"]) == 2
    assert body["plan_status"] == "outside_physical_bounds"


def test_unreachable_pose_in_plan(client: httpx.Client) -> None:
    """An end effector outside the annulus: 422 unreachable_pose naming goal.end_effector_m."""
    body = copy.deepcopy(A)
    body["goal"] = {"theta0_deg": 0.0, "end_effector_m": [2.5, 0.0], "elbow": "negative"}
    out = problem(client.post("/v1/plan", json=body), 422, "unreachable_pose")
    assert [e["field"] for e in out["errors"]] == ["goal.end_effector_m"]
    assert out["errors"][0]["pointer"] == "/goal/end_effector_m"


def test_forced_single_step_without_one(client: httpx.Client) -> None:
    """θ0_fin = 33° is within the tight bounds but beyond one step's reach: single_step is refused."""
    out = problem(
        client.post("/v1/plan", json=with_goal_theta0(33.0, method="single_step")),
        422,
        "no_single_step_solution",
    )
    assert out["plan_status"] == "no_single_step_solution"
    auto = client.post("/v1/plan", json=with_goal_theta0(33.0))
    assert auto.status_code == 200 and auto.json()["method"] == "three_step"


def test_forced_single_step_with_elbow_sign_change(test_client: httpx.Client) -> None:
    """q2 changes sign: no single step exists; the planner's own reason is in plan_status."""
    body = {**PLAN_EXAMPLES["three_step"]["value"], "method": "single_step"}
    out = problem(test_client.post("/v1/plan", json=body), 422, "no_single_step_solution")
    assert out["plan_status"] == "elbow_sign_change"


def test_fixed_b4_that_violates_the_restriction(test_client: httpx.Client) -> None:
    """A b4 that breaks |x| <= 1, forced single step: 422 restriction_violated."""
    body = {**PLAN_EXAMPLES["A"]["value"], "b4": 500.0, "method": "single_step"}
    problem(test_client.post("/v1/plan", json=body), 422, "restriction_violated")


def test_solver_input_error_names_the_api_field(client: httpx.Client) -> None:
    """The solver refuses r0 != 0; the problem names system.bodies[0].r_m (API name, API path)."""
    body = copy.deepcopy(A)
    body["system"] = {
        "bodies": [
            {"mass_kg": 400.0, "inertia_kgm2": 66.67, "l_m": 1.0, "r_m": 0.2},
            {"mass_kg": 40.0, "inertia_kgm2": 3.33, "l_m": 0.5, "r_m": 0.5},
            {"mass_kg": 30.0, "inertia_kgm2": 2.5, "l_m": 0.5, "r_m": 0.5},
        ]
    }
    out = problem(client.post("/v1/plan", json=body), 422, "validation_error")
    assert [e["field"] for e in out["errors"]] == ["system.bodies[0].r_m"]


def test_solver_time_limit_gives_503() -> None:
    """IPOPT stopped by the CPU time limit (FFPLAN_SOLVER_TIME_LIMIT_S): 503 solver_timeout."""
    app = create_app(Settings(warmup=False, threads=1, solver_time_limit_s=1e-6))
    with TestClient(app) as tc:
        out = problem(tc.post("/v1/plan", json=A), 503, "solver_timeout")
        assert out["plan_status"] == "solver_timeout"
        assert tc.get("/healthz").status_code == 200


def test_request_wall_clock_limit_gives_503(monkeypatch: pytest.MonkeyPatch) -> None:
    """A solve still running at FFPLAN_REQUEST_TIMEOUT_S answers 503 solver_timeout at once."""
    real = mapping.plan

    def slow(*args: Any, **kwargs: Any) -> Any:
        """The real plan, one second late."""
        time.sleep(1.0)
        return real(*args, **kwargs)

    monkeypatch.setattr(mapping, "plan", slow)
    app = create_app(Settings(warmup=False, threads=1, request_timeout_s=0.2))
    with TestClient(app) as tc:
        t0 = time.perf_counter()
        problem(tc.post("/v1/plan", json=A), 503, "solver_timeout")
        assert time.perf_counter() - t0 < 0.9


def _fields(out: dict[str, Any]) -> list[str]:
    return [e["field"] for e in out.get("errors", [])]


def test_refusals_name_the_field_that_causes_them(client: httpx.Client) -> None:
    """A refusal caused by one field names it in errors: the goal's attitude (fixed or a window) for
    outside_physical_bounds (cycles not allowed) and no_single_step_solution, the limits for
    limits_infeasible."""
    far = with_goal_theta0(60.0, allow_cycles=False)
    out = problem(client.post("/v1/plan", json=far), 422, "outside_physical_bounds")
    assert _fields(out) == ["goal.theta0_deg"]
    assert out["errors"][0]["pointer"] == "/goal/theta0_deg" and out["errors"][0]["message"] == out["detail"]
    windowed = copy.deepcopy(A)
    del windowed["goal"]["theta0_deg"]
    windowed["goal"]["theta0_window_deg"] = [100.0, 120.0]
    windowed["allow_cycles"] = False
    out = problem(client.post("/v1/plan", json=windowed), 422, "outside_physical_bounds")
    assert _fields(out) == ["goal.theta0_window_deg"]
    out = problem(
        client.post("/v1/plan", json=with_goal_theta0(33.0, method="single_step")),
        422,
        "no_single_step_solution",
    )
    assert _fields(out) == ["goal.theta0_deg"]
    limited = {**A, "limits": {"torque_nm": [1e-3, 1e-3]}}
    out = problem(client.post("/v1/plan", json=limited), 422, "limits_infeasible")
    assert _fields(out) == ["limits.torque_nm"]


def test_refusals_of_no_single_field_name_none(test_client: httpx.Client) -> None:
    """q2 changes sign with a free final attitude: no single field is to blame, errors is absent."""
    body = copy.deepcopy({**PLAN_EXAMPLES["three_step"]["value"], "method": "single_step"})
    body["goal"]["theta0_deg"] = None
    out = problem(test_client.post("/v1/plan", json=body), 422, "no_single_step_solution")
    assert "errors" not in out
