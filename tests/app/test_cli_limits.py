"""``ffplan plan`` with joint ranges and a keep-out disc (issue 12): the same JSON as ``POST /v1/plan``,
run as a user runs it (the installed console script in a subprocess)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from schemas import PlanResponse
from tests.app.test_cli import ffplan
from tests.cli_helpers import summary_row, write_json

A_START = {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0}
A_GOAL = {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0}
LIMITS = {"q2_deg": [20.0, 100.0], "keep_out_radius_m": 0.95}
BODY: dict[str, Any] = {"start": A_START, "goal": A_GOAL, "limits": LIMITS, "samples": 2001}


def test_plan_keeps_the_ranges_and_prints_the_margins(tmp_path: Path) -> None:
    run = ffplan("plan", str(write_json(tmp_path / "a.json", BODY)), "--out", str(tmp_path / "plan.json"))
    assert run.returncode == 0, run.stderr
    plan = PlanResponse.model_validate_json((tmp_path / "plan.json").read_text(encoding="utf-8"))
    q2 = np.array(plan.trajectory.theta2_deg) - np.array(plan.trajectory.theta1_deg)
    assert q2.min() >= 20.0 - 1e-7 and q2.max() <= 100.0 + 1e-7
    m = plan.margins
    assert m.q2_deg is not None and m.keep_out_m is not None and m.q1_deg is None
    row = summary_row(run.stdout, "margins")
    assert row.startswith(f"q2 {m.q2_deg:.3f}°, keep-out {m.keep_out_m:.4g} m"), row


def test_a_range_the_start_breaks_exits_2_naming_the_field_and_value(tmp_path: Path) -> None:
    body = {**BODY, "limits": {"q2_deg": [40.0, 100.0]}}
    run = ffplan("plan", str(write_json(tmp_path / "bad.json", body)))
    assert run.returncode == 2, (run.stdout, run.stderr)
    assert "limits.q2_deg: value [40, 100]: must contain the start's q2 = 30°" in run.stderr
    assert run.stdout == "" and "Traceback" not in run.stderr


def test_batch_lines_with_ranges(tmp_path: Path) -> None:
    lines = [BODY, {**BODY, "limits": {"keep_out_radius_m": 1.5}}, {**BODY, "limits": {"q1_deg": [5, 5]}}]
    source = tmp_path / "ranges.jsonl"
    source.write_text("".join(json.dumps(line) + "\n" for line in lines), encoding="utf-8")
    out = tmp_path / "answers.jsonl"
    run = ffplan("plan", "--batch", str(source), "--out", str(out))
    assert run.returncode == 2, run.stderr[-2000:]
    answers = [json.loads(line) for line in out.read_text(encoding="utf-8").splitlines()]
    assert [(a["status"], a.get("code")) for a in answers] == [
        ("ok", None),
        ("bad_input", "validation_error"),
        ("bad_input", "validation_error"),
    ]
    assert answers[1]["problem"]["detail"].startswith("limits.keep_out_radius_m = 1.5: ")
    assert answers[2]["problem"]["detail"] == "limits.q1_deg = [5, 5]: needs lo < hi"


def test_feasibility_of_a_plan_request_applies_its_ranges(tmp_path: Path) -> None:
    """``ffplan feasibility`` of a plan request with ranges (and a torque limit, which it leaves out):
    the tight bounds are fact 4's over cos q2 in [cos 100°, cos 20°]: [43.5524°, 83.8439°]
    (tests/app/test_limits_api.py computes them from the α's)."""
    body = {**BODY, "limits": {"q2_deg": [20.0, 100.0], "torque_nm": [50.0, 50.0]}}
    run = ffplan("feasibility", str(write_json(tmp_path / "a.json", body)))
    assert run.returncode == 0, run.stderr
    assert summary_row(run.stdout, "tight bounds") == "[43.55°, 83.84°]"
    plain = ffplan("feasibility", str(write_json(tmp_path / "b.json", {**BODY, "limits": {}})))
    assert summary_row(plain.stdout, "tight bounds") == "[13.65°, 86.03°]"
