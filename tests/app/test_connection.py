"""An unexpected failure is a 500 problem and leaves the keep-alive connection usable (issue 11, item 2).

Before the fix, Starlette's ServerErrorMiddleware answered the 500 and re-raised; uvicorn then closed the
connection without ``Connection: close``, and the client's next request on it failed with ECONNRESET.
"""

from __future__ import annotations

from typing import Any

import httpx
import pytest

import solver
from app.settings import Settings
from schemas import PlanResponse, ProblemDetail
from schemas.examples import PLAN_EXAMPLES
from tests.app.conftest import thread_server

A_BODY: dict[str, Any] = PLAN_EXAMPLES["A"]["value"]
#: The sample count that makes the patched solver fail (any other plans normally).
FAILING_SAMPLES = 7


def test_a_500_keeps_the_connection_usable(monkeypatch: pytest.MonkeyPatch) -> None:
    """One httpx.Client alternates a request whose solve raises and a valid one, ten times: every
    failing one is a 500 internal_error problem, every valid one a 200 plan, on the same connection."""
    original = solver.plan

    def flaky(*args: Any, **kwargs: Any) -> solver.PlanResult:
        """solver.plan, except that it fails for FAILING_SAMPLES samples."""
        if kwargs.get("samples") == FAILING_SAMPLES:
            raise RuntimeError("a bug in the solver")
        return original(*args, **kwargs)

    monkeypatch.setattr(solver, "plan", flaky)
    peers: set[object] = set()
    with (
        thread_server(Settings(warmup=False, threads=2)) as base,
        httpx.Client(base_url=base, timeout=60) as client,
    ):
        for _ in range(10):
            failed = client.post("/v1/plan", json={**A_BODY, "samples": FAILING_SAMPLES})
            assert failed.status_code == 500
            assert failed.headers["content-type"] == "application/problem+json"
            problem = ProblemDetail.model_validate_json(failed.content)
            assert problem.code == "internal_error" and "solver" not in problem.detail
            assert failed.headers.get("connection", "").lower() != "close"
            ok = client.post("/v1/plan", json=A_BODY)
            assert ok.status_code == 200, ok.text
            assert PlanResponse.model_validate_json(ok.content).status == "ok"
            stream = ok.extensions["network_stream"]
            peers.add(stream.get_extra_info("client_addr"))
    assert len(peers) == 1, f"the connection was replaced: {peers}"
