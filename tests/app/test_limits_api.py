"""Joint ranges and the keep-out disc over HTTP (issue 12): the request fields, the 422s naming them with
their value, the margins in the answer and the bounds with the ranges applied.

Every plan is checked by this file's own code from its samples (q2 = θ2 − θ1, and the end effector's
distance from the base's centre of mass |L1 e(θ1) + L2 e(θ2)|, the arm mounted at the base CM), never by
the solver's certificate. Reference bounds: docs/method.md facts 3, 4 and 8 (Δθ0 ∈ Δθ02 + f1(c)·Δθ1 for
c = cos q2 over the allowed band), evaluated here from the system's α's.
"""

from __future__ import annotations

import math
from typing import Any

import httpx
import numpy as np
import pytest

from schemas import PlanResponse, ProblemDetail

A_START = {"theta0_deg": -50.0, "theta1_deg": 30.0, "theta2_deg": 60.0}
A_GOAL = {"theta0_deg": 0.0, "theta1_deg": -60.0, "theta2_deg": 30.0}
B_START = {"theta0_deg": 0.0, "theta1_deg": 50.0, "theta2_deg": 40.0}
B_GOAL = {"theta0_deg": 0.0, "theta1_deg": 80.0, "theta2_deg": -90.0}
A: dict[str, Any] = {"start": A_START, "goal": A_GOAL, "objective": "min_peak_torque"}
B: dict[str, Any] = {"start": B_START, "goal": B_GOAL, "objective": "min_peak_torque"}
#: An elbow at 90° at both ends and Δθ1 = −90°: the unlimited single step for Δθ0 = 42.45° folds the
#: elbow to about 154° (cos q2 = −0.90), deep inside a 0.8 m disc (cos q2 >= −0.68), while the ends
#: (1.414 m) and the elbow (1 m) are outside it.
FOLD_START = {"theta0_deg": 0.0, "theta1_deg": 0.0, "theta2_deg": 90.0}
FOLD_GOAL = {"theta0_deg": 42.45, "theta1_deg": -90.0, "theta2_deg": 0.0}
FOLD: dict[str, Any] = {"start": FOLD_START, "goal": FOLD_GOAL, "objective": "min_peak_torque"}
#: Table 1's link lengths L1 = l1 + r1, L2 = l2 + r2 [m].
L1 = L2 = 1.0
#: Samples of every plan checked here: the dense check is this file's own.
DENSE = 20001
#: How far a margin measured at DENSE samples may lie above the exact one [deg or m].
SAMPLED = 1e-3


def _plan(client: httpx.Client, body: dict[str, Any]) -> PlanResponse:
    response = client.post("/v1/plan", json={**body, "samples": DENSE})
    assert response.status_code == 200, response.text
    return PlanResponse.model_validate_json(response.content)


def _problem(response: httpx.Response, code: str) -> ProblemDetail:
    assert response.status_code == 422, response.text
    problem = ProblemDetail.model_validate_json(response.content)
    assert problem.code == code, response.text
    return problem


def _fields(problem: ProblemDetail) -> list[str]:
    return [e.field for e in problem.errors or []]


def _q2(plan: PlanResponse) -> np.ndarray:
    t = plan.trajectory
    q2: np.ndarray = np.array(t.theta2_deg) - np.array(t.theta1_deg)
    return q2


def _range_margin(values: np.ndarray, lo: float, hi: float) -> float:
    return float(min(values.min() - lo, hi - values.max()))


def _reach(plan: PlanResponse) -> np.ndarray:
    """The end effector's distance from the base CM [m] at every sample."""
    th1 = np.radians(plan.trajectory.theta1_deg)
    th2 = np.radians(plan.trajectory.theta2_deg)
    return np.hypot(L1 * np.cos(th1) + L2 * np.cos(th2), L1 * np.sin(th1) + L2 * np.sin(th2))


def _alphas(client: httpx.Client) -> tuple[float, float, float, float]:
    d = client.get("/v1/systems/default").json()["derived"]
    return d["alpha0_kgm2"], d["alpha1_kgm2"], d["alpha2_kgm2"], d["alpha3_kgm2"]


def _tight_bounds(
    client: httpx.Client, start: dict[str, float], goal: dict[str, float], band: tuple[float, float]
) -> tuple[float, float]:
    """Facts 3, 4 and 8: Δθ02 + f1(c)·Δθ1 over c in ``band`` (cos q2), f1 affine in c [deg]."""
    a0, a1, a2, a3 = _alphas(client)
    q2_in = math.radians(start["theta2_deg"] - start["theta1_deg"])
    q2_fin = math.radians(goal["theta2_deg"] - goal["theta1_deg"])
    d_theta1 = math.radians(goal["theta1_deg"] - start["theta1_deg"])
    d02 = -(a2 * (q2_fin - q2_in) + a3 * (math.sin(q2_fin) - math.sin(q2_in))) / a0
    ends = [math.degrees(d02 - (a1 + a2 + 2 * a3 * c) / a0 * d_theta1) for c in band]
    return min(ends), max(ends)


def test_example_a_keeps_the_elbow_in_20_to_100(client: httpx.Client) -> None:
    """Issue 12's check: example A (today's plan folds q2 to 110°) with q2_deg [20, 100]."""
    plan = _plan(client, {**A, "limits": {"q2_deg": [20.0, 100.0]}})
    q2 = _q2(plan)
    assert q2.min() >= 20.0 - 1e-7 and q2.max() <= 100.0 + 1e-7
    assert plan.margins.q2_deg is not None and plan.margins.q2_deg >= -1e-7
    assert -1e-9 <= _range_margin(q2, 20.0, 100.0) - plan.margins.q2_deg <= SAMPLED
    assert plan.margins.q1_deg is None and plan.margins.keep_out_m is None
    assert plan.theta0_final_deg == pytest.approx(0.0, abs=1e-9)


def test_example_a_bounds_with_the_q2_range(test_client: httpx.Client) -> None:
    """The tight bounds of the answer (plan and feasibility) are fact 4's with c over [cos 100°, cos 20°]."""
    limits = {"q2_deg": [20.0, 100.0]}
    expected = _tight_bounds(
        test_client, A_START, A_GOAL, (math.cos(math.radians(100)), math.cos(math.radians(20)))
    )
    unlimited = _tight_bounds(test_client, A_START, A_GOAL, (-1.0, 1.0))
    assert expected[0] > unlimited[0] + 1.0  # the range is binding on the bounds
    plan = _plan(test_client, {**A, "limits": limits})
    assert plan.bounds_deg.tight == pytest.approx(list(expected), abs=1e-6)
    report = test_client.post("/v1/feasibility", json={"start": A_START, "goal": A_GOAL, "limits": limits})
    assert report.status_code == 200, report.text
    assert report.json()["bounds_deg"]["tight"] == pytest.approx(list(expected), abs=1e-6)


def test_feasibility_single_step_range_with_the_q2_range(test_client: httpx.Client) -> None:
    """The single-step θ0_fin range shrinks with the range, and its middle plans as one step inside it."""
    free_goal = {**A_GOAL, "theta0_deg": None}
    limits = {"q2_deg": [20.0, 100.0]}
    wide = test_client.post("/v1/feasibility", json={"start": A_START, "goal": free_goal}).json()
    narrow = test_client.post(
        "/v1/feasibility", json={"start": A_START, "goal": free_goal, "limits": limits}
    ).json()
    (w_lo, w_hi), (n_lo, n_hi) = (
        wide["single_step"]["theta0_final_range_deg"],
        narrow["single_step"]["theta0_final_range_deg"],
    )
    assert w_lo <= n_lo < n_hi <= w_hi and (n_hi - n_lo) < (w_hi - w_lo) - 1e-3
    middle = 0.5 * (n_lo + n_hi)
    goal = {**A_GOAL, "theta0_deg": middle}
    plan = _plan(test_client, {**A, "goal": goal, "method": "single_step", "limits": limits})
    assert _range_margin(_q2(plan), 20.0, 100.0) >= -1e-7


def test_example_b_keeps_a_negative_elbow_range(client: httpx.Client) -> None:
    """Example B (elbow negative, q2 from −10° to −170°) with q2_deg [−175, −5]."""
    plan = _plan(client, {**B, "limits": {"q2_deg": [-175.0, -5.0]}})
    q2 = _q2(plan)
    assert q2.min() >= -175.0 - 1e-7 and q2.max() <= -5.0 + 1e-7
    assert plan.margins.q2_deg is not None
    assert -1e-9 <= _range_margin(q2, -175.0, -5.0) - plan.margins.q2_deg <= SAMPLED


def test_keep_out_disc_that_binds(test_client: httpx.Client) -> None:
    """A 0.8 m disc the unlimited plan enters: the plan keeps out, its margin agrees with the samples."""
    unlimited = _plan(test_client, FOLD)
    assert _reach(unlimited).min() < 0.8 - 0.1  # the disc binds
    plan = _plan(test_client, {**FOLD, "limits": {"keep_out_radius_m": 0.8}})
    clearance = float(min(L1, _reach(plan).min())) - 0.8
    assert clearance >= -1e-9
    assert plan.margins.keep_out_m is not None
    assert -1e-9 <= clearance - plan.margins.keep_out_m <= SAMPLED


def test_keep_out_beyond_what_any_plan_keeps_is_limits_infeasible(test_client: httpx.Client) -> None:
    """Δθ0 = 35.2° needs cos q2 near −0.8 on the way; a 0.8 m disc allows no less than −0.68."""
    goal = {**FOLD_GOAL, "theta0_deg": 35.2}
    body = {**FOLD, "goal": goal, "allow_cycles": False, "limits": {"keep_out_radius_m": 0.8}}
    problem = _problem(test_client.post("/v1/plan", json=body), "limits_infeasible")
    assert _fields(problem) == ["limits.keep_out_radius_m"]


def test_margins_agree_with_the_samples(client: httpx.Client) -> None:
    """Example A with every range: each margin within SAMPLED of (and not above) the samples' own."""
    limits = {"q1_deg": [-120.0, 120.0], "q2_deg": [10.0, 170.0], "keep_out_radius_m": 0.95}
    plan = _plan(client, {**A, "limits": limits})
    t = plan.trajectory
    q1 = np.array(t.theta1_deg) - np.array(t.theta0_deg)
    assert np.allclose(q1, t.q1_deg, atol=1e-9)
    m = plan.margins
    assert m.q1_deg is not None and m.q2_deg is not None and m.keep_out_m is not None
    assert -1e-9 <= _range_margin(q1, -120.0, 120.0) - m.q1_deg <= SAMPLED
    assert -1e-9 <= _range_margin(_q2(plan), 10.0, 170.0) - m.q2_deg <= SAMPLED
    clearance = float(min(L1, _reach(plan).min())) - 0.95
    assert -1e-9 <= clearance - m.keep_out_m <= SAMPLED
    assert m.keep_out_m == pytest.approx(0.05, abs=1e-9)  # the elbow, 1 m from the base CM, is nearest


def test_no_ranges_no_margins(test_client: httpx.Client) -> None:
    plan = _plan(test_client, A)
    assert (plan.margins.q1_deg, plan.margins.q2_deg, plan.margins.keep_out_m) == (None, None, None)


@pytest.mark.parametrize(
    ("limits", "field", "value"),
    [
        ({"q2_deg": [40.0, 100.0]}, "limits.q2_deg", "[40, 100]"),  # the start's q2 = 30° is outside
        ({"q2_deg": [100.0, 20.0]}, "limits.q2_deg", "[100, 20]"),  # lo >= hi
        ({"q1_deg": [10.0, 10.0]}, "limits.q1_deg", "[10, 10]"),  # lo >= hi
        ({"q2_deg": [-10.0, 100.0]}, "limits.q2_deg", "[-10, 100]"),  # across 0: both elbow branches
        ({"q2_deg": [-100.0, -20.0]}, "limits.q2_deg", "[-100, -20]"),  # not the request's branch
        ({"q1_deg": [-50.0, 50.0]}, "limits.q1_deg", "[-50, 50]"),  # the start's q1 = 80° is outside
        ({"keep_out_radius_m": 1.2}, "limits.keep_out_radius_m", "1.2"),  # above L1 = 1 m: the elbow
    ],
)
@pytest.mark.parametrize("path", ["/v1/plan", "/v1/plan/figure", "/v1/feasibility"])
def test_rules_beyond_the_schema_are_422_naming_field_and_value(
    client: httpx.Client, path: str, limits: dict[str, Any], field: str, value: str
) -> None:
    body = {"start": A_START, "goal": A_GOAL, "limits": limits}
    problem = _problem(client.post(path, json=body), "validation_error")
    assert _fields(problem) == [field]
    assert problem.errors is not None
    assert problem.errors[0].message.startswith(f"value {value}: ")
    assert problem.errors[0].type == "limits_rule"  # a rule the document states in words
    assert problem.detail.startswith(f"{field} = {value}: ")


@pytest.mark.parametrize(
    ("limits", "field"),
    [
        ({"keep_out_radius_m": -0.1}, "limits.keep_out_radius_m"),
        ({"q2_deg": [20.0, 190.0]}, "limits.q2_deg[1]"),
        ({"q2_deg": [20.0]}, "limits.q2_deg"),
        ({"q1_deg": [0.0, "90"]}, "limits.q1_deg[1]"),
        ({"q1_deg": [-4000.0, 0.0]}, "limits.q1_deg[0]"),
    ],
)
def test_schema_rules_are_422_validation_errors(
    test_client: httpx.Client, limits: dict[str, Any], field: str
) -> None:
    body = {"start": A_START, "goal": A_GOAL, "limits": limits}
    for path in ("/v1/plan", "/v1/plan/figure", "/v1/feasibility"):
        assert _fields(_problem(test_client.post(path, json=body), "validation_error")) == [field]


def test_feasibility_refuses_actuator_limits(test_client: httpx.Client) -> None:
    """/v1/feasibility takes the ranges only: torque limits there are an unknown field."""
    body = {"start": A_START, "goal": A_GOAL, "limits": {"torque_nm": [1.0, 1.0]}}
    assert _fields(_problem(test_client.post("/v1/feasibility", json=body), "validation_error")) == [
        "limits.torque_nm"
    ]


def test_limits_infeasible_names_the_broken_limit_only(test_client: httpx.Client) -> None:
    """A torque limit no plan meets, with a q2 range the plan keeps: the refusal names the torque."""
    limits = {"torque_nm": [1e-3, 1e-3], "q2_deg": [10.0, 170.0]}
    problem = _problem(test_client.post("/v1/plan", json={**A, "limits": limits}), "limits_infeasible")
    assert _fields(problem) == ["limits.torque_nm"]


def test_limits_infeasible_names_the_range_that_narrows_the_bounds(test_client: httpx.Client) -> None:
    """Δθ0 = 30° lies inside example A's tight bounds [13.65°, 86.03°] but below those of q2 in
    [20°, 100°] (43.55°, test_example_a_bounds_with_the_q2_range): the refusal names the q2 range, not the
    keep-out disc given with it (0.5 m allows cos q2 down to −0.875, below cos 100°: not binding)."""
    goal = {**A_GOAL, "theta0_deg": -20.0}
    limits = {"q2_deg": [20.0, 100.0], "keep_out_radius_m": 0.5}
    body = {**A, "goal": goal, "allow_cycles": False, "limits": limits}
    problem = _problem(test_client.post("/v1/plan", json=body), "limits_infeasible")
    assert _fields(problem) == ["limits.q2_deg"]
