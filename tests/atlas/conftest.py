"""Fixtures of the atlas tests: a two-worker local Dask cluster on 127.0.0.1, and small specs."""

from __future__ import annotations

import math
from collections.abc import Iterator
from typing import Any

import pytest
from distributed import Client

import solver
from atlas import AtlasSpec, local_client

#: A feasibility atlas of about 170 cases in 11 chunks: a disc of start points (end-effector grid over
#: the square, points outside the annulus dropped), two goals, three Δθ0 targets.
FEASIBILITY_SPEC: dict[str, Any] = {
    "start": {
        "kind": "end_effector_grid",
        "theta0_deg": 0.0,
        "x_m": {"lo": -1.8, "hi": 1.8, "n": 6},
        "y_m": {"lo": -1.8, "hi": 1.8, "n": 6},
        "elbow": "positive",
        "skip_outside": True,
    },
    "goal": {"kind": "joint_grid", "theta1_deg": [-60.0, 40.0], "theta2_deg": 30.0},
    "attitude": {"kind": "delta", "delta_theta0_deg": [-40.0, 0.0, 30.0]},
    "chunk_size": 16,
}

#: A plan atlas (min_peak_torque, 10 s) of 8 cases: the paper's starts A and B, two goals, a ±20° window.
PLAN_SPEC: dict[str, Any] = {
    "start": {
        "kind": "list",
        "configurations": [
            {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0},
            {"theta0_deg": 0.0, "end_effector_m": [1.32, 1.31], "elbow": "positive"},
        ],
    },
    "goal": {
        "kind": "list",
        "configurations": [
            {"theta1_deg": -60.0, "theta2_deg": 30.0},
            {"end_effector_m": [1.28, -0.29], "elbow": "positive"},
        ],
    },
    "attitude": {"kind": "delta", "delta_theta0_deg": [10.0, 50.0]},
    "compute": {"kind": "plan", "objective": "min_peak_torque", "duration_s": 10.0},
    "chunk_size": 3,
}


@pytest.fixture(scope="session")
def client() -> Iterator[Client]:
    """Two single-threaded worker processes (the path ``ffplan atlas --workers 2`` takes)."""
    with local_client(2) as c:
        yield c


def spec_of(body: dict[str, Any]) -> AtlasSpec:
    """The spec of a JSON body."""
    return AtlasSpec.model_validate(body)


def case_inputs(row: Any) -> tuple[solver.Configuration, solver.Configuration, solver.AttitudeWindow | None]:
    """The solver's inputs for one stored row, rebuilt from its input columns alone."""
    r = math.radians
    start: solver.Configuration
    if row.start_elbow != 0:
        start = solver.EndEffectorConfig(
            r(row.start_theta0_deg), row.start_x_m, row.start_y_m, 1 if row.start_elbow > 0 else -1
        )
    else:
        start = solver.JointConfig(r(row.start_theta0_deg), r(row.start_theta1_deg), r(row.start_theta2_deg))
    window: solver.AttitudeWindow | None = None
    if math.isinf(row.goal_window_lo_deg):
        window = solver.AttitudeWindow.free()
    elif math.isfinite(row.goal_window_lo_deg):
        window = solver.AttitudeWindow(r(row.goal_window_lo_deg), r(row.goal_window_hi_deg))
    theta0 = r(row.goal_theta0_deg) if window is None else 0.0
    goal: solver.Configuration
    if row.goal_elbow != 0:
        goal = solver.EndEffectorConfig(theta0, row.goal_x_m, row.goal_y_m, 1 if row.goal_elbow > 0 else -1)
    else:
        goal = solver.JointConfig(theta0, r(row.goal_theta1_deg), r(row.goal_theta2_deg))
    return start, goal, window
