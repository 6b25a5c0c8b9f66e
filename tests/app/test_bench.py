"""bench/http_load.py runs (with tiny counts) and writes its JSON report."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from tests.app.conftest import ROOT


def test_http_load_benchmark_smoke(tmp_path: Path) -> None:
    """A bounded run starts its own server, measures every call and writes a report."""
    run = subprocess.run(
        [
            sys.executable,
            str(ROOT / "bench" / "http_load.py"),
            "--requests",
            "8",
            "--sequential",
            "3",
            "--concurrency",
            "2",
            "--threads",
            "1",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
    )
    assert run.returncode == 0, run.stdout + run.stderr
    reports = list(tmp_path.glob("http_load-*.json"))
    assert len(reports) == 1
    report = json.loads(reports[0].read_text())
    assert {r["path"] for r in report["results"]} == {"/v1/feasibility", "/v1/plan"}
    for r in report["results"]:
        assert r["http_concurrent"]["requests_per_s"] > 0
        assert r["http_sequential"]["p50_ms"] > 0 and r["in_process_core"]["p50_ms"] > 0
