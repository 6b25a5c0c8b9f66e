"""Issue 9 over HTTP: POST /v1/plan with the (8, 4) family under |τ| <= 3 N m plans within the limits
(the paper family alone cannot; tests/solver/test_regression_issue9.py pins the same case in process)."""

from __future__ import annotations

from fastapi.testclient import TestClient

from app.main import app

client = TestClient(app)


def test_plan_with_the_richer_family_meets_the_torque_limit() -> None:
    body = {
        "start": {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0},
        "goal": {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0},
        "duration_s": 10.0,
        "objective": "min_peak_torque",
        "u_degree": 8,
        "w_extra": 4,
        "limits": {"torque_nm": [3.0, 3.0]},
        "samples": 51,
    }
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    plan = response.json()
    peaks = plan["peak_torque_nm"]
    assert max(peaks) <= 3.0 * (1.0 + 1e-6), peaks
