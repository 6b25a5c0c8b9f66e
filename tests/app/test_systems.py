"""GET /v1/systems/default, POST /v1/systems/derived and GET /healthz."""

from __future__ import annotations

import httpx

import solver
from schemas.examples import SYSTEM_EXAMPLES
from tests.app.reference import close

DERIVED = ("alpha0", "alpha1", "alpha2", "alpha3", "a", "b", "c", "r_min", "r_max")
UNITS = {"alpha0": "kgm2", "alpha1": "kgm2", "alpha2": "kgm2", "alpha3": "kgm2"}


def assert_derived(derived: dict[str, float], system: solver.System) -> None:
    """The derived constants equal the solver's."""
    k = system.coefficients
    for name in DERIVED:
        assert close(derived[f"{name}_{UNITS.get(name, 'm')}"], getattr(k, name)), name
    assert len(derived) == len(DERIVED)


def test_default_system_is_table1(client: httpx.Client) -> None:
    """The default system is Table 1, with the solver's α0..α3, a, b, c, R_min, R_max."""
    response = client.get("/v1/systems/default")
    assert response.status_code == 200
    body = response.json()
    assert body["system"] == SYSTEM_EXAMPLES["table1"]["value"]
    assert_derived(body["derived"], solver.System.table1())


def test_derived_constants_of_a_posted_system(client: httpx.Client) -> None:
    """A posted system gets the solver's derived constants."""
    value = SYSTEM_EXAMPLES["heavier_arm"]["value"]
    response = client.post("/v1/systems/derived", json=value)
    assert response.status_code == 200, response.text
    bodies = tuple(solver.Body(b["mass_kg"], b["inertia_kgm2"], b["l_m"], b["r_m"]) for b in value["bodies"])
    assert_derived(response.json()["derived"], solver.System((bodies[0], bodies[1], bodies[2])))


def test_derived_refuses_an_offset_arm(client: httpx.Client) -> None:
    """The solver's refusal of r0 != 0 names bodies[0].r_m (the body is the system itself)."""
    value = {"bodies": [dict(b) for b in SYSTEM_EXAMPLES["table1"]["value"]["bodies"]]}
    value["bodies"][0]["r_m"] = 0.1
    response = client.post("/v1/systems/derived", json=value)
    assert response.status_code == 422
    assert [e["field"] for e in response.json()["errors"]] == ["bodies[0].r_m"]


def test_healthz(client: httpx.Client) -> None:
    """GET /healthz answers ok with the version."""
    response = client.get("/healthz")
    assert response.status_code == 200
    assert response.json()["status"] == "ok"
    assert isinstance(response.json()["version"], str)
