"""POST /v1/plan says how a requested refinement ended (issue 11.6: PlanResult.refinement, mapped to the
response's ``refinement``): converged for the paper's example, null when none was asked."""

from __future__ import annotations

from fastapi.testclient import TestClient

from app.main import app

client = TestClient(app)
A = {
    "start": {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0},
    "goal": {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0},
    "objective": "min_torque_squared",
    "samples": 11,
}


def test_refined_plan_reports_its_refinement() -> None:
    response = client.post("/v1/plan", json={**A, "refine": True})
    assert response.status_code == 200, response.text
    body = response.json()
    assert body["refinement"]["converged"] is True
    assert [seg["kind"] for seg in body["segments"]] == ["collocation"]
    plain = client.post("/v1/plan", json=A).json()
    assert plain["refinement"] is None
