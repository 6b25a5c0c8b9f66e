"""The OpenAPI document and the server agree on what is valid (issue 11, item 7).

Each case is judged twice: by the document (the request body's schema, with a JSON Schema 2020-12
validator, jsonschema_rs) and by the live service (422 validation_error or not). Before the fix the
document allowed goals without an attitude, arms without reach, and b4 ranges that /v1/plan refused.
"""

from __future__ import annotations

import copy
from typing import Any

import httpx
import jsonschema_rs
import pytest

from app.main import create_app
from app.settings import Settings
from schemas import B4_LIMIT, FeasibilityResponse
from schemas.examples import PLAN_EXAMPLES

A_BODY: dict[str, Any] = PLAN_EXAMPLES["A"]["value"]
GOAL = {"theta1_deg": -60.0, "theta2_deg": 30.0}
TABLE1 = [
    {"mass_kg": 400.0, "inertia_kgm2": 66.67, "l_m": 1.0, "r_m": 0.0},
    {"mass_kg": 40.0, "inertia_kgm2": 3.33, "l_m": 0.5, "r_m": 0.5},
    {"mass_kg": 30.0, "inertia_kgm2": 2.5, "l_m": 0.5, "r_m": 0.5},
]


def _system(index: int, **changes: float) -> dict[str, Any]:
    bodies = copy.deepcopy(TABLE1)
    bodies[index].update(changes)
    return {"bodies": bodies}


#: (name, body, valid): plan requests near each rule's edge.
CASES: list[tuple[str, dict[str, Any], bool]] = [
    ("goal without attitude", {**A_BODY, "goal": GOAL}, False),
    ("goal with free attitude", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                                 "goal": {**GOAL, "theta0_deg": None}}, True),
    ("goal with window only", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                               "goal": {**GOAL, "theta0_window_deg": [-5.0, 5.0]}}, True),
    ("window and null attitude", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                                  "goal": {**GOAL, "theta0_deg": None, "theta0_window_deg": [-5, 5]}}, True),
    ("window and attitude", {**A_BODY, "goal": {**GOAL, "theta0_deg": 0.0, "theta0_window_deg": [-5.0, 5.0]}},
     False),
    ("null window and attitude", {**A_BODY, "goal": {**GOAL, "theta0_deg": 0.0, "theta0_window_deg": None}},
     True),
    ("base offset", {**A_BODY, "system": _system(0, r_m=0.5)}, False),
    ("link 1 without reach", {**A_BODY, "system": _system(1, l_m=0.0, r_m=0.0)}, False),
    ("link 1 reach by r_m", {**A_BODY, "system": _system(1, l_m=0.0, r_m=0.5)}, True),
    ("link 2 CM on joint 2", {**A_BODY, "system": _system(2, l_m=0.0)}, False),
    ("link 2 CM barely off joint 2", {**A_BODY, "system": _system(2, l_m=1e-6)}, True),
    ("integral float samples", {**A_BODY, "samples": 51.0}, True),
    ("fractional samples", {**A_BODY, "samples": 51.5}, False),
    ("fixed_b4 without b4", {k: v for k, v in A_BODY.items() if k != "b4"}, False),
    ("b4 without fixed_b4", {**A_BODY, "objective": "min_peak_torque"}, False),
    ("fixed_b4 with a richer family", {**A_BODY, "u_degree": 6}, False),
    ("refine without min_torque_squared", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                                           "refine": True}, False),
    ("min_time without torque limits", {**A_BODY, "objective": "min_time", "b4": None}, False),
    ("min_time with torque limits", {**A_BODY, "objective": "min_time", "b4": None,
                                     "limits": {"torque_nm": [1.0, 1.0]}}, True),
    ("orientation with a free attitude", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                                          "attitude": "orientation", "goal": {**GOAL, "theta0_deg": None}},
     False),
    ("orientation with an attitude", {**A_BODY, "objective": "min_peak_torque", "b4": None,
                                      "attitude": "orientation", "goal": {**GOAL, "theta0_deg": 10.0}}, True),
    ("joint ranges and keep-out", {**A_BODY, "limits": {"q1_deg": [-120, 120], "q2_deg": [20, 100],
                                                        "keep_out_radius_m": 0.5}}, True),
    ("null ranges", {**A_BODY, "limits": {"q1_deg": None, "q2_deg": None, "keep_out_radius_m": None}}, True),
    ("q2 range at ±180°", {**A_BODY, "limits": {"q2_deg": [0, 180]}}, True),
    ("q2 range beyond 180°", {**A_BODY, "limits": {"q2_deg": [20, 180.5]}}, False),
    ("q2 range of one number", {**A_BODY, "limits": {"q2_deg": [20]}}, False),
    ("q1 range beyond 3600°", {**A_BODY, "limits": {"q1_deg": [-3601, 0]}}, False),
    ("zero keep-out radius", {**A_BODY, "limits": {"keep_out_radius_m": 0}}, True),
    ("negative keep-out radius", {**A_BODY, "limits": {"keep_out_radius_m": -0.01}}, False),
    ("keep-out radius as a string", {**A_BODY, "limits": {"keep_out_radius_m": "0.5"}}, False),
]  # fmt: skip


@pytest.fixture(scope="module")
def plan_schema() -> jsonschema_rs.Validator:
    """A validator of the document's POST /v1/plan body."""
    document = create_app(Settings(warmup=False)).openapi()
    body = document["paths"]["/v1/plan"]["post"]["requestBody"]["content"]["application/json"]["schema"]
    return jsonschema_rs.Draft202012Validator({**body, "components": document["components"]})


@pytest.mark.parametrize(("name", "body", "valid"), CASES, ids=[c[0] for c in CASES])
def test_document_and_server_agree(
    live_client: httpx.Client,
    plan_schema: jsonschema_rs.Validator,
    name: str,
    body: dict[str, Any],
    valid: bool,
) -> None:
    assert plan_schema.is_valid(body) is valid, f"the document judges {name!r} wrongly"
    response = live_client.post("/v1/plan", json=body)
    refused_as_invalid = response.status_code == 422 and response.json()["code"] == "validation_error"
    assert refused_as_invalid is not valid, response.text


def test_feasibility_reports_only_b4_values_plan_accepts(live_client: httpx.Client) -> None:
    """A 0.1° link rotation has single steps with |b4| up to about 1.6e10 (kg m²/rad³ scale as 1/Δθ1⁴);
    the report clips the range to what /v1/plan accepts, and its ends and middle plan as fixed_b4."""
    start = {"theta0_deg": 0.0, "theta1_deg": 30.0, "theta2_deg": 60.0}
    goal = {"theta0_deg": -0.11458080195465215, "theta1_deg": 30.1, "theta2_deg": 60.2}
    report = FeasibilityResponse.model_validate_json(
        live_client.post("/v1/feasibility", json={"start": start, "goal": goal}).content
    )
    assert report.verdict == "single_step" and report.single_step.b4_range is not None
    lo, hi = report.single_step.b4_range
    assert -B4_LIMIT <= lo < hi <= B4_LIMIT
    assert (lo, hi) == (-B4_LIMIT, B4_LIMIT)  # the true interval is wider than the accepted one
    for b4 in (lo, 0.5 * (lo + hi), hi):
        body = {"start": start, "goal": goal, "objective": "fixed_b4", "b4": b4, "samples": 11}
        response = live_client.post("/v1/plan", json=body)
        assert response.status_code == 200, response.text
