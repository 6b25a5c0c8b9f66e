"""Start-up of the application: the thread switch interval and the warm-up."""

from __future__ import annotations

import sys

from fastapi.testclient import TestClient

from app.main import create_app
from app.settings import Settings


def test_startup_sets_the_switch_interval_and_serves() -> None:
    before = sys.getswitchinterval()
    try:
        with TestClient(create_app(Settings(switch_interval_s=0.002, warmup=False, threads=1))) as client:
            assert abs(sys.getswitchinterval() - 0.002) < 1e-9
            assert client.get("/healthz").status_code == 200
    finally:
        sys.setswitchinterval(before)
