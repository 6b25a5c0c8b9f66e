"""Bad input: each answer is an RFC 9457 problem (application/problem+json) naming the bad field."""

from __future__ import annotations

import copy
import json
from collections.abc import Iterator
from typing import Any

import httpx
import pytest
from fastapi.testclient import TestClient

from app import mapping
from app.main import create_app
from app.settings import Settings
from schemas.examples import PLAN_EXAMPLES

A: dict[str, Any] = PLAN_EXAMPLES["A"]["value"]
PROBLEM = "application/problem+json"


def edited(path: str, value: Any, base: dict[str, Any] | None = None) -> dict[str, Any]:
    """Example A with the field at ``path`` (dots, integer indices) set to ``value`` (``...``: removed)."""
    body: dict[str, Any] = copy.deepcopy(base if base is not None else A)
    if "system" not in body:
        body["system"] = copy.deepcopy(PLAN_EXAMPLES["end_effector"]["value"]["system"])
    parts: list[str | int] = [int(p) if p.isdigit() else p for p in path.split(".")]
    node: Any = body
    for p in parts[:-1]:
        node = node[p]
    if value is ...:
        del node[parts[-1]]
    else:
        node[parts[-1]] = value
    return body


def fields_of(response: httpx.Response, status: int = 422, code: str = "validation_error") -> list[str]:
    """The named fields of a problem answer, after checking its form."""
    assert response.status_code == status, response.text
    assert response.headers["content-type"] == PROBLEM
    body = response.json()
    assert {"type", "title", "status", "detail", "code"} <= set(body)
    assert body["status"] == status and body["code"] == code
    return [e["field"] for e in body.get("errors", [])]


CASES: list[tuple[str, dict[str, Any], list[str]]] = [
    ("string for a number", edited("start.theta0_deg", "10"), ["start.theta0_deg"]),
    ("boolean for a number", edited("system.bodies.0.mass_kg", True), ["system.bodies[0].mass_kg"]),
    ("float samples", edited("samples", 201.5), ["samples"]),
    ("list for an object", edited("start", [1, 2, 3]), ["start"]),
    ("negative mass", edited("system.bodies.1.mass_kg", -40.0), ["system.bodies[1].mass_kg"]),
    ("zero inertia", edited("system.bodies.2.inertia_kgm2", 0.0), ["system.bodies[2].inertia_kgm2"]),
    ("negative length", edited("system.bodies.1.l_m", -0.5), ["system.bodies[1].l_m"]),
    ("two bodies", edited("system.bodies.2", ...), ["system.bodies"]),
    ("samples too small", edited("samples", 1), ["samples"]),
    ("samples too large", edited("samples", 20002), ["samples"]),
    ("b4 missing for fixed_b4", edited("b4", ...), ["b4"]),
    ("b4 null for fixed_b4", edited("b4", None), ["b4"]),
    ("b4 with another objective", edited("objective", "min_peak_torque"), ["b4"]),
    (
        "min_time without torque limits",
        edited("b4", None, edited("objective", "min_time")),
        ["limits.torque_nm"],
    ),
    ("unknown top-level field", edited("colour", "red"), ["colour"]),
    ("unknown nested field", edited("start.theta3_deg", 1.0), ["start.theta3_deg"]),
    ("unknown body field", edited("system.bodies.0.colour", "red"), ["system.bodies[0].colour"]),
    ("unknown objective", edited("objective", "fastest"), ["objective"]),
    ("unknown method", edited("method", "two_step"), ["method"]),
    ("negative duration", edited("duration_s", -1.0), ["duration_s"]),
    ("zero torque limit", edited("limits", {"torque_nm": [0.0, 1.0]}), ["limits.torque_nm[0]"]),
    ("one torque limit", edited("limits", {"torque_nm": [1.0]}), ["limits.torque_nm"]),
    ("missing start", edited("start", ...), ["start"]),
    ("missing goal link angle", edited("goal.theta2_deg", ...), ["goal.theta2_deg"]),
    ("missing goal attitude", edited("goal.theta0_deg", ...), ["goal.theta0_deg"]),
    ("attitude and window", edited("goal.theta0_window_deg", [-1.0, 1.0]), ["goal.theta0_deg"]),
    (
        "window upside down",
        edited("goal", {"theta0_window_deg": [5.0, -5.0], "theta1_deg": -60.0, "theta2_deg": 30.0}),
        ["goal.theta0_window_deg"],
    ),
    (
        "bad elbow",
        edited("start", {"theta0_deg": -50.0, "end_effector_m": [1.26, 1.28], "elbow": "up"}),
        ["start.elbow"],
    ),
    (
        "three coordinates",
        edited("start", {"theta0_deg": -50.0, "end_effector_m": [1.0, 1.0, 0.0], "elbow": "positive"}),
        ["start.end_effector_m"],
    ),
    ("angle beyond ten turns", edited("goal.theta1_deg", 4000.0), ["goal.theta1_deg"]),
]


@pytest.mark.parametrize(("body", "expected"), [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_invalid_plan_requests_name_the_field(
    client: httpx.Client, body: dict[str, Any], expected: list[str]
) -> None:
    """Each invalid request is a 422 validation_error whose errors name exactly the bad field."""
    assert fields_of(client.post("/v1/plan", json=body)) == expected


def test_several_bad_fields_are_all_named(client: httpx.Client) -> None:
    """All invalid fields are reported, each with a JSON pointer."""
    body = edited("samples", 0, edited("system.bodies.0.mass_kg", -1.0))
    response = client.post("/v1/plan", json=body)
    assert sorted(fields_of(response)) == ["samples", "system.bodies[0].mass_kg"]
    pointers = sorted(e["pointer"] for e in response.json()["errors"])
    assert pointers == ["/samples", "/system/bodies/0/mass_kg"]


@pytest.mark.parametrize("token", ["NaN", "Infinity", "-Infinity", "1e999"])
@pytest.mark.parametrize("path", ["/v1/plan", "/v1/feasibility"])
def test_nan_and_infinity_are_refused(client: httpx.Client, token: str, path: str) -> None:
    """Non-finite numbers in the JSON (Python's json accepts them) are 422, naming the field."""
    text = json.dumps(A).replace('"theta1_deg": 30.0', f'"theta1_deg": {token}', 1)
    assert token in text
    if path == "/v1/feasibility":
        text = json.dumps({"start": "X", "goal": A["goal"]}).replace(
            '"X"', text.split('"start": ')[1].split("}")[0] + "}"
        )
    response = client.post(path, content=text, headers={"content-type": "application/json"})
    assert fields_of(response) == ["start.theta1_deg"]


@pytest.mark.parametrize(
    "content",
    [b'{"start": {"theta0_deg": -50', b"not json at all", b'{"start": }', b"\xff\xfe\x00"],
    ids=["truncated", "text", "syntax", "binary"],
)
def test_malformed_json(client: httpx.Client, content: bytes) -> None:
    """Malformed JSON is a 422 validation_error naming the body."""
    response = client.post("/v1/plan", content=content, headers={"content-type": "application/json"})
    assert fields_of(response) == ["body"]


def test_empty_body_and_wrong_media_type(client: httpx.Client) -> None:
    """No body, or a body that is not JSON: 422 naming the body."""
    assert fields_of(client.post("/v1/plan")) == ["body"]
    response = client.post("/v1/plan", content=json.dumps(A), headers={"content-type": "text/plain"})
    assert fields_of(response) == ["body"]


def test_deeply_nested_json_is_not_a_server_error(client: httpx.Client) -> None:
    """JSON nested too deep to parse is a client error with problem details."""
    content = b"[" * 100_000 + b"]" * 100_000
    response = client.post("/v1/plan", content=content, headers={"content-type": "application/json"})
    assert fields_of(response) == ["body"]


def test_feasibility_and_systems_validate_too(client: httpx.Client) -> None:
    """The other POST endpoints refuse bad input the same way."""
    response = client.post("/v1/feasibility", json={"start": A["start"], "goal": A["goal"], "samples": 3})
    assert fields_of(response) == ["samples"]
    bodies = copy.deepcopy(PLAN_EXAMPLES["end_effector"]["value"]["system"]["bodies"][:2])
    assert fields_of(client.post("/v1/systems/derived", json={"bodies": bodies})) == ["bodies"]


@pytest.mark.parametrize("path", ["/v1/plan", "/v1/feasibility", "/v1/systems/derived"])
def test_huge_bodies_get_413(client: httpx.Client, path: str) -> None:
    """Bodies over the size limit (1 MiB): 413 payload_too_large, by Content-Length and when chunked."""
    huge = json.dumps({**A, "padding": "x" * 1_100_000}).encode()
    response = client.post(path, content=huge, headers={"content-type": "application/json"})
    assert fields_of(response, 413, "payload_too_large") == []
    assert response.json()["max_body_bytes"] == 1_048_576

    def chunks() -> Iterator[bytes]:
        """The body in 64 KiB pieces (sent chunked, without Content-Length)."""
        for i in range(0, len(huge), 65536):
            yield huge[i : i + 65536]

    response = client.post(path, content=chunks(), headers={"content-type": "application/json"})
    assert "content-length" not in response.request.headers
    assert fields_of(response, 413, "payload_too_large") == []


def test_body_size_limit_follows_the_settings() -> None:
    """FFPLAN_MAX_BODY_BYTES sets the limit."""
    with TestClient(create_app(Settings(warmup=False, threads=1, max_body_bytes=100))) as tc:
        response = tc.post("/v1/plan", json=A)
        assert fields_of(response, 413, "payload_too_large") == []
        assert tc.post("/v1/systems/derived", content=b"{}").status_code == 422


def test_unknown_paths_and_methods(client: httpx.Client) -> None:
    """404 and 405 are problem details too."""
    assert fields_of(client.get("/v1/nothing"), 404, "not_found") == []
    assert fields_of(client.get("/v1/plan"), 405, "method_not_allowed") == []


def test_unexpected_failure_leaks_nothing(monkeypatch: pytest.MonkeyPatch) -> None:
    """A failure inside the service is a generic 500 problem: no message, no traceback."""

    def broken(*args: Any, **kwargs: Any) -> Any:
        """A failure carrying text that must not reach the client."""
        raise RuntimeError("secret internals /etc/passwd")

    monkeypatch.setattr(mapping, "feasibility", broken)
    app = create_app(Settings(warmup=False, threads=1))
    with TestClient(app, raise_server_exceptions=False) as tc:
        body = {"start": A["start"], "goal": A["goal"]}
        response = tc.post("/v1/feasibility", json=body)
        assert fields_of(response, 500, "internal_error") == []
        assert "secret" not in response.text and "Traceback" not in response.text
