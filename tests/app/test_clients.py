"""Clients of the live server: a generated Python client, schemathesis, and 50 concurrent plans."""

from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import pytest

from schemas.examples import PLAN_EXAMPLES
from tests.app.conftest import LiveServer
from tests.app.reference import assert_plan_matches, direct_plan

BIN = Path(sys.executable).parent


def test_generated_client_plans_example_a(live_server: LiveServer, tmp_path: Path) -> None:
    """openapi-python-client generates a client from /openapi.json that plans example A."""
    spec = tmp_path / "openapi.json"
    spec.write_text(httpx.get(f"{live_server.base_url}/openapi.json", timeout=10).text)
    package = tmp_path / "ffplan_client"
    env = {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}"}
    run = subprocess.run(
        [
            str(BIN / "openapi-python-client"),
            "generate",
            "--path",
            str(spec),
            "--output-path",
            str(package),
            "--meta",
            "none",
        ],
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    sys.path.insert(0, str(tmp_path))
    try:
        client_pkg: Any = importlib.import_module("ffplan_client")
        models: Any = importlib.import_module("ffplan_client.models")
        plan_api: Any = importlib.import_module("ffplan_client.api.plan.plan")
        value = PLAN_EXAMPLES["A"]["value"]
        request = models.PlanRequest(
            start=models.JointConfiguration(**value["start"]),
            goal=models.GoalJointConfiguration(**value["goal"]),
            duration_s=value["duration_s"],
            objective=models.Objective(value["objective"]),
            b4=value["b4"],
            samples=value["samples"],
        )
        with client_pkg.Client(base_url=live_server.base_url, timeout=httpx.Timeout(60.0)) as api:
            answer = plan_api.sync_detailed(client=api, body=request)
            assert answer.status_code == 200
            assert isinstance(answer.parsed, models.PlanResponse)
            assert_plan_matches(answer.parsed.to_dict(), direct_plan("A"))
            bad = models.PlanRequest(
                start=models.JointConfiguration(**value["start"]),
                goal=models.GoalJointConfiguration(**value["goal"]),
                samples=1,
            )
            refused = plan_api.sync_detailed(client=api, body=bad)
            assert refused.status_code == 422
            assert isinstance(refused.parsed, models.ProblemDetail)
            assert refused.parsed.code == "validation_error"
    finally:
        sys.path.remove(str(tmp_path))
        for name in [m for m in sys.modules if m == "ffplan_client" or m.startswith("ffplan_client.")]:
            del sys.modules[name]


#: schemathesis.toml for the run: a valid request the planner refuses is a 422 with its own code (the
#: hooks' positive_data_is_not_invalid check tells it from a validation_error), and a solve over its
#: limit is the documented 503 solver_timeout; a 500 stays a failure.
SCHEMATHESIS_CONFIG = """
[checks.positive_data_acceptance]
expected-statuses = ["2xx", "422", "503"]

[checks.not_a_server_error]
expected-statuses = ["2xx", "3xx", "4xx", "503"]
"""


HOOKS = Path(__file__).with_name("schemathesis_hooks.py")


def run_schemathesis(
    live_server: LiveServer, tmp_path: Path, options: list[str], env: dict[str, str] | None = None
) -> subprocess.CompletedProcess[str]:
    """``schemathesis run`` against the live document with every check, the hooks, the seed, no
    shrinking, :data:`SCHEMATHESIS_CONFIG` and the extra ``options`` and ``env``."""
    config = tmp_path / "schemathesis.toml"
    config.write_text(SCHEMATHESIS_CONFIG, encoding="utf-8")
    return subprocess.run(
        [
            str(BIN / "schemathesis"),
            "--config-file",
            str(config),
            "run",
            f"{live_server.base_url}/openapi.json",
            "--checks",
            "all",
            "--seed",
            "20240601",
            "--workers",
            "2",
            "--request-timeout",
            "60",
            "--no-shrink",
            *options,
        ],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "SCHEMATHESIS_HOOKS": str(HOOKS), **(env or {})},
        timeout=600,
    )


def test_schemathesis_finds_no_server_error(live_server: LiveServer, tmp_path: Path) -> None:
    """Schemathesis (seeded, bounded) against the live OpenAPI document, every check, positive and
    negative data: no 500, responses conform, schema-valid requests are never refused as invalid
    (issue 11, item 7) and schema-invalid ones always are."""
    run = run_schemathesis(
        live_server,
        tmp_path,
        [
            "--mode",
            "all",
            "--phases",
            "examples,coverage,fuzzing",
            "--max-examples",
            "100",
            # The figure endpoint takes the same body as /v1/plan (its schema is the same PlanRequest);
            # drawing is slow to fuzz and is tested with the figures.
            "--exclude-path",
            "/v1/plan/figure",
        ],
    )
    assert run.returncode == 0, run.stdout[-8000:] + run.stderr[-4000:]
    assert "passed" in run.stdout and "positive_data_is_not_invalid" not in run.stdout


def torque_range_nm(document: dict[str, Any]) -> tuple[float, float]:
    """The [minimum, maximum] the OpenAPI ``document`` gives each of ``limits.torque_nm`` [N m]."""

    def resolve(schema: dict[str, Any]) -> dict[str, Any]:
        while "$ref" in schema:
            node: Any = document
            for key in schema["$ref"].removeprefix("#/").split("/"):
                node = node[key]
            schema = node
        return schema

    limits = resolve(document["components"]["schemas"]["PlanRequest"]["properties"]["limits"])
    torque = resolve(limits["properties"]["torque_nm"])
    array = next(resolve(s) for s in torque.get("anyOf", [torque]) if resolve(s).get("type") == "array")
    items = resolve(array["items"])
    return float(items["minimum"]), float(items["maximum"])


#: Fuzzing cases of the anchored run (the examples and coverage phases add 17). Against commit 5a21c46
#: (torque limits only > 0), 57 to 129 of them answered 500 (issue 11 item 1) with seeds 1 to 5 and the
#: seed here, the first fuzzing case each time; without the anchor, none of 345 cases did.
ANCHORED_EXAMPLES = 200


def test_schemathesis_min_time_anchored_reaches_the_planner(live_server: LiveServer, tmp_path: Path) -> None:
    """Issue 11 item 1's region: schemathesis on POST /v1/plan with its bodies anchored at the documented
    examples as min_time requests (the hooks' before_load_schema), positive data, every check. The
    limits, method, samples and family vary over the schema; the planner, not the validation, answers
    at least 80% of the cases (all 211 on 2026-12-16); the torque limits tried reach both ends of the
    documented range; no 500. Run against commit 5a21c46 (torque limits only > 0), the same test reports
    the 500 of item 1 (its first fuzzing case with the seed here)."""
    tally = tmp_path / "tally.jsonl"
    run = run_schemathesis(
        live_server,
        tmp_path,
        [
            "--mode",
            "positive",  # the anchored document is narrower than the server: its negatives are not invalid
            "--phases",
            "examples,coverage,fuzzing",
            "--max-examples",
            str(ANCHORED_EXAMPLES),
            "--include-path",
            "/v1/plan",
            "--generation-database",
            "none",  # no examples replayed from an earlier run: the seed alone decides the cases
        ],
        env={"FFPLAN_SCHEMATHESIS_ANCHOR": "1", "FFPLAN_SCHEMATHESIS_TALLY": str(tally)},
    )
    assert run.returncode == 0, run.stdout[-8000:] + run.stderr[-4000:]
    rows = [json.loads(line) for line in tally.read_text(encoding="utf-8").splitlines()]
    assert len(rows) >= ANCHORED_EXAMPLES, len(rows)
    assert {row["phase"] for row in rows} >= {"examples", "fuzzing"}
    reached = [row for row in rows if row["status"] != 422 or row["code"] != "validation_error"]
    assert len(reached) >= 0.8 * len(rows), f"{len(reached)} of {len(rows)} cases reached the planner"
    assert all(row["status"] in (200, 422, 503) for row in rows)
    document = httpx.get(f"{live_server.base_url}/openapi.json", timeout=10).json()
    least, most = torque_range_nm(document)
    lowest = min(min(row["torque_nm"]) for row in rows)
    highest = max(max(row["torque_nm"]) for row in rows)
    assert least <= lowest <= least * 1.01, lowest
    assert most / 1.01 <= highest <= most, highest


def _comparable(body: dict[str, Any]) -> dict[str, Any]:
    """A plan answer without its wall time (which differs between runs)."""
    out: dict[str, Any] = json.loads(json.dumps(body))
    del out["solver"]["solve_time_ms"]
    return out


def assert_same_answer(actual: Any, expected: Any, where: str = "") -> None:
    """Equal JSON values; numbers within 1e-9 relative (the optimiser's last bits may differ between
    threads, see the report on solver reproducibility)."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict) and set(actual) == set(expected), where
        for key in expected:
            assert_same_answer(actual[key], expected[key], f"{where}.{key}")
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for i, (a, e) in enumerate(zip(actual, expected, strict=True)):
            assert_same_answer(a, e, f"{where}[{i}]")
    elif isinstance(expected, float) and not isinstance(expected, bool):
        assert actual == pytest.approx(expected, rel=1e-9, abs=1e-9), where
    else:
        assert actual == expected, where


#: Sends 50 concurrent plan requests (argv: base URL, JSON file of bodies, output file); run in its own
#: process so that the /healthz probe of the test is not slowed by the load generator's threads.
LOAD_SCRIPT = """
import json, sys
from concurrent.futures import ThreadPoolExecutor
import httpx
base, bodies_file, out_file = sys.argv[1:4]
bodies = json.load(open(bodies_file))
limits = httpx.Limits(max_connections=50, max_keepalive_connections=50)
with httpx.Client(base_url=base, timeout=120.0, limits=limits) as client:
    def post(i):
        r = client.post("/v1/plan", json=bodies[i % len(bodies)])
        return [i, r.status_code, r.json()]
    with ThreadPoolExecutor(max_workers=50) as pool:
        results = list(pool.map(post, range(50)))
json.dump(results, open(out_file, "w"))
"""


def test_fifty_concurrent_plans_and_a_responsive_healthz(live_server: LiveServer, tmp_path: Path) -> None:
    """50 concurrent plans all succeed with the sequential answers; /healthz answers within 100 ms."""
    requests = [
        PLAN_EXAMPLES[name]["value"] for name in ("A", "B", "C", "A_min_peak_torque", "free_attitude")
    ]
    with httpx.Client(base_url=live_server.base_url, timeout=120.0) as sequential:
        expected = [_comparable(sequential.post("/v1/plan", json=r).json()) for r in requests]
    bodies = tmp_path / "bodies.json"
    bodies.write_text(json.dumps(requests))
    out = tmp_path / "results.json"
    health_ms: list[float] = []
    with httpx.Client(base_url=live_server.base_url) as probe:
        probe.get("/healthz")  # open the connection before the load
        load = subprocess.Popen(
            [sys.executable, "-c", LOAD_SCRIPT, live_server.base_url, str(bodies), str(out)], cwd=tmp_path
        )
        try:
            deadline = time.monotonic() + 300.0
            while load.poll() is None and time.monotonic() < deadline:
                t0 = time.perf_counter()
                assert probe.get("/healthz", timeout=10.0).status_code == 200
                health_ms.append((time.perf_counter() - t0) * 1000.0)
                time.sleep(0.01)
            assert load.wait(timeout=60) == 0
        finally:
            if load.poll() is None:
                load.kill()
    results = json.loads(out.read_text())
    assert len(results) == 50
    for i, status, body in results:
        assert status == 200, body
        assert_same_answer(_comparable(body), expected[i % len(requests)])
    assert health_ms, "the plans finished before /healthz was probed"
    print("healthz probes during the load [ms]:", [round(v, 1) for v in health_ms])
    health_ms.sort()
    # /healthz within 100 ms while the plans run: required of 95% of the probes (the slowest few get a
    # generous margin for scheduling noise: the load generator shares the 2 cores with the server).
    assert health_ms[int(0.95 * (len(health_ms) - 1))] < 100.0, health_ms
    assert health_ms[-1] < 1000.0, health_ms


@pytest.mark.parametrize("path", ["/docs", "/openapi.json"])
def test_docs_are_served(live_server: LiveServer, path: str) -> None:
    """The interactive docs and the OpenAPI document are served by the live server."""
    response = httpx.get(f"{live_server.base_url}{path}", timeout=10)
    assert response.status_code == 200
