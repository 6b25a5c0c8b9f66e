"""The ``ffplan`` console script, run as a user runs it: in a subprocess, reading its output and status."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import httpx
import pytest
from PIL import Image

from app.cli import main
from figures import FigureKind, pixel_size
from schemas import FeasibilityResponse, PlanResponse
from schemas.examples import PLAN_EXAMPLES
from tests.app.conftest import free_port
from tests.cli_helpers import summary_row, write_json

FFPLAN = Path(sys.executable).parent / "ffplan"

A_BODY: dict[str, Any] = PLAN_EXAMPLES["A"]["value"]


def ffplan(*args: str, cwd: Path | None = None, stdin: str | None = None) -> subprocess.CompletedProcess[str]:
    """Run the installed console script."""
    assert FFPLAN.exists(), f"the ffplan console script is not installed at {FFPLAN} (pip install -e .)"
    return subprocess.run(
        [str(FFPLAN), *args], capture_output=True, text=True, timeout=120, cwd=cwd, input=stdin, check=False
    )


def test_example_a_prints_b4_final_attitude_and_peak_torques(tmp_path: Path) -> None:
    run = ffplan("example", "A", "--figures", str(tmp_path / "figs"))
    assert run.returncode == 0, run.stderr
    out = run.stdout
    b4 = float(summary_row(out, "b4"))
    if A_BODY.get("objective") == "fixed_b4":
        assert b4 == A_BODY["b4"]
    assert summary_row(out, "θ0_fin").startswith("0.000°")
    assert "Δθ0 50.000°" in summary_row(out, "θ0_fin")
    torque = re.fullmatch(r"\|τ1\| = ([\d.]+) N m, \|τ2\| = ([\d.]+) N m", summary_row(out, "peak torque"))
    assert torque and float(torque.group(1)) > 0 and float(torque.group(2)) > 0
    assert summary_row(out, "method") == "single_step"
    assert "|x| <= 1 holds" in summary_row(out, "certificate")
    assert len(out.splitlines()) <= 24, "the summary fits one screen"
    # --figures wrote every kind, as PNGs of the figure's size.
    for kind in FigureKind:
        path = tmp_path / "figs" / f"{kind.value}.png"
        assert path.stat().st_size > 5000, path
        with Image.open(path) as image:
            assert image.size == pixel_size(kind)
    assert str(tmp_path / "figs" / "snapshots.png") in summary_row(out, "figures")


def test_plan_writes_the_service_answer_and_svg_figures(tmp_path: Path) -> None:
    request = write_json(tmp_path / "b.json", PLAN_EXAMPLES["B"]["value"])
    run = ffplan(
        "plan",
        str(request),
        "--out",
        str(tmp_path / "plan.json"),
        "--figures",
        "out",
        "--format",
        "svg",
        cwd=tmp_path,
    )
    assert run.returncode == 0, run.stderr
    plan = PlanResponse.model_validate_json((tmp_path / "plan.json").read_text(encoding="utf-8"))
    assert plan.status == "ok" and abs(plan.theta0_final_deg) < 1e-9
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == sorted(
        f"{k.value}.svg" for k in FigureKind
    )
    assert (tmp_path / "out" / "snapshots.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")


@pytest.mark.parametrize(
    ("body", "where"),
    [
        ({**A_BODY, "duration_s": -1.0}, "duration_s"),
        (
            {**A_BODY, "goal": {"theta0_deg": 0.0, "theta1_deg": "sixty", "theta2_deg": 30.0}},
            "goal.theta1_deg",
        ),
        (
            {**A_BODY, "goal": {"theta0_deg": 0.0, "end_effector_m": [3.0, 0.0], "elbow": "positive"}},
            "goal.end_effector_m",
        ),
        ({**A_BODY, "colour": "red"}, "colour"),
    ],
    ids=["negative-duration", "string-angle", "unreachable", "unknown-field"],
)
def test_bad_input_exits_2_naming_the_field(tmp_path: Path, body: dict[str, Any], where: str) -> None:
    run = ffplan("plan", str(write_json(tmp_path / "bad.json", body)))
    assert run.returncode == 2, (run.stdout, run.stderr)
    assert where in run.stderr
    assert run.stdout == ""


def test_unreadable_and_malformed_files_exit_2(tmp_path: Path) -> None:
    missing = ffplan("plan", str(tmp_path / "nope.json"))
    assert missing.returncode == 2 and "no such file" in missing.stderr
    (tmp_path / "broken.json").write_text("{not json", encoding="utf-8")
    broken = ffplan("feasibility", str(tmp_path / "broken.json"))
    assert broken.returncode == 2 and "not valid JSON" in broken.stderr
    usage = ffplan("example", "D")
    assert usage.returncode == 2 and "invalid choice" in usage.stderr


def test_refused_plan_exits_1_with_the_reason(tmp_path: Path) -> None:
    body = {**A_BODY, "goal": {**A_BODY["goal"], "theta0_deg": 120.0}, "allow_cycles": False}
    run = ffplan("plan", str(write_json(tmp_path / "far.json", body)))
    assert run.returncode == 1
    assert "outside_physical_bounds" in run.stderr and "tight bound" in run.stderr


def test_feasibility_prints_the_bounds_and_verdict(tmp_path: Path) -> None:
    body = {"start": A_BODY["start"], "goal": A_BODY["goal"]}
    run = ffplan("feasibility", "-", "--out", str(tmp_path / "report.json"), stdin=json.dumps(body))
    assert run.returncode == 0, run.stderr
    assert summary_row(run.stdout, "verdict") == "single_step"
    assert summary_row(run.stdout, "tight bounds") == "[13.65°, 86.03°]"
    assert summary_row(run.stdout, "paper bounds") == "[8.96°, 91.79°]"
    report = FeasibilityResponse.model_validate_json((tmp_path / "report.json").read_text(encoding="utf-8"))
    assert report.within_bounds


def test_batch_shows_progress_and_keeps_going(tmp_path: Path) -> None:
    good = json.dumps(A_BODY)
    far = json.dumps({**A_BODY, "goal": {**A_BODY["goal"], "theta0_deg": 120.0}, "allow_cycles": False})
    source = tmp_path / "many.jsonl"
    source.write_text("\n".join([good, far, "{broken", good]) + "\n", encoding="utf-8")
    run = ffplan("plan", "--batch", str(source), "--out", str(tmp_path / "answers.jsonl"))
    assert run.returncode == 2  # a line was bad input
    for done in range(1, 5):
        assert f"plan {done}/4 ({100 * done // 4}%)" in run.stderr
    assert "many.jsonl:3: not valid JSON" in run.stderr
    assert "2 of 4 planned" in run.stdout
    answers = [
        json.loads(line) for line in (tmp_path / "answers.jsonl").read_text(encoding="utf-8").splitlines()
    ]
    assert [a["line"] for a in answers] == [1, 2, 3, 4]
    assert [(a["status"], a.get("code")) for a in answers] == [
        ("ok", None),
        ("refused", "outside_physical_bounds"),
        ("bad_input", "validation_error"),
        ("ok", None),
    ]
    assert answers[1]["problem"]["status"] == 422


@pytest.mark.parametrize("command", [[], ["serve"], ["plan"], ["feasibility"], ["example"]])
def test_every_command_has_help(command: list[str], capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exit_info:
        main([*command, "--help"])
    assert exit_info.value.code == 0
    assert "usage: ffplan" in capsys.readouterr().out


def test_batch_and_figures_do_not_mix(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--batch", str(tmp_path / "x.jsonl"), "--figures", str(tmp_path)]) == 2
    assert "--batch" in capsys.readouterr().err


def test_serve_runs_the_service_and_the_page() -> None:
    port = free_port()
    process = subprocess.Popen(
        [str(FFPLAN), "serve", "--host", "127.0.0.1", "--port", str(port)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env={**os.environ, "FFPLAN_WARMUP": "false", "FFPLAN_LOG_LEVEL": "warning"},
    )
    try:
        deadline = time.monotonic() + 60.0
        while True:
            assert process.poll() is None, process.stderr.read().decode() if process.stderr else ""
            try:
                page = httpx.get(f"http://127.0.0.1:{port}/", timeout=1.0)
                break
            except httpx.TransportError:
                assert time.monotonic() < deadline, "ffplan serve did not start"
                time.sleep(0.1)
        assert page.status_code == 200 and "<title>ffplan" in page.text
        health = httpx.get(f"http://127.0.0.1:{port}/healthz", timeout=5.0)
        assert health.status_code == 200
    finally:
        process.terminate()
        process.wait(timeout=10)
