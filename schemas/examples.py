"""Request examples shown in the OpenAPI document (and used by the tests): the paper's examples A, B, C."""

from __future__ import annotations

from typing import Any

__all__ = ["FEASIBILITY_EXAMPLES", "PLAN_EXAMPLES", "SYSTEM_EXAMPLES", "THETA0_EXAMPLE_C_DEG"]

#: Example C's final base attitude: f1(1)·45° for the Table 1 system [deg] (q2 held at 0).
THETA0_EXAMPLE_C_DEG = -50.17742197996

_TABLE1: dict[str, Any] = {
    "bodies": [
        {"mass_kg": 400.0, "inertia_kgm2": 66.67, "l_m": 1.0, "r_m": 0.0},
        {"mass_kg": 40.0, "inertia_kgm2": 3.33, "l_m": 0.5, "r_m": 0.5},
        {"mass_kg": 30.0, "inertia_kgm2": 2.50, "l_m": 0.5, "r_m": 0.5},
    ]
}

_A_START = {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0}
_A_GOAL = {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0}
_B_START = {"theta0_deg": 0.0, "theta1_deg": 50.0, "theta2_deg": 40.0}
_B_GOAL = {"theta0_deg": 0.0, "theta1_deg": 80.0, "theta2_deg": -90.0}
_C_START = {"theta0_deg": 0.0, "theta1_deg": 0.0, "theta2_deg": 0.0}
_C_GOAL = {"theta0_deg": THETA0_EXAMPLE_C_DEG, "theta1_deg": 45.0, "theta2_deg": 45.0}

PLAN_EXAMPLES: dict[str, dict[str, Any]] = {
    "A": {
        "summary": "Paper example A (b4 = −15)",
        "description": "(θ0, θ1, θ2) = (−50°, 30°, 60°) → (0°, −60°, 30°) in 10 s, Table 1 system, "
        "the paper's b4 = −15.",
        "value": {
            "start": _A_START,
            "goal": _A_GOAL,
            "duration_s": 10.0,
            "objective": "fixed_b4",
            "b4": -15.0,
            "samples": 101,
        },
    },
    "B": {
        "summary": "Paper example B (b4 = 10)",
        "description": "(0°, 50°, 40°) → (0°, 80°, −90°) in 10 s, elbow negative, the paper's b4 = 10.",
        "value": {
            "start": _B_START,
            "goal": _B_GOAL,
            "duration_s": 10.0,
            "objective": "fixed_b4",
            "b4": 10.0,
            "samples": 101,
        },
    },
    "C": {
        "summary": "Paper example C (q2 held at 0, b4 = 0)",
        "description": "(0°, 0°, 0°) → (f1(1)·45°, 45°, 45°) with the elbow locked straight: the "
        "largest base rotation for Δθ1 = 45°.",
        "value": {
            "start": _C_START,
            "goal": _C_GOAL,
            "duration_s": 10.0,
            "objective": "fixed_b4",
            "b4": 0.0,
            "samples": 101,
        },
    },
    "A_min_peak_torque": {
        "summary": "Example A, b4 chosen for the smallest peak torque",
        "value": {"start": _A_START, "goal": _A_GOAL, "duration_s": 10.0, "objective": "min_peak_torque"},
    },
    "end_effector": {
        "summary": "Every field, end-effector start",
        "description": "The system given explicitly, the start in end-effector form and a torque limit.",
        "value": {
            "system": _TABLE1,
            "start": {"theta0_deg": -50.0, "end_effector_m": [1.26, 1.28], "elbow": "positive"},
            "goal": _A_GOAL,
            "duration_s": 10.0,
            "objective": "min_peak_torque",
            "b4": None,
            "method": "auto",
            "limits": {"torque_nm": [15.0, 15.0], "joint_rate_deg_s": None},
            "samples": 201,
        },
    },
    "free_attitude": {
        "summary": "Free final attitude, minimum ∫τ² dt",
        "value": {
            "start": _A_START,
            "goal": {"theta0_deg": None, "theta1_deg": -60.0, "theta2_deg": 30.0},
            "objective": "min_torque_squared",
        },
    },
    "attitude_window": {
        "summary": "Final attitude within a window, shortest time under torque limits",
        "value": {
            "start": _A_START,
            "goal": {"theta0_window_deg": [-10.0, 10.0], "theta1_deg": -60.0, "theta2_deg": 30.0},
            "objective": "min_time",
            "limits": {"torque_nm": [0.5, 0.5]},
        },
    },
    "richer_family": {
        "summary": "Example A, minimum ∫τ² dt with a richer family (u of degree 6, w of degree 7)",
        "value": {
            "start": _A_START,
            "goal": _A_GOAL,
            "objective": "min_torque_squared",
            "u_degree": 6,
            "w_extra": 2,
        },
    },
    "refined": {
        "summary": "Example A, minimum ∫τ² dt refined by direct collocation",
        "value": {"start": _A_START, "goal": _A_GOAL, "objective": "min_torque_squared", "refine": True},
    },
    "joint_ranges": {
        "summary": "Example A within joint ranges and outside a keep-out disc",
        "description": "The elbow kept in [20°, 100°] (today's unlimited plan folds it to 110°), the "
        "shoulder in [−120°, 120°], the arm 0.9 m from the base's centre of mass.",
        "value": {
            "start": _A_START,
            "goal": _A_GOAL,
            "objective": "min_peak_torque",
            "limits": {"q1_deg": [-120.0, 120.0], "q2_deg": [20.0, 100.0], "keep_out_radius_m": 0.9},
        },
    },
    "three_step": {
        "summary": "Three-step manoeuvre (elbow changes sign)",
        "value": {
            "start": {"theta0_deg": 0.0, "theta1_deg": 30.0, "theta2_deg": 60.0},
            "goal": {"theta0_deg": 10.0, "theta1_deg": 60.0, "theta2_deg": 30.0},
            "method": "three_step",
        },
    },
}

FEASIBILITY_EXAMPLES: dict[str, dict[str, Any]] = {
    "A": {"summary": "Paper example A", "value": {"start": _A_START, "goal": _A_GOAL}},
    "B": {"summary": "Paper example B", "value": {"start": _B_START, "goal": _B_GOAL}},
    "C": {"summary": "Paper example C", "value": {"start": _C_START, "goal": _C_GOAL}},
    "joint_ranges": {
        "summary": "Example A with the elbow kept in [20°, 100°]",
        "value": {"start": _A_START, "goal": _A_GOAL, "limits": {"q2_deg": [20.0, 100.0]}},
    },
    "free_attitude": {
        "summary": "Free final attitude",
        "value": {"start": _A_START, "goal": {"theta0_deg": None, "theta1_deg": -60.0, "theta2_deg": 30.0}},
    },
    "unreachable": {
        "summary": "An end effector out of reach (an answer: verdict infeasible)",
        "value": {
            "start": _A_START,
            "goal": {"theta0_deg": 0.0, "end_effector_m": [3.0, 0.0], "elbow": "positive"},
        },
    },
}

SYSTEM_EXAMPLES: dict[str, dict[str, Any]] = {
    "table1": {"summary": "The paper's Table 1 system", "value": _TABLE1},
    "heavier_arm": {
        "summary": "A heavier arm",
        "value": {
            "bodies": [
                {"mass_kg": 400.0, "inertia_kgm2": 66.67, "l_m": 1.0, "r_m": 0.0},
                {"mass_kg": 80.0, "inertia_kgm2": 6.66, "l_m": 0.5, "r_m": 0.5},
                {"mass_kg": 60.0, "inertia_kgm2": 5.0, "l_m": 0.5, "r_m": 0.5},
            ]
        },
    },
}
