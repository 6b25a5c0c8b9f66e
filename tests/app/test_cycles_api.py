"""Multi-cycle manoeuvres and attitudes as orientations through POST /v1/plan and /v1/feasibility."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import httpx
import pytest

import solver
from schemas.examples import PLAN_EXAMPLES
from tests.app.reference import assert_plan_matches, joint
from tests.app.test_cli import ffplan
from tests.cli_helpers import summary_row, write_json

A: dict[str, Any] = PLAN_EXAMPLES["A_min_peak_torque"]["value"]
PROBLEM = "application/problem+json"


def body_a(theta0_deg: float, **extra: Any) -> dict[str, Any]:
    """Example A (joint form) with another goal attitude and extra request fields."""
    body: dict[str, Any] = copy.deepcopy(A)
    body["goal"]["theta0_deg"] = theta0_deg
    body["samples"] = 101
    body.update(extra)
    return body


def direct(body: dict[str, Any], **kwargs: Any) -> solver.PlanResult:
    """The same request through solver.plan."""
    limits = body.get("limits", {})
    return solver.plan(
        joint(body["start"]),
        joint(body["goal"]),
        duration=body.get("duration_s", 10.0),
        objective=solver.Objective(body.get("objective", "min_peak_torque")),
        limits=solver.Limits(torque=tuple(limits["torque_nm"]) if limits.get("torque_nm") else None),
        samples=body["samples"],
        max_sweep=math.radians(body.get("max_sweep_deg", 180.0)),
        attitude=solver.Attitude(body.get("attitude", "angle")),
        allow_cycles=body.get("allow_cycles", True),
    )


@pytest.mark.parametrize("theta0_deg", [180.0, 300.0, -120.0])
@pytest.mark.parametrize(
    "extra",
    [{}, {"objective": "min_torque_squared"}, {"objective": "min_time", "limits": {"torque_nm": [5.0, 2.0]}}],
)
def test_plan_beyond_the_bounds_lists_every_step(
    client: httpx.Client, theta0_deg: float, extra: dict[str, Any]
) -> None:
    """A goal beyond the tight bounds plans (200, method multi_step): every step in segments, the count
    and each cycle's rotation, a trajectory over the whole manoeuvre ending at the goal attitude; the
    values are solver.plan's."""
    body = body_a(theta0_deg, **extra)
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 200, response.text
    out = response.json()
    assert out["method"] == "multi_step" and out["cycles"] >= 1
    assert len(out["cycle_rotation_deg"]) == out["cycles"]
    assert len(out["segments"]) >= 4 * out["cycles"]
    assert {s["kind"] for s in out["segments"]} == {"elbow", "locked_elbow"}
    assert out["trajectory"]["t_s"][-1] == pytest.approx(out["duration_s"], rel=1e-12)
    assert out["trajectory"]["theta0_deg"][-1] == pytest.approx(theta0_deg, abs=1e-7)
    assert out["theta0_final_deg"] == pytest.approx(theta0_deg, abs=1e-7)
    ends = [s["start_s"] + s["duration_s"] for s in out["segments"]]
    assert ends[-1] == pytest.approx(out["duration_s"], rel=1e-12)
    assert_plan_matches(out, direct(body))


def test_allow_cycles_false_answers_as_before(client: httpx.Client) -> None:
    """allow_cycles false: 422 outside_physical_bounds with bounds_deg, the bound's sentence as detail."""
    body = body_a(180.0, allow_cycles=False)
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 422 and response.headers["content-type"] == PROBLEM
    problem = response.json()
    assert problem["code"] == problem["plan_status"] == "outside_physical_bounds"
    result = direct(body)
    assert problem["detail"] == result.message and "beyond the upper tight bound" in result.message
    tight = [math.degrees(result.bounds.tight.lo), math.degrees(result.bounds.tight.hi)]
    assert problem["bounds_deg"]["tight"] == pytest.approx(tight, abs=1e-9)


def test_orientation_plans_the_equivalent_attitude(client: httpx.Client) -> None:
    """Start −50°, goal 360° as an orientation: one smooth step to 0° (theta0_final_deg says so)."""
    out = client.post("/v1/plan", json=body_a(360.0, attitude="orientation")).json()
    assert out["method"] == "single_step" and out["cycles"] == 0 and out["cycle_rotation_deg"] == []
    assert out["theta0_final_deg"] == pytest.approx(0.0, abs=1e-7)
    angle = client.post("/v1/plan", json=body_a(360.0)).json()
    assert angle["method"] == "multi_step" and angle["theta0_final_deg"] == pytest.approx(360.0, abs=1e-7)


def test_method_multi_step_is_forced(client: httpx.Client) -> None:
    """method multi_step within the bounds: the final approach alone (three steps), zero cycles."""
    out = client.post("/v1/plan", json=body_a(0.0, method="multi_step")).json()
    assert out["method"] == "multi_step" and out["cycles"] == 0


def test_feasibility_verdict_multi_step(client: httpx.Client) -> None:
    """/v1/feasibility beyond the bounds: verdict multi_step with the least count and the largest
    rotation per cycle (4 α3/α0 · max_sweep); allow_cycles false: infeasible as before."""
    k = solver.System.table1().coefficients
    request = {"start": A["start"], "goal": {**A["goal"], "theta0_deg": 300.0}, "max_sweep_deg": 90.0}
    out = client.post("/v1/feasibility", json=request).json()
    assert out["verdict"] == "multi_step" and out["within_bounds"] is False
    assert out["multi_step"]["feasible"] is True
    assert out["multi_step"]["max_rotation_per_cycle_deg"] == pytest.approx(
        math.degrees(4 * k.alpha3 / k.alpha0 * math.pi / 2), rel=1e-12
    )
    plan = client.post("/v1/plan", json=body_a(300.0, max_sweep_deg=90.0)).json()
    assert out["multi_step"]["cycles"] == plan["cycles"] >= 1
    off = client.post("/v1/feasibility", json={**request, "allow_cycles": False}).json()
    assert off["verdict"] == "infeasible"
    assert off["multi_step"] == {"feasible": False, "cycles": None, "max_rotation_per_cycle_deg": None}
    inside = client.post("/v1/feasibility", json={**request, "goal": A["goal"]}).json()
    assert inside["verdict"] == "single_step" and inside["multi_step"]["cycles"] == 0


@pytest.mark.parametrize(
    ("extra", "field"),
    [
        ({"max_sweep_deg": 0.0}, "max_sweep_deg"),
        ({"max_sweep_deg": 5e-324}, "max_sweep_deg"),
        ({"max_sweep_deg": 361.0}, "max_sweep_deg"),
        ({"max_sweep_deg": "90"}, "max_sweep_deg"),
        ({"allow_cycles": "yes"}, "allow_cycles"),
        ({"attitude": "heading"}, "attitude"),
        ({"method": "multi_step", "objective": "fixed_b4", "b4": 1.0}, "method"),
    ],
)
def test_bad_cycle_fields_name_the_field(client: httpx.Client, extra: dict[str, Any], field: str) -> None:
    """Bad values of the new fields: 422 validation_error naming the field."""
    response = client.post("/v1/plan", json=body_a(180.0, **extra))
    assert response.status_code == 422 and response.headers["content-type"] == PROBLEM
    assert [e["field"] for e in response.json()["errors"]] == [field]


def test_orientation_with_a_window_names_attitude(client: httpx.Client) -> None:
    """attitude orientation with theta0_window_deg: 422 naming attitude."""
    body = body_a(0.0, attitude="orientation")
    del body["goal"]["theta0_deg"]
    body["goal"]["theta0_window_deg"] = [0.0, 10.0]
    response = client.post("/v1/plan", json=body)
    assert response.status_code == 422
    assert [e["field"] for e in response.json()["errors"]] == ["attitude"]


def test_cli_summarises_a_multi_step_plan_and_report(tmp_path: Path) -> None:
    """ffplan plan / feasibility on a goal 350° away: the step counts, the cycles with their rotations,
    the verdict multi_step with the count needed; --out holds the whole plan."""
    body = body_a(300.0)
    path = write_json(tmp_path / "far.json", body)
    run = ffplan("plan", str(path), "--out", str(tmp_path / "plan.json"))
    assert run.returncode == 0, run.stderr
    plan = json.loads((tmp_path / "plan.json").read_text(encoding="utf-8"))
    assert summary_row(run.stdout, "method") == "multi_step"
    assert summary_row(run.stdout, "steps").startswith(f"{len(plan['segments'])}: ")
    rotations = ", ".join(f"{r:.2f}°" for r in plan["cycle_rotation_deg"])
    assert summary_row(run.stdout, "cycles") == f"{plan['cycles']}, turning the base by {rotations}"
    report = ffplan("feasibility", "-", stdin=json.dumps({"start": body["start"], "goal": body["goal"]}))
    assert report.returncode == 0, report.stderr
    assert summary_row(report.stdout, "verdict") == "multi_step"
    cycles_row = summary_row(report.stdout, "cycles")
    assert cycles_row.startswith(f"{plan['cycles']} needed (at most 144.76° per cycle")


def test_figures_of_a_multi_step_plan(client: httpx.Client) -> None:
    """Every figure kind draws a multi-step plan: snapshots at each step boundary (one base per boundary
    in the SVG), trajectories and torques with the step boundaries marked."""
    body = body_a(180.0)
    plan = client.post("/v1/plan", json=body).json()
    steps = len(plan["segments"])
    svg = client.post("/v1/plan/figure?kind=snapshots&format=svg", json=body)
    assert svg.status_code == 200, svg.text
    text = svg.text
    assert all(f'id="base-{i}"' in text for i in range(steps + 1)) and f'id="base-{steps + 1}"' not in text
    assert f"{steps} steps, {plan['cycles']} cycle(s)" in text
    for kind in ("trajectory", "torques", "feasibility"):
        drawn = client.post(f"/v1/plan/figure?kind={kind}&format=png", json=body)
        assert drawn.status_code == 200 and drawn.headers["content-type"] == "image/png", kind
