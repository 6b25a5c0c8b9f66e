"""HTTP load benchmark: a live uvicorn on loopback against the same calls made in-process.

Starts ``python -m app`` on a free 127.0.0.1 port, then for ``/v1/feasibility`` and ``/v1/plan``
(example A, and example A optimised) measures

- in-process latency: the solver call alone (``core``) and the service's whole path without HTTP
  (``service``: validate the JSON body, solve, build and serialise the answer);
- sequential HTTP latency over one keep-alive connection (p50, p99) and the overhead over ``core``,
  with two clients: httpx (what a Python user runs; about 0.6 ms of the latency is httpx itself) and a
  minimal HTTP/1.1 client on a raw socket (``raw``: what the server adds, the client's cost aside);
- the floors: ``GET /healthz`` over the raw socket (uvicorn, Starlette and loopback, no work) and with
  httpx (the same plus httpx's own cost: what no server change can remove from the httpx figures);
- throughput: a fixed number of requests from ``--concurrency`` concurrent connections (requests/s, p50,
  p99).

Every loop has a fixed count; the server is stopped at the end. Results are printed and written as JSON
to ``bench/results/`` (git-ignored). Usage: ``python bench/http_load.py [--requests 400] [--concurrency 8]``.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import math
import os
import platform
import socket
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import httpx

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import solver  # noqa: E402
from app import mapping  # noqa: E402
from app.settings import Settings  # noqa: E402
from schemas import FeasibilityRequest, PlanRequest  # noqa: E402
from schemas.examples import FEASIBILITY_EXAMPLES, PLAN_EXAMPLES  # noqa: E402


def percentile(values: list[float], q: float) -> float:
    """The q-quantile (0..1) of ``values`` by linear interpolation."""
    data = sorted(values)
    if len(data) == 1:
        return data[0]
    pos = q * (len(data) - 1)
    lo = math.floor(pos)
    hi = min(lo + 1, len(data) - 1)
    return data[lo] + (data[hi] - data[lo]) * (pos - lo)


def summary_ms(seconds: list[float]) -> dict[str, float]:
    """p50, p99, mean and count of latencies given in seconds, in milliseconds."""
    ms = [s * 1000.0 for s in seconds]
    return {
        "p50_ms": percentile(ms, 0.50),
        "p99_ms": percentile(ms, 0.99),
        "mean_ms": statistics.fmean(ms),
        "n": float(len(ms)),
    }


def time_calls(fn: Callable[[], object], count: int, warmup: int = 5) -> list[float]:
    """Wall times [s] of ``count`` calls of ``fn`` after ``warmup`` untimed calls."""
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(count):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return out


def free_port() -> int:
    """A free TCP port on 127.0.0.1."""
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


def start_server(threads: int, workers: int) -> tuple[subprocess.Popen[bytes], str]:
    """``python -m app`` on a free loopback port; returns once /healthz answers."""
    port = free_port()
    env = {
        **os.environ,
        "FFPLAN_HOST": "127.0.0.1",
        "FFPLAN_PORT": str(port),
        "FFPLAN_THREADS": str(threads),
        "FFPLAN_WORKERS": str(workers),
        "FFPLAN_LOG_LEVEL": "warning",
    }
    process = subprocess.Popen([sys.executable, "-m", "app"], cwd=ROOT, env=env)
    base = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 120.0
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError("the server exited")
        try:
            if httpx.get(f"{base}/healthz", timeout=1.0).status_code == 200:
                return process, base
        except httpx.TransportError:
            time.sleep(0.1)
    process.terminate()
    raise RuntimeError("the server did not start")


class RawClient:
    """A minimal HTTP/1.1 keep-alive client on one socket (TCP_NODELAY): sends a request, reads the
    whole answer (Content-Length framed), raises on a status other than 200."""

    def __init__(self, base: str) -> None:
        host, port = base.removeprefix("http://").split(":")
        self.sock = socket.create_connection((host, int(port)))
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)

    def request(self, method: str, path: str, body: bytes = b"") -> bytes:
        """The body of the answer to ``method path`` with the JSON ``body``."""
        head = f"{method} {path} HTTP/1.1\r\nHost: bench\r\n"
        if body:
            head += f"Content-Type: application/json\r\nContent-Length: {len(body)}\r\n"
        self.sock.sendall(head.encode() + b"\r\n" + body)
        buffer = b""
        while b"\r\n\r\n" not in buffer:
            buffer += self.sock.recv(65536)
        header, rest = buffer.split(b"\r\n\r\n", 1)
        lines = header.split(b"\r\n")
        if not lines[0].startswith(b"HTTP/1.1 200"):
            raise RuntimeError(f"{path}: {lines[0]!r}")
        length = next(
            int(line.split(b":")[1]) for line in lines if line.lower().startswith(b"content-length:")
        )
        while len(rest) < length:
            rest += self.sock.recv(65536)
        return rest

    def close(self) -> None:
        """Close the socket."""
        self.sock.close()


def interleaved(case: dict[str, Any], base: str, count: int) -> dict[str, list[float]]:
    """``count`` rounds of: the solver call, the in-process service call, one HTTP request with httpx,
    one with the raw client, a raw ``GET /healthz`` and one with httpx (each on its own keep-alive
    connection).

    Interleaving makes them see the same machine state, so that their difference is the HTTP
    overhead rather than drift between separate runs. Latencies in seconds.
    """
    out: dict[str, list[float]] = {
        "core": [],
        "service": [],
        "http": [],
        "raw": [],
        "floor": [],
        "httpx_floor": [],
    }
    raw, floor = RawClient(base), RawClient(base)
    payload = json.dumps(case["body"]).encode()
    with (
        httpx.Client(base_url=base, timeout=60.0) as client,
        httpx.Client(base_url=base, timeout=60.0) as floor_client,
    ):

        def call() -> None:
            """One request; an error status stops the benchmark."""
            response = client.post(case["path"], json=case["body"])
            response.raise_for_status()

        calls: dict[str, Callable[[], object]] = {
            "core": case["core"],
            "service": case["service"],
            "http": call,
            "raw": lambda: raw.request("POST", case["path"], payload),
            "floor": lambda: floor.request("GET", "/healthz"),
            "httpx_floor": lambda: floor_client.get("/healthz").raise_for_status(),
        }
        for fn in calls.values():
            time_calls(fn, 0, warmup=5)
        for _ in range(count):
            for name, fn in calls.items():
                t0 = time.perf_counter()
                fn()
                out[name].append(time.perf_counter() - t0)
    raw.close()
    floor.close()
    return out


async def _concurrent(
    base: str, path: str, body: dict[str, Any], total: int, concurrency: int
) -> tuple[float, list[float]]:
    latencies: list[float] = []
    remaining = total
    limits = httpx.Limits(max_connections=concurrency, max_keepalive_connections=concurrency)
    async with httpx.AsyncClient(base_url=base, timeout=120.0, limits=limits) as client:
        for _ in range(concurrency):  # open the connections
            (await client.get("/healthz")).raise_for_status()

        async def worker() -> None:
            """Send requests until the fixed count is used up."""
            nonlocal remaining
            while remaining > 0:
                remaining -= 1
                t0 = time.perf_counter()
                response = await client.post(path, json=body)
                latencies.append(time.perf_counter() - t0)
                response.raise_for_status()

        t0 = time.perf_counter()
        await asyncio.gather(*(worker() for _ in range(concurrency)))
        wall = time.perf_counter() - t0
    return wall, latencies


def concurrent(base: str, path: str, body: dict[str, Any], total: int, concurrency: int) -> dict[str, float]:
    """Throughput and latency of ``total`` requests from ``concurrency`` concurrent connections."""
    wall, latencies = asyncio.run(_concurrent(base, path, body, total, concurrency))
    return {
        "requests_per_s": total / wall,
        "wall_s": wall,
        "concurrency": float(concurrency),
        **summary_ms(latencies),
    }


def cases() -> list[dict[str, Any]]:
    """The measured calls: HTTP path and body, the solver call and the in-process service call."""
    settings = Settings().solver_settings()
    feas_body = FEASIBILITY_EXAMPLES["A"]["value"]
    feas_req = FeasibilityRequest.model_validate(feas_body)
    table1 = solver.System.table1()
    out: list[dict[str, Any]] = [
        {
            "name": "feasibility (example A)",
            "path": "/v1/feasibility",
            "body": feas_body,
            "core": lambda: solver.feasibility(
                table1, mapping.to_start(feas_req.start), mapping.to_goal(feas_req.goal)[0], settings=settings
            ),
            "service": lambda: mapping.feasibility(
                FeasibilityRequest.model_validate_json(json.dumps(feas_body)), settings
            ).model_dump_json(),
        }
    ]
    plans = {
        "plan (example A, paper b4 = -15)": PLAN_EXAMPLES["A"]["value"],
        "plan (example A, b4 = -15, 201 samples)": {**PLAN_EXAMPLES["A"]["value"], "samples": 201},
        "plan (example A, min_peak_torque, IPOPT)": PLAN_EXAMPLES["A_min_peak_torque"]["value"],
    }
    for label, body in plans.items():
        req = PlanRequest.model_validate(body)

        def core(req: PlanRequest = req) -> object:
            """The solver call alone."""
            return solver.plan(
                mapping.to_start(req.start),
                mapping.to_goal(req.goal)[0],
                duration=req.duration_s,
                objective=req.objective,
                b4=req.b4,
                samples=req.samples,
                settings=settings,
            )

        def service(body: dict[str, Any] = body) -> object:
            """The service path without HTTP: validate, solve, serialise."""
            return mapping.plan(PlanRequest.model_validate_json(json.dumps(body)), settings).model_dump_json()

        out.append({"name": label, "path": "/v1/plan", "body": body, "core": core, "service": service})
    return out


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Run the benchmark; print a table and write the JSON report. Returns the report."""
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument(
        "--requests", type=int, default=400, help="requests per endpoint in the throughput run"
    )
    parser.add_argument(
        "--sequential", type=int, default=200, help="sequential requests (and in-process calls)"
    )
    parser.add_argument(
        "--concurrency", type=int, default=8, help="concurrent connections in the throughput run"
    )
    parser.add_argument("--threads", type=int, default=2, help="the server's solver threads (FFPLAN_THREADS)")
    parser.add_argument(
        "--workers", type=int, default=Settings().workers, help="the server's processes (FFPLAN_WORKERS)"
    )
    parser.add_argument(
        "--out", type=Path, default=ROOT / "bench" / "results", help="folder for the JSON report"
    )
    args = parser.parse_args(argv)

    process, base = start_server(args.threads, args.workers)
    results: list[dict[str, Any]] = []
    try:
        for case in cases():
            rounds = interleaved(case, base, args.sequential)
            core = summary_ms(rounds["core"])
            service = summary_ms(rounds["service"])
            http_seq = summary_ms(rounds["http"])
            raw_seq = summary_ms(rounds["raw"])
            floor = summary_ms(rounds["floor"])
            httpx_floor = summary_ms(rounds["httpx_floor"])
            raw_paired = [r - c for r, c in zip(rounds["raw"], rounds["core"], strict=True)]
            paired = [h - c for h, c in zip(rounds["http"], rounds["core"], strict=True)]
            load = concurrent(base, case["path"], case["body"], args.requests, args.concurrency)
            results.append(
                {
                    "name": case["name"],
                    "path": case["path"],
                    "in_process_core": core,
                    "in_process_service": service,
                    "http_sequential": http_seq,
                    "http_overhead_p50_ms": http_seq["p50_ms"] - core["p50_ms"],
                    "http_overhead_paired_p50_ms": percentile(paired, 0.5) * 1000.0,
                    "http_overhead_over_service_p50_ms": http_seq["p50_ms"] - service["p50_ms"],
                    "raw_sequential": raw_seq,
                    "raw_overhead_p50_ms": raw_seq["p50_ms"] - core["p50_ms"],
                    "raw_overhead_paired_p50_ms": percentile(raw_paired, 0.5) * 1000.0,
                    "healthz_floor": floor,
                    "healthz_floor_httpx": httpx_floor,
                    "http_concurrent": load,
                }
            )
    finally:
        process.terminate()
        process.wait(timeout=30)

    report = {
        "benchmark": "http_load",
        "when": datetime.now(UTC).isoformat(timespec="seconds"),
        "machine": {
            "cpus": os.cpu_count(),
            "python": platform.python_version(),
            "platform": platform.platform(),
        },
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "results": results,
    }
    columns = (
        "core p50", "svc p50", "http p50", "overhead", "raw p50", "raw over", "floor", "httpx flr", "req/s",
        "load p50", "load p99",
    )  # fmt: skip
    print(f"{'call':44}" + "".join(f"{c:>10}" for c in columns))
    for r in results:
        values = (
            r["in_process_core"]["p50_ms"],
            r["in_process_service"]["p50_ms"],
            r["http_sequential"]["p50_ms"],
            r["http_overhead_p50_ms"],
            r["raw_sequential"]["p50_ms"],
            r["raw_overhead_p50_ms"],
            r["healthz_floor"]["p50_ms"],
            r["healthz_floor_httpx"]["p50_ms"],
            r["http_concurrent"]["requests_per_s"],
            r["http_concurrent"]["p50_ms"],
            r["http_concurrent"]["p99_ms"],
        )
        print(f"{r['name']:44}" + "".join(f"{v:10.2f}" for v in values))
    print(
        "(milliseconds; overhead = http p50 - core p50 (httpx client), raw over = raw p50 - core p50 (raw "
        "socket client); floor, httpx flr = GET /healthz with each client: httpx flr - floor is httpx's own "
        f"cost; load: {args.requests} requests from {args.concurrency} connections)"
    )
    args.out.mkdir(parents=True, exist_ok=True)
    path = args.out / f"http_load-{datetime.now(UTC).strftime('%Y%m%dT%H%M%SZ')}.json"
    path.write_text(json.dumps(report, indent=2))
    print(f"written: {path}")
    return report


if __name__ == "__main__":
    main()
