"""The one NLP driver (solver/nlp.py): IPOPT's statuses mapped honestly, named parameters, the scaled
duration, and the deadline stopping a solve in progress."""

from __future__ import annotations

import math
import time

import casadi as ca
import pytest

from solver import PlanStatus
from solver.nlp import Nlp, Params, balanced_duration, ipopt_options, plan_status


@pytest.mark.parametrize(
    ("ipopt", "limited", "expected"),
    [
        ("Solve_Succeeded", False, PlanStatus.OK),
        ("Solved_To_Acceptable_Level", True, PlanStatus.OK),
        ("Maximum_CpuTime_Exceeded", False, PlanStatus.SOLVER_TIMEOUT),
        ("Maximum_WallTime_Exceeded", False, PlanStatus.SOLVER_TIMEOUT),
        ("User_Requested_Stop", False, PlanStatus.SOLVER_TIMEOUT),
        ("Maximum_Iterations_Exceeded", False, PlanStatus.SOLVER_FAILED),
        ("Restoration_Failed", True, PlanStatus.SOLVER_FAILED),
        ("Infeasible_Problem_Detected", True, PlanStatus.LIMITS_INFEASIBLE),
        ("Infeasible_Problem_Detected", False, PlanStatus.NO_SINGLE_STEP_SOLUTION),
    ],
)
def test_status_mapping(ipopt: str, limited: bool, expected: PlanStatus) -> None:
    status, detail = plan_status(ipopt, limited=limited)
    assert status is expected
    if status is PlanStatus.SOLVER_FAILED:
        assert ipopt in detail  # IPOPT's own status is in the message


def test_named_parameters_pack_by_name_and_refuse_mistakes() -> None:
    params = Params("p", {"a": 1, "b": 2, "taus": 3})
    assert params.pack(a=1.0, b=(2.0, 3.0), taus=[4.0, 5.0, 6.0]) == [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    f = ca.Function("f", [params.sym], [params["b"][1] + params["taus"][2] * params["a"]])
    assert float(f(params.pack(a=2.0, b=(0.0, 1.0), taus=[0.0, 0.0, 3.0]))) == 7.0
    with pytest.raises(ValueError):
        params.pack(a=1.0, b=(2.0, 3.0))
    with pytest.raises(ValueError):
        params.pack(a=1.0, b=(2.0,), taus=[1.0, 2.0, 3.0])


def test_balanced_duration_leaves_well_scaled_problems_alone() -> None:
    assert balanced_duration(10.0, 3.0) == 10.0
    assert balanced_duration(10.0, math.inf) == 10.0
    fast = balanced_duration(0.01, 1e24)  # P ∝ T⁻⁴: a power of two brings it near 1
    assert 1e-3 <= 1e24 * (0.01 / fast) ** 4 <= 1e3
    assert math.log2(fast / 0.01).is_integer()


def test_a_deadline_stops_a_solve_in_progress() -> None:
    """A slow NLP (Rosenbrock in 400 variables, 5000 iterations allowed) stopped by a deadline 20 ms away
    ends with the deadline's status long before its own limits."""
    n = 400
    x = ca.SX.sym("x", n)
    f = sum(100 * (x[i + 1] - x[i] ** 2) ** 2 + (1 - x[i]) ** 2 for i in range(n - 1))
    options = {**ipopt_options(5000, 60.0, 1e-14, 1e-14), "ipopt.hessian_approximation": "limited-memory"}
    nlp = Nlp("slow", {"x": x, "p": ca.SX.sym("p", 0), "f": f, "g": ca.SX.zeros(0)}, options)
    began = time.monotonic()
    with nlp.lock:
        solve = nlp.solve(began + 0.02, x0=[-1.2] * n)
    elapsed = time.monotonic() - began
    assert solve.status == "User_Requested_Stop"
    assert plan_status(solve.status, limited=False)[0] is PlanStatus.SOLVER_TIMEOUT
    assert elapsed < 2.0  # loose: the callback looks at the clock every iteration
