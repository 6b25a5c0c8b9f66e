"""The readable edge cases of tests/data/edge_cases.json, run through the single- and three-step planners."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import pytest

from solver import (
    Body,
    Configuration,
    EndEffectorConfig,
    InputError,
    JointConfig,
    PlanResult,
    PlanStatus,
    System,
    plan_single_step,
    plan_three_step,
)
from tests.solver.checks import (
    assert_boundary_conditions,
    assert_finite_samples,
    assert_momentum_quadrature,
    ok_plan,
)
from tests.solver.independent import TABLE1, SystemParams, end_effector, reference_coefficients

DATA = Path(__file__).resolve().parent.parent / "data" / "edge_cases.json"
CASES: list[dict[str, Any]] = json.loads(DATA.read_text(encoding="utf-8"))["cases"]
_SPECIAL = {"nan": math.nan, "inf": math.inf, "-inf": -math.inf}


def _value(v: Any) -> Any:
    """JSON value → Python: special-number strings, {"str": ...} literals, numbers as given."""
    if isinstance(v, dict) and set(v) == {"str"}:
        return v["str"]
    if isinstance(v, str):
        return _SPECIAL[v]
    return v


def _number(v: Any) -> float:
    out = _value(v)
    return float(out) if isinstance(out, int | float) else out


def _params(system: Any) -> SystemParams:
    if system == "table1":
        return TABLE1
    rows = [tuple(_number(x) for x in row) for row in system]
    return (rows[0], rows[1], rows[2])  # type: ignore[return-value]


def _config(spec: dict[str, Any], theta0: float | None = None) -> Configuration:
    if "joint_deg" in spec:
        a = [
            _number(x) if not (isinstance(x, str) and x.startswith("tight")) else 0.0
            for x in spec["joint_deg"]
        ]
        t0 = theta0 if theta0 is not None else math.radians(a[0])
        return JointConfig(t0, math.radians(a[1]), math.radians(a[2]))
    ee = spec["ee"]
    return EndEffectorConfig(
        math.radians(_number(ee["theta0_deg"])), _number(ee["x"]), _number(ee["y"]), ee["elbow"]
    )


def _goal(case: dict[str, Any], start: Configuration, params: SystemParams) -> Configuration:
    """The goal; a "tight.lo"/"tight.hi" attitude is computed from docs/method.md fact 4 (joint-form
    start)."""
    spec = case["goal"]
    token = spec.get("joint_deg", [None])[0]
    if not (isinstance(token, str) and token.startswith("tight")):
        return _config(spec)
    ref = reference_coefficients(params)
    if isinstance(start, EndEffectorConfig):
        r = math.hypot(start.x, start.y)
        cos_q2 = max(-1.0, min(1.0, (r * r - ref.b**2 - ref.c**2) / (2 * ref.b * ref.c)))
        q2 = start.elbow * math.acos(cos_q2)
        theta1 = math.atan2(start.y, start.x) - math.atan2(ref.c * math.sin(q2), ref.b + ref.c * math.cos(q2))
        s = JointConfig(start.theta0, theta1, theta1 + q2)
    else:
        assert isinstance(start, JointConfig)
        s = start
    g = _config(spec, 0.0)
    assert isinstance(g, JointConfig)
    lo, hi = ref.tight(g.theta1 - s.theta1, s.theta2 - s.theta1, g.theta2 - g.theta1)
    return JointConfig(s.theta0 + (lo if token == "tight.lo" else hi), g.theta1, g.theta2)


def _run(case: dict[str, Any]) -> PlanResult:
    params = _params(case["system"])
    system = System(tuple(Body(*p) for p in params))  # type: ignore[arg-type]
    start = _config(case["start"])
    goal = _goal(case, start, params)
    kwargs: dict[str, Any] = {}
    for key in ("duration", "samples"):
        if key in case:
            kwargs[key] = _value(case[key])
    if case["planner"] == "single_step":
        return plan_single_step(system, start, goal, b4=_value(case["b4"]), **kwargs)
    return plan_three_step(system, start, goal, **kwargs)


def test_the_file_is_well_formed() -> None:
    """Every case has a unique name, a source, a known planner and one kind of expectation."""
    names = [c["name"] for c in CASES]
    assert len(names) == len(set(names)) and len(CASES) >= 20
    for c in CASES:
        assert c["source"] and c["planner"] in ("single_step", "three_step")
        assert len({"status", "status_in", "error"} & set(c["expect"])) == 1, c["name"]


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_edge_case(case: dict[str, Any]) -> None:
    """Run the case; check the expected status or InputError (field and code); OK plans reach the goal, start
    and stop at rest and satisfy the momentum equation (independent quadrature)."""
    expect = case["expect"]
    try:
        result = _run(case)
    except InputError as err:
        if "error" in expect:
            assert err.field == expect["error"]["field"]
            assert err.code == expect["error"]["code"]
            return
        assert expect.get("or_error", False), f"unexpected InputError: {err}"
        return
    assert "error" not in expect, f"expected InputError, got {result.status}: {result.message}"
    statuses = [expect["status"]] if "status" in expect else expect["status_in"]
    assert result.status in {PlanStatus(s) for s in statuses}, result.message
    if "message_contains" in expect:
        assert expect["message_contains"] in result.message
    if result.status is PlanStatus.OK:
        plan = ok_plan(result)
        params = _params(case["system"])
        ref = reference_coefficients(params)
        assert_finite_samples(plan)
        goal = plan.goal
        start = (plan.start.theta0, plan.start.theta1, plan.start.theta2)
        target = _goal(case, _config(case["start"]), params)
        if isinstance(target, JointConfig):
            assert abs(goal.theta0 - target.theta0) <= 1e-9
            xy = end_effector(ref, target.theta0, target.theta1, target.theta2)
        else:
            xy = (target.x, target.y)
        assert_boundary_conditions(plan, ref, start, (goal.theta0, goal.theta1, goal.theta2), goal_xy=xy)
        assert_momentum_quadrature(plan, ref)
    else:
        assert result.plan is None
