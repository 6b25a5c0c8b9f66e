"""A request's time limit bounds its whole work (issue 11, item 4).

With FFPLAN_REQUEST_TIMEOUT_S=0.1, two 20001-sample figure requests used to answer 503 at about 120 ms
while their drawing went on in the pool threads, so that a feasibility request sent right after (8 ms
alone) was itself answered 503 in 3 of 5 trials. Now the deadline is checked between the stages
(solve → report → draw), a call still queued at it does not start, and figures are drawn from at most
2001 samples: the next cheap request is answered normally.
"""

from __future__ import annotations

from collections.abc import Iterator
from concurrent.futures import ThreadPoolExecutor
from typing import Any

import httpx
import pytest

from schemas import FeasibilityResponse, ProblemDetail
from schemas.examples import FEASIBILITY_EXAMPLES, PLAN_EXAMPLES
from tests.app.conftest import LiveServer, start_server, stop_server

HEAVY: dict[str, Any] = {**PLAN_EXAMPLES["A_min_peak_torque"]["value"], "samples": 20001}
CHEAP: dict[str, Any] = FEASIBILITY_EXAMPLES["A"]["value"]


@pytest.fixture(scope="module")
def hurried_server() -> Iterator[LiveServer]:
    """A live service whose requests have 0.1 s each (2 solver threads, one process)."""
    server = start_server({"FFPLAN_REQUEST_TIMEOUT_S": "0.1", "FFPLAN_THREADS": "2", "FFPLAN_WORKERS": "1"})
    try:
        yield server
    finally:
        stop_server(server)


def test_cheap_request_after_timed_out_figures_is_answered(hurried_server: LiveServer) -> None:
    """Five trials: two heavy figure requests at once (503 solver_timeout, or a figure if the machine
    is fast enough), then a feasibility request, which must be the normal 200 report every time."""
    url = f"{hurried_server.base_url}/v1/plan/figure"
    with (
        httpx.Client(base_url=hurried_server.base_url, timeout=30.0) as client,
        ThreadPoolExecutor(2) as pool,
    ):
        client.post("/v1/feasibility", json=CHEAP).raise_for_status()  # open the connection
        for trial in range(5):
            figures = list(
                pool.map(
                    lambda kind: httpx.post(url, params={"kind": kind}, json=HEAVY, timeout=30.0),
                    ["trajectory", "snapshots"],
                )
            )
            for figure in figures:
                if figure.status_code != 200:
                    assert figure.status_code == 503, figure.text
                    assert ProblemDetail.model_validate_json(figure.content).code == "solver_timeout"
            cheap = client.post("/v1/feasibility", json=CHEAP)
            assert cheap.status_code == 200, (trial, cheap.text)
            assert FeasibilityResponse.model_validate_json(cheap.content).verdict == "single_step"


def test_deadline_does_not_split_the_solver_caches() -> None:
    """Requests differ in their deadline only: their solver settings compare and hash equal, so the
    NLPs cached by settings are built once, not once per request."""
    from app.settings import Settings

    settings = Settings(warmup=False)
    first, second = settings.solver_settings(deadline=1.0), settings.solver_settings(deadline=2.0)
    assert first == second and hash(first) == hash(second)
    assert (first.deadline, second.deadline) == (1.0, 2.0)
