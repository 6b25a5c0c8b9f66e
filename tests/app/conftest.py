"""Fixtures for the service tests: an in-process test client and a real uvicorn process on loopback."""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import httpx
import pytest
import uvicorn

with warnings.catch_warnings():
    warnings.simplefilter("ignore")  # starlette's notice about httpx in its test client
    from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings

ROOT = Path(__file__).resolve().parents[2]


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on right now (the OS picks it for port 0)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        port: int = sock.getsockname()[1]
        return port


@dataclass
class LiveServer:
    """A running ``python -m app`` process."""

    process: subprocess.Popen[bytes]
    base_url: str
    log: Path

    def output(self) -> str:
        """What the server printed so far."""
        return self.log.read_text(errors="replace")


def start_server(env: dict[str, str] | None = None, timeout_s: float = 60.0) -> LiveServer:
    """Start the service the way ``make run`` does, on a free loopback port, and wait for /healthz."""
    for _attempt in range(3):
        port = free_port()
        log = Path(tempfile.mkstemp(prefix="ffplan-server-", suffix=".log")[1])
        full_env = {
            **os.environ,
            "FFPLAN_HOST": "127.0.0.1",
            "FFPLAN_PORT": str(port),
            "FFPLAN_LOG_LEVEL": "warning",
            **(env or {}),
        }
        with log.open("wb") as out:
            process = subprocess.Popen(
                [sys.executable, "-m", "app"], cwd=ROOT, env=full_env, stdout=out, stderr=subprocess.STDOUT
            )
        server = LiveServer(process, f"http://127.0.0.1:{port}", log)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and process.poll() is None:
            try:
                if httpx.get(f"{server.base_url}/healthz", timeout=1.0).status_code == 200:
                    return server
            except httpx.TransportError:
                pass
            time.sleep(0.05)
        stop_server(server)
    raise RuntimeError(f"the service did not start:\n{server.output()}")


def stop_server(server: LiveServer) -> None:
    """Terminate the server process (kill it if it does not stop within 10 s)."""
    if server.process.poll() is None:
        server.process.terminate()
        try:
            server.process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.process.kill()
            server.process.wait(timeout=10)


@contextmanager
def thread_server(settings: Settings) -> Iterator[str]:
    """A real uvicorn serving ``create_app(settings)`` in a thread of this process (so that a test can
    monkeypatch what the server calls); yields its base URL, stops it afterwards."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    sock.bind(("127.0.0.1", 0))
    port = sock.getsockname()[1]
    config = uvicorn.Config(create_app(settings), log_level="critical", lifespan="on")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, kwargs={"sockets": [sock]}, daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 30.0
        while not server.started:
            assert thread.is_alive() and time.monotonic() < deadline, "the threaded server did not start"
            time.sleep(0.01)
        yield f"http://127.0.0.1:{port}"
    finally:
        server.should_exit = True
        thread.join(timeout=30)
        sock.close()


@pytest.fixture(scope="session")
def live_server() -> Iterator[LiveServer]:
    """One real uvicorn process for the whole session (2 solver threads)."""
    server = start_server({"FFPLAN_THREADS": "2"})
    try:
        yield server
    finally:
        stop_server(server)


@pytest.fixture(scope="session")
def test_client() -> Iterator[TestClient]:
    """FastAPI's in-process test client over a fresh application (lifespan run)."""
    with TestClient(create_app(Settings(warmup=False, threads=2))) as client:
        yield client


@pytest.fixture(scope="session")
def live_client(live_server: LiveServer) -> Iterator[httpx.Client]:
    """An HTTP client of the live server."""
    with httpx.Client(base_url=live_server.base_url, timeout=60.0) as client:
        yield client


@pytest.fixture(params=["testclient", "live"])
def client(request: pytest.FixtureRequest) -> httpx.Client:
    """Each test using it runs twice: through the test client and against the live server."""
    fixture = "test_client" if request.param == "testclient" else "live_client"
    value: httpx.Client = request.getfixturevalue(fixture)
    return value
