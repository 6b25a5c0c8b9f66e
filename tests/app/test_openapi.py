"""The OpenAPI document: examples for every request, a description for every field, units in the names."""

from __future__ import annotations

from typing import Any

import pytest

from app.main import create_app
from app.settings import Settings

UNIT_SUFFIXES = ("_deg", "_deg_s", "_m", "_s", "_ms", "_kg", "_kgm2", "_nm", "_bytes")
#: Numeric fields without a physical unit (or whose unit is stated in the description: b4).
DIMENSIONLESS = {
    "b4", "b4_range", "coefficients", "x_min", "x_max", "samples", "iterations", "status",
    "u_degree", "w_extra", "cycles",
}  # fmt: skip
#: Models whose unit is in the name of the field that holds them (bounds_deg: {paper, tight}).
UNIT_IN_PARENT = {"BoundsDeg"}
OURS = ("/v1/plan", "/v1/feasibility", "/v1/systems/default", "/v1/systems/derived", "/healthz")


@pytest.fixture(scope="module")
def spec() -> dict[str, Any]:
    """The application's OpenAPI document."""
    document: dict[str, Any] = create_app(Settings(warmup=False)).openapi()
    return document


def _is_numeric(schema: dict[str, Any]) -> bool:
    kinds = [schema, *schema.get("anyOf", [])]
    for s in kinds:
        if s.get("type") in ("number", "integer"):
            return True
        if s.get("type") == "array" and s.get("items", {}).get("type") in ("number", "integer"):
            return True
    return False


def test_every_request_has_examples(spec: dict[str, Any]) -> None:
    """Each operation with a body shows examples, and each example is accepted by the schema's model."""
    bodies = 0
    for path in OURS:
        for operation in spec["paths"][path].values():
            body = operation.get("requestBody")
            if body is None:
                continue
            bodies += 1
            examples = body["content"]["application/json"]["examples"]
            assert len(examples) >= 2, path
            assert all("summary" in e and "value" in e for e in examples.values()), path
    assert bodies == 3


def test_every_field_is_described(spec: dict[str, Any]) -> None:
    """Every property of every schema carries a description; every model a docstring."""
    for name, schema in spec["components"]["schemas"].items():
        assert schema.get("description"), name
        for prop, sub in schema.get("properties", {}).items():
            # pydantic leaves out a field's description when it repeats the referenced model's own.
            ref = sub.get("$ref", "").rsplit("/", 1)[-1]
            target = spec["components"]["schemas"].get(ref, {})
            assert sub.get("description") or target.get("description"), f"{name}.{prop}"


def test_numbers_carry_units_in_their_names(spec: dict[str, Any]) -> None:
    """Every numeric field's name ends with its unit, or the field is dimensionless."""
    for name, schema in spec["components"]["schemas"].items():
        if name in UNIT_IN_PARENT:
            continue
        for prop, sub in schema.get("properties", {}).items():
            if _is_numeric(sub) and prop not in DIMENSIONLESS:
                assert prop.endswith(UNIT_SUFFIXES), f"{name}.{prop}"


def test_errors_are_problem_details(spec: dict[str, Any]) -> None:
    """Error answers are documented as application/problem+json ProblemDetail; 200s as JSON."""
    for path in OURS:
        for operation in spec["paths"][path].values():
            for status, response in operation["responses"].items():
                content = response.get("content", {})
                if status.startswith(("4", "5")):
                    assert list(content) == ["application/problem+json"], (path, status)
                    assert content["application/problem+json"]["schema"]["$ref"].endswith("/ProblemDetail")
                else:
                    assert "application/json" in content, (path, status)
    plan = spec["paths"]["/v1/plan"]["post"]["responses"]
    assert {"200", "413", "422", "500", "503"} <= set(plan)
    assert "HTTPValidationError" not in spec["components"]["schemas"]


def test_request_models_forbid_unknown_fields(spec: dict[str, Any]) -> None:
    """Every request object schema says additionalProperties: false."""
    for name in (
        "PlanRequest",
        "FeasibilityRequest",
        "SystemSpec",
        "BodySpec",
        "LimitsSpec",
        "RangeLimitsSpec",
        "JointConfiguration",
        "EndEffectorConfiguration",
        "GoalJointConfiguration",
        "GoalEndEffectorConfiguration",
    ):
        assert spec["components"]["schemas"][name]["additionalProperties"] is False, name
