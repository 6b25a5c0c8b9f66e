"""Atlas specs: the case sets they describe, and bad specs refused with a clear error before any work."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import solver
from atlas import AtlasSpecError, build_cases, parse_spec, run_atlas
from tests.atlas.conftest import FEASIBILITY_SPEC, PLAN_SPEC, spec_of


def _error(body: dict[str, Any]) -> str:
    with pytest.raises(AtlasSpecError) as caught:
        build_cases(parse_spec(json.dumps(body)))
    return str(caught.value)


def test_the_cases_are_the_product_of_the_sets_in_order() -> None:
    cases = build_cases(spec_of(FEASIBILITY_SPEC))
    # Independent count: the 6 × 6 grid points with R_min <= r <= R_max (Table 1: 0.0745 m, 1.8600 m).
    k = solver.System.table1().coefficients
    axis = np.linspace(-1.8, 1.8, 6)
    inside = [(x, y) for x in axis for y in axis if k.r_min <= math.hypot(x, y) <= k.r_max]
    assert cases.shape == (len(inside), 2, 3)
    assert cases.count == len(inside) * 6
    assert cases.chunks == math.ceil(cases.count / 16)
    # Case i is (start i // 6, goal (i // 3) % 2, target i % 3).
    case = cases.case(6 * 5 + 3 + 2)
    x, y = inside[5]
    assert isinstance(case.start, solver.EndEffectorConfig)
    assert (case.start.x, case.start.y, case.start.elbow) == (x, y, 1)
    assert case.goal == solver.JointConfig(math.radians(30.0), math.radians(40.0), math.radians(30.0))
    assert case.window is None and case.delta_theta0_deg == 30.0
    assert sum(len(cases.chunk_range(i)) for i in range(cases.chunks)) == cases.count


def test_lists_windows_and_free_attitudes() -> None:
    body = PLAN_SPEC | {"attitude": {"kind": "window", "delta_theta0_window_deg": [-2.0, 2.0]}}
    case = build_cases(spec_of(body)).case(0)
    assert case.start == solver.JointConfig(math.radians(-50.0), math.radians(30.0), math.radians(60.0))
    assert case.window == solver.AttitudeWindow(math.radians(-52.0), math.radians(-48.0))
    free = build_cases(spec_of(PLAN_SPEC | {"attitude": {"kind": "free"}}))
    assert free.shape == (2, 2, 1) and free.case(3).window == solver.AttitudeWindow.free()


@pytest.mark.parametrize(
    ("change", "names"),
    [
        ({"colour": "red"}, ["colour", "Extra inputs are not permitted"]),
        ({"start": FEASIBILITY_SPEC["start"] | {"x_m": []}}, ["start.x_m", "at least 1 item"]),
        (
            {"start": FEASIBILITY_SPEC["start"] | {"y_m": {"lo": 0, "hi": 1, "n": 0}}},
            ["start.y_m.n", "greater than or equal to 1"],
        ),
        ({"goal": {"kind": "joint_grid", "theta1_deg": 0, "theta2_deg": 0, "q": 1}}, ["goal.q", "Extra"]),
        ({"attitude": {"kind": "delta", "delta_theta0_deg": []}}, ["attitude.delta_theta0_deg", "at least"]),
        ({"compute": {"kind": "plan", "objective": "min_time"}}, ["compute", "limits.torque_nm"]),
        ({"chunk_size": 0}, ["chunk_size", "greater than or equal to 1"]),
        (  # qa fuzzing: hi − lo overflowed, and the cases' attitudes were NaN (solver errors per case)
            {"attitude": {"kind": "delta", "delta_theta0_deg": {"lo": -1e308, "hi": 1e308, "n": 2}}},
            ["attitude.delta_theta0_deg", "hi − lo must be a finite number"],
        ),
    ],
)
def test_invalid_fields_are_named(change: dict[str, Any], names: list[str]) -> None:
    message = _error(FEASIBILITY_SPEC | change)
    for name in names:
        assert name in message, message


def test_grids_and_points_outside_the_workspace_are_refused() -> None:
    outside = FEASIBILITY_SPEC["start"] | {"skip_outside": False}
    message = _error(FEASIBILITY_SPEC | {"start": outside})
    assert "start:" in message and "outside the reachable annulus" in message and "skip_outside" in message
    far = {"kind": "end_effector_grid", "x_m": {"lo": 3, "hi": 4, "n": 3}, "y_m": 0, "elbow": "negative"}
    assert "none of the 3 grid points" in _error(
        FEASIBILITY_SPEC | {"goal": far, "start": far | {"theta0_deg": 0}}
    )
    listed = {"kind": "list", "configurations": [{"end_effector_m": [0.0, 2.5], "elbow": "positive"}]}
    message = _error(FEASIBILITY_SPEC | {"goal": listed})
    assert "goal.configurations[0].end_effector_m" in message and "R_max = 1.86" in message


def test_a_system_the_solver_refuses_is_named() -> None:
    bodies = [dict(b) for b in spec_of(FEASIBILITY_SPEC).system.model_dump()["bodies"]]
    bodies[0]["r_m"] = 0.5
    assert "system.bodies[0].r_m" in _error(FEASIBILITY_SPEC | {"system": {"bodies": bodies}})


def test_too_many_cases_need_confirmation_and_nothing_starts(tmp_path: Path) -> None:
    spec = spec_of(FEASIBILITY_SPEC)
    with pytest.raises(AtlasSpecError, match=r"more than the maximum of 100 .* --yes"):
        run_atlas(spec, tmp_path / "big", max_cases=100)
    assert not (tmp_path / "big").exists()


def test_an_output_that_is_not_an_atlas_is_refused(tmp_path: Path) -> None:
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(AtlasSpecError, match="not empty and holds no atlas"):
        run_atlas(spec_of(FEASIBILITY_SPEC), tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_invalid_json_is_reported() -> None:
    with pytest.raises(AtlasSpecError, match=r"spec\.json: not valid JSON"):
        parse_spec("{", "spec.json")


def test_the_readme_example_spec_is_valid() -> None:
    text = (Path(__file__).resolve().parents[2] / "docs" / "atlas-example.json").read_text()
    cases = build_cases(parse_spec(text))
    k = solver.System.table1().coefficients
    axis = np.linspace(-1.9, 1.9, 20)
    inside = sum(1 for x in axis for y in axis if k.r_min <= math.hypot(x, y) <= k.r_max)
    assert cases.shape == (inside, 1, 1)
