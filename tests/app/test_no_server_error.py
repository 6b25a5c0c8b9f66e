"""Property test: no valid-looking request, however odd, makes the service answer 500."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from app.main import create_app
from app.settings import Settings
from schemas import FeasibilityResponse, PlanResponse, ProblemDetail

angles = st.one_of(
    st.floats(-180, 180), st.floats(-3600, 3600), st.sampled_from([0.0, 90.0, -90.0, 180.0, -180.0, 360.0])
)
lengths = st.one_of(st.just(0.0), st.floats(0, 2), st.floats(0, 100))
bodies = st.fixed_dictionaries(
    {
        "mass_kg": st.one_of(st.floats(1e-3, 1e3), st.floats(1e-3, 1e7)),
        "inertia_kgm2": st.one_of(st.floats(1e-2, 100), st.floats(1e-6, 1e9)),
        "l_m": lengths,
        "r_m": lengths,
    }
)
systems = st.lists(bodies, min_size=3, max_size=3).map(
    lambda b: {"bodies": [{**b[0], "r_m": 0.0}, b[1], b[2]]}
)
joint = st.fixed_dictionaries({"theta0_deg": angles, "theta1_deg": angles, "theta2_deg": angles})
end_effector = st.fixed_dictionaries(
    {
        "theta0_deg": angles,
        "end_effector_m": st.lists(st.floats(-2.5, 2.5), min_size=2, max_size=2),
        "elbow": st.sampled_from(["positive", "negative"]),
    }
)


@st.composite
def goals(draw: st.DrawFn) -> dict[str, Any]:
    """A goal in either form, with a fixed, free or windowed final attitude."""
    goal: dict[str, Any] = dict(draw(st.one_of(joint, end_effector)))
    kind = draw(st.sampled_from(["fixed", "free", "window"]))
    if kind == "free":
        goal["theta0_deg"] = None
    elif kind == "window":
        lo = goal.pop("theta0_deg")
        goal["theta0_window_deg"] = [lo, min(3600.0, lo + draw(st.floats(0, 90)))]
    return goal


@st.composite
def plan_requests(draw: st.DrawFn) -> dict[str, Any]:
    """Plan requests that pass the schema: every objective, method and limit combination."""
    objective = draw(st.sampled_from(["min_peak_torque", "min_torque_squared", "min_time", "fixed_b4"]))
    body: dict[str, Any] = {
        "start": draw(st.one_of(joint, end_effector)),
        "goal": draw(goals()),
        "objective": objective,
        "method": draw(st.sampled_from(["auto", "single_step", "three_step"])),
        "duration_s": draw(st.one_of(st.just(10.0), st.floats(0.01, 1e5))),
        "samples": draw(st.sampled_from([2, 3, 51])),
    }
    if draw(st.booleans()):
        body["system"] = draw(systems)
    if objective == "fixed_b4":
        body["b4"] = draw(st.one_of(st.just(0.0), st.floats(-100, 100), st.floats(-1e9, 1e9)))
    if objective == "min_time" or draw(st.booleans()):
        # Limits over the whole range the schema allows, its ends included (issue 11, item 1: a torque
        # limit of 1e-160 overflowed before the schema bounded it).
        limit = st.one_of(
            st.floats(1e-3, 1e3),
            st.sampled_from([1e-6, 1e6]),
            st.floats(-6, 6).map(lambda e: 10.0**e),
        )
        pair = st.lists(limit, min_size=2, max_size=2)
        body["limits"] = {"torque_nm": draw(pair)}
        if draw(st.booleans()):
            rate = st.one_of(st.floats(1e-3, 1e3), st.sampled_from([6e-5, 5.7e4]))
            body["limits"]["joint_rate_deg_s"] = draw(st.lists(rate, min_size=2, max_size=2))
    return body


@pytest.fixture(scope="module")
def tc() -> Iterator[TestClient]:
    """A test client that answers (rather than raises) on server errors."""
    with TestClient(create_app(Settings(warmup=False, threads=2)), raise_server_exceptions=False) as client:
        yield client


@settings(max_examples=200, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
@given(body=plan_requests())
def test_plan_and_feasibility_never_answer_500(tc: TestClient, body: dict[str, Any]) -> None:
    """Every answer is a plan (200) or problem details (422/503), and conforms to its model."""
    response = tc.post("/v1/plan", json=body)
    assert response.status_code in (200, 422, 503), response.text
    if response.status_code == 200:
        PlanResponse.model_validate_json(response.content)
    else:
        ProblemDetail.model_validate_json(response.content)
    endpoints = {k: body[k] for k in ("system", "start", "goal") if k in body}
    response = tc.post("/v1/feasibility", json=endpoints)
    assert response.status_code in (200, 422), response.text
    if response.status_code == 200:
        FeasibilityResponse.model_validate_json(response.content)
    else:
        assert ProblemDetail.model_validate_json(response.content).code == "validation_error"


#: Schemathesis (qa run, seed 777): attitude orientation for a base of 1e-6 kg m² under links of 1e8
#: kg m², whose tight bounds hold ~1e15 equivalent attitudes, answered 500 (MemoryError listing them).
HEAVY_ARM_ORIENTATION: dict[str, Any] = {
    "system": {
        "bodies": [
            {"mass_kg": 5017348.558758602, "inertia_kgm2": 1e-6, "l_m": 9.033247542776481, "r_m": 0},
            {
                "mass_kg": 8378306.756892985,
                "inertia_kgm2": 401649141.5246318,
                "l_m": 1.9,
                "r_m": 30.58959877173538,
            },
            {"mass_kg": 3981848.568085586, "inertia_kgm2": 315029747.24903655, "l_m": 100.0, "r_m": 0.0},
        ]
    },
    "start": {
        "theta0_deg": 0.0,
        "end_effector_m": [-97.69992310984435, 1.175494351e-38],
        "elbow": "negative",
    },
    "goal": {"theta0_deg": 1.1, "theta1_deg": 0.0, "theta2_deg": 0.0},
    "method": "three_step",
    "objective": "min_torque_squared",
    "attitude": "orientation",
    "max_sweep_deg": 59.60857166883846,
    "refine": True,
}


def test_orientation_among_countless_equivalent_attitudes_is_not_a_server_error(tc: TestClient) -> None:
    for path in ("/v1/plan", "/v1/feasibility"):
        body = HEAVY_ARM_ORIENTATION
        if path == "/v1/feasibility":
            body = {
                k: v for k, v in body.items() if k in ("system", "start", "goal", "attitude", "max_sweep_deg")
            }
        response = tc.post(path, json=body)
        assert response.status_code in (200, 422), response.text
