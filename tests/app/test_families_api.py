"""The richer-family and refinement fields of POST /v1/plan (issue 6): accepted, documented, refused
clearly when out of range, and answering what solver.plan answers."""

from __future__ import annotations

import math
from typing import Any

import pytest
from fastapi.testclient import TestClient

import solver
from app.main import app
from tests.paper_cases import CASES

client = TestClient(app)
A = {
    "start": {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0},
    "goal": {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0},
}


def test_openapi_documents_the_new_fields() -> None:
    schema = client.get("/openapi.json").json()["components"]["schemas"]["PlanRequest"]["properties"]
    assert schema["u_degree"]["minimum"] == 4 and schema["u_degree"]["maximum"] == 8
    assert schema["w_extra"]["minimum"] == 0 and schema["w_extra"]["maximum"] == 4
    assert schema["refine"]["type"] == "boolean"
    for name in ("u_degree", "w_extra", "refine"):
        assert schema[name]["description"]


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ({"u_degree": 9}, "u_degree"),
        ({"u_degree": 3}, "u_degree"),
        ({"u_degree": 4.5}, "u_degree"),
        ({"w_extra": 5}, "w_extra"),
        ({"w_extra": -1}, "w_extra"),
        ({"refine": "yes"}, "refine"),
        ({"refine": True}, "refine"),  # needs min_torque_squared
        ({"objective": "fixed_b4", "b4": -15.0, "u_degree": 5}, "u_degree"),
    ],
)
def test_out_of_range_family_fields_are_refused_naming_the_field(extra: dict[str, Any], field: str) -> None:
    response = client.post("/v1/plan", json={**A, **extra})
    assert response.status_code == 422
    assert response.headers["content-type"].startswith("application/problem+json")
    body = response.json()
    assert body["code"] == "validation_error"
    assert any(field in str(err) for err in body["errors"]), body


def test_richer_family_and_refined_plans_match_the_core() -> None:
    for extra, kind in (({"u_degree": 6, "w_extra": 2}, "polynomial"), ({"refine": True}, "collocation")):
        response = client.post("/v1/plan", json={**A, "objective": "min_torque_squared", **extra})
        assert response.status_code == 200, response.text
        body = response.json()
        assert [seg["kind"] for seg in body["segments"]] == [kind]
        direct = solver.plan(
            *CASES["A"],
            objective=solver.Objective.MIN_TORQUE_SQUARED,
            u_degree=int(extra.get("u_degree", 4)),
            w_extra=int(extra.get("w_extra", 0)),
            refine=bool(extra.get("refine", False)),
        )
        assert direct.plan is not None
        assert body["peak_torque_nm"] == pytest.approx(list(direct.plan.peak_torque), rel=1e-6)
        assert body["theta0_final_deg"] == pytest.approx(0.0, abs=1e-6)
        assert math.isclose(body["trajectory"]["theta0_deg"][-1], 0.0, abs_tol=1e-6)
        assert body["certificate"]["exact"] is (kind == "polynomial")
