"""POST /v1/plan says how a requested refinement ended (issue 11.6: PlanResult.refinement, mapped to the
response's ``refinement``): converged for the paper's example, null when none was asked."""

from __future__ import annotations

import math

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


def test_refine_plans_a_q1_range_that_the_polynomial_plan_breaks() -> None:
    # tests/solver/test_refine_past_limits.py's request over HTTP: refused without refine, planned with it
    deg = math.degrees
    body = {
        "start": {"theta0_deg": deg(1.8911616113693697), "theta1_deg": deg(1.651570116429486),
                  "theta2_deg": deg(-0.5484613980143198)},
        "goal": {"theta0_deg": deg(1.6421278733960967), "theta1_deg": deg(1.5015631164689154),
                 "theta2_deg": deg(-0.09139992516428275)},
        "objective": "min_torque_squared",
        "duration_s": 30.0,
        "samples": 401,
        "limits": {"q1_deg": [deg(-4.1678107853247655), deg(0.2647926194818712)]},
    }  # fmt: skip
    plain = client.post("/v1/plan", json=body)
    assert plain.status_code == 422, plain.text
    assert plain.json()["code"] == "limits_infeasible" and "q1 leaves its range" in plain.json()["detail"]
    response = client.post("/v1/plan", json={**body, "refine": True})
    assert response.status_code == 200, response.text
    out = response.json()
    assert out["status"] == "ok" and out["refinement"]["converged"] is True
    assert [seg["kind"] for seg in out["segments"]] == ["collocation"]
    traj = out["trajectory"]
    q1 = [a - b for a, b in zip(traj["theta1_deg"], traj["theta0_deg"], strict=True)]
    lo, hi = body["limits"]["q1_deg"]  # type: ignore[index]
    assert lo <= min(q1) and max(q1) <= hi
