"""POST /v1/plan/figure: every kind in both formats, with the right media type; refusals as problems."""

from __future__ import annotations

import io
import xml.etree.ElementTree as ET
from typing import Any

import pytest
from fastapi.testclient import TestClient
from PIL import Image

from figures import FigureKind, pixel_size
from schemas.examples import PLAN_EXAMPLES


def _body(name: str) -> dict[str, Any]:
    body: dict[str, Any] = PLAN_EXAMPLES[name]["value"]
    return body


@pytest.mark.parametrize("kind", list(FigureKind), ids=lambda k: k.value)
def test_png_of_each_kind(test_client: TestClient, kind: FigureKind) -> None:
    response = test_client.post(f"/v1/plan/figure?kind={kind.value}&format=png", json=_body("A"))
    assert response.status_code == 200, response.text
    assert response.headers["content-type"] == "image/png"
    image = Image.open(io.BytesIO(response.content))
    assert image.size == pixel_size(kind)


@pytest.mark.parametrize("name", ["B", "C"])
def test_svg_of_snapshots(test_client: TestClient, name: str) -> None:
    response = test_client.post("/v1/plan/figure?kind=snapshots&format=svg", json=_body(name))
    assert response.status_code == 200, response.text
    assert response.headers["content-type"].startswith("image/svg+xml")
    root = ET.fromstring(response.content)
    assert root.tag == "{http://www.w3.org/2000/svg}svg"
    assert 'id="base-0"' in response.text  # the artists' gids survive into the SVG


def test_defaults_are_snapshots_as_png(test_client: TestClient) -> None:
    response = test_client.post("/v1/plan/figure", json=_body("A"))
    assert response.status_code == 200
    assert response.headers["content-type"] == "image/png"
    assert Image.open(io.BytesIO(response.content)).size == pixel_size(FigureKind.SNAPSHOTS)


def test_refused_plan_is_the_plan_problem_but_its_map_is_drawn(test_client: TestClient) -> None:
    body = {**_body("A"), "goal": {**_body("A")["goal"], "theta0_deg": 120.0}, "allow_cycles": False}
    plan = test_client.post("/v1/plan", json=body)
    refused = test_client.post("/v1/plan/figure?kind=torques", json=body)
    assert refused.status_code == plan.status_code == 422
    assert refused.headers["content-type"] == "application/problem+json"
    assert refused.json()["code"] == plan.json()["code"] == "outside_physical_bounds"
    drawn = test_client.post("/v1/plan/figure?kind=feasibility&format=svg", json=body)
    assert drawn.status_code == 200
    assert drawn.headers["content-type"].startswith("image/svg+xml")


@pytest.mark.parametrize(
    ("query", "body", "field"),
    [
        ("kind=movie", None, "kind"),
        ("format=gif", None, "format"),
        ("kind=torques", {"duration_s": 0.0}, "duration_s"),
    ],
)
def test_bad_parameters_name_the_field(
    test_client: TestClient, query: str, body: dict[str, Any] | None, field: str
) -> None:
    response = test_client.post(f"/v1/plan/figure?{query}", json={**_body("A"), **(body or {})})
    assert response.status_code == 422
    problem = response.json()
    assert problem["code"] == "validation_error"
    assert problem["errors"][0]["field"].endswith(field)


def test_openapi_documents_the_image_media_types(test_client: TestClient) -> None:
    operation = test_client.get("/openapi.json").json()["paths"]["/v1/plan/figure"]["post"]
    content = operation["responses"]["200"]["content"]
    assert {"image/png", "image/svg+xml"} <= content.keys()
    assert {p["name"] for p in operation["parameters"]} == {"kind", "format"}
