"""The page at / and its files: served, self-contained (works offline), presets that the API accepts."""

from __future__ import annotations

import re

import pytest
from fastapi.testclient import TestClient

from app.routes.page import STATIC_DIR
from schemas import PlanRequest


def test_page_and_its_files_are_served(test_client: TestClient) -> None:
    page = test_client.get("/")
    assert page.status_code == 200
    assert page.headers["content-type"].startswith("text/html")
    for src in re.findall(r'(?:src|href)="([^"]+)"', page.text):
        assert src.startswith("/static/"), f"{src}: the page loads only its own files"
        assert test_client.get(src).status_code == 200, src
    assert test_client.get("/static/app.js").headers["content-type"].startswith("text/javascript")
    assert test_client.get("/static/style.css").headers["content-type"].startswith("text/css")
    assert test_client.get("/favicon.ico").status_code == 200


@pytest.mark.parametrize("name", ["index.html", "app.js", "style.css"])
def test_nothing_is_fetched_from_elsewhere(name: str) -> None:
    text = (STATIC_DIR / name).read_text(encoding="utf-8")
    urls = set(re.findall(r"https?://[^\s\"'`)]+", text))
    assert urls <= {"http://www.w3.org/2000/svg"}, urls  # the SVG namespace is a name, not a fetch
    assert "@import" not in text and "import(" not in text


def test_unknown_static_files_are_404_problems(test_client: TestClient) -> None:
    for path in ("/static/secrets.txt", "/static/..%2Fcli.py"):
        response = test_client.get(path)
        assert response.status_code == 404
        assert response.headers["content-type"] == "application/problem+json"


def test_presets_are_valid_plan_requests(test_client: TestClient) -> None:
    presets = test_client.get("/static/presets.json").json()
    assert set(presets["examples"]) == {"A", "B", "C"}
    assert presets["system"]["bodies"][0] == {"mass_kg": 400.0, "inertia_kgm2": 66.67, "l_m": 1.0, "r_m": 0.0}
    for preset in presets["examples"].values():
        request = PlanRequest.model_validate(preset["body"])
        assert request.duration_s == 10.0
    assert presets["examples"]["A"]["body"]["start"]["theta0_deg"] == -50.0
    assert presets["examples"]["C"]["body"]["b4"] == 0.0


def test_page_is_not_in_the_api_document(test_client: TestClient) -> None:
    paths = test_client.get("/openapi.json").json()["paths"]
    assert "/" not in paths and not any(p.startswith("/static") for p in paths)
