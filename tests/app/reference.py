"""Direct solver calls for the examples, and comparisons of HTTP answers with them."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

import solver
from schemas.examples import PLAN_EXAMPLES

REL = 1e-9
ABS = 1e-9


def rad(values: list[float]) -> list[float]:
    """Degrees to radians."""
    return [math.radians(v) for v in values]


def joint(config: dict[str, Any]) -> solver.JointConfig:
    """A joint-form configuration from its JSON (degrees)."""
    return solver.JointConfig(
        math.radians(config["theta0_deg"]),
        math.radians(config["theta1_deg"]),
        math.radians(config["theta2_deg"]),
    )


def direct_plan(name: str) -> solver.PlanResult:
    """Plan example ``name`` (joint form, Table 1) with the solver itself."""
    value = PLAN_EXAMPLES[name]["value"]
    return solver.plan(
        joint(value["start"]),
        joint(value["goal"]),
        duration=value.get("duration_s", 10.0),
        objective=solver.Objective(value.get("objective", "min_peak_torque")),
        b4=value.get("b4"),
        samples=value.get("samples", 201),
    )


def close(actual: Any, expected: Any) -> bool:
    """Numbers (or lists of them) equal within the comparison tolerance."""
    return bool(actual == pytest.approx(expected, rel=REL, abs=ABS))


def assert_plan_matches(body: dict[str, Any], result: solver.PlanResult) -> None:
    """The HTTP answer ``body`` carries the values of the solver's ``result``."""
    assert result.success and result.plan is not None
    p = result.plan
    deg = np.degrees
    assert body["status"] == "ok"
    assert body["method"] == p.method.value
    assert close(body["duration_s"], p.duration)
    assert close(body["theta0_final_deg"], math.degrees(p.theta0_final))
    assert (body["b4"] is None) == (p.b4 is None)
    if p.b4 is not None:
        assert close(body["b4"], p.b4)
    assert close(body["coefficients"], list(p.coefficients))
    assert close(
        body["bounds_deg"]["paper"],
        [math.degrees(result.bounds.paper.lo), math.degrees(result.bounds.paper.hi)],
    )
    assert close(
        body["bounds_deg"]["tight"],
        [math.degrees(result.bounds.tight.lo), math.degrees(result.bounds.tight.hi)],
    )
    assert close(body["certificate"]["x_min"], p.certificate.x_min)
    assert close(body["certificate"]["x_max"], p.certificate.x_max)
    assert body["certificate"]["exact"] is p.certificate.exact
    assert close(body["peak_torque_nm"], list(p.peak_torque))
    assert close(body["peak_joint_rate_deg_s"], [math.degrees(v) for v in p.peak_joint_rate])
    m = p.samples
    t = body["trajectory"]
    expected = {
        "t_s": m.t,
        "theta0_deg": deg(m.theta0),
        "theta1_deg": deg(m.theta1),
        "theta2_deg": deg(m.theta2),
        "q1_deg": deg(m.q1),
        "q2_deg": deg(m.q2),
        "q1_rate_deg_s": deg(m.d_q1),
        "q2_rate_deg_s": deg(m.d_q2),
        "tau1_nm": m.tau1,
        "tau2_nm": m.tau2,
        "x_e_m": m.x_e,
        "y_e_m": m.y_e,
    }
    assert set(t) == set(expected)
    for key, values in expected.items():
        assert len(t[key]) == len(m), key
        assert close(t[key], values.tolist()), key
    segments = body["segments"]
    assert len(segments) == len(p.trajectory.segments)
    for out, seg, start in zip(segments, p.trajectory.segments, p.trajectory.starts, strict=True):
        assert out["kind"] == seg.kind.value
        assert close(out["start_s"], start)
        assert close(out["duration_s"], seg.duration)
        assert close(out["q2_start_deg"], math.degrees(seg.q2_start))
        assert close(out["q2_end_deg"], math.degrees(seg.q2_end))
        assert close(out["theta0_end_deg"], math.degrees(seg.theta0_end))
    assert body["cycles"] == p.cycles
    assert close(body["cycle_rotation_deg"], [math.degrees(r) for r in p.cycle_rotations])
    assert body["solver"]["name"] == result.solver.name
    assert body["solver"]["status"] == result.solver.status
