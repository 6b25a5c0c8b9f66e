"""Actuator limits have a physically meaningful range, stated in the OpenAPI document (issue 11, item 1).

Torque limits of 1e-160 N m used to overflow min_time's arithmetic (a 500 from /v1/plan and
/v1/plan/figure); at 1e-150 the answer was a 200 with a duration of 3.2e76 s.
"""

from __future__ import annotations

from typing import Any

import httpx
import pytest

from app.main import create_app
from app.settings import Settings
from schemas import JOINT_RATE_RANGE_DEG_S, TORQUE_RANGE_NM, PlanResponse, ProblemDetail
from schemas.examples import PLAN_EXAMPLES

A_BODY: dict[str, Any] = {k: v for k, v in PLAN_EXAMPLES["A"]["value"].items() if k != "b4"}


@pytest.mark.parametrize("torque", [1e-160, 1e-150, 1e-7, 2e6])
@pytest.mark.parametrize("path", ["/v1/plan", "/v1/plan/figure"])
def test_torque_limits_out_of_range_are_422_naming_the_field(
    client: httpx.Client, path: str, torque: float
) -> None:
    body = {**A_BODY, "objective": "min_time", "limits": {"torque_nm": [torque, 1.0]}}
    response = client.post(path, json=body)
    assert response.status_code == 422, response.text
    problem = ProblemDetail.model_validate_json(response.content)
    assert problem.code == "validation_error"
    assert problem.errors is not None
    assert [e.field for e in problem.errors] == ["limits.torque_nm[0]"]


def test_rate_limits_out_of_range_are_422(client: httpx.Client) -> None:
    body = {**A_BODY, "limits": {"joint_rate_deg_s": [1.0, 1e-9]}}
    problem = ProblemDetail.model_validate_json(client.post("/v1/plan", json=body).content)
    assert problem.errors is not None and [e.field for e in problem.errors] == ["limits.joint_rate_deg_s[1]"]


def _min_time(client: httpx.Client, torque: float) -> httpx.Response:
    return client.post(
        "/v1/plan", json={**A_BODY, "objective": "min_time", "limits": {"torque_nm": [torque, torque]}}
    )


@pytest.mark.parametrize("torque", [1e-5, 1e-3])
def test_small_torque_limits_plan_finite_durations(client: httpx.Client, torque: float) -> None:
    """Within the range, min_time answers finite plans that follow the time-scaling law: the same path
    flown in time T needs torques scaling as 1/T² (the dynamics are quadratic in the rates), so the
    shortest duration under |τ| <= τ_max scales as 1/sqrt(τ_max). Reference: the 1 N m plan."""
    unit = PlanResponse.model_validate_json(_min_time(client, 1.0).content)
    response = _min_time(client, torque)
    assert response.status_code == 200, response.text
    plan = PlanResponse.model_validate_json(response.content)
    assert plan.duration_s == pytest.approx(unit.duration_s / torque**0.5, rel=1e-2)
    assert max(plan.peak_torque_nm) <= torque * (1 + 1e-6)


def test_lowest_torque_limit_is_never_a_server_error(client: httpx.Client) -> None:
    """At the bottom of the range the answer is a plan or a problem (IPOPT may run out of iterations
    there: 503 solver_timeout), never a 500."""
    response = _min_time(client, TORQUE_RANGE_NM[0])
    assert response.status_code in (200, 503), response.text
    if response.status_code == 200:
        assert PlanResponse.model_validate_json(response.content).duration_s < 1e9


def test_the_document_states_the_ranges() -> None:
    schema = create_app(Settings(warmup=False)).openapi()["components"]["schemas"]["LimitsSpec"]
    torque = schema["properties"]["torque_nm"]["anyOf"][0]["items"]
    rate = schema["properties"]["joint_rate_deg_s"]["anyOf"][0]["items"]
    assert (torque["minimum"], torque["maximum"]) == TORQUE_RANGE_NM
    assert (rate["minimum"], rate["maximum"]) == JOINT_RATE_RANGE_DEG_S
