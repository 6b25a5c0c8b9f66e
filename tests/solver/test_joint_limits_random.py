"""Seeded random requests with random q2 ranges and keep-out radii (hypothesis, derandomised), one smooth
step of the paper's family (``method=single_step``) through ``solver.plan``: every success keeps every
limit when checked densely by the test's own code and reaches the goal (momentum integrated); every
refusal is confirmed by a brute-force b4 search (dense b4 and w grids, x(w) of the quartic solved here)
finding no single step within the band (docs/method.md fact 8)."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, event, example, given, note, settings
from hypothesis import strategies as st

import solver
from solver import JointConfig, Limits, Method, PlanStatus
from tests.solver.checks import assert_momentum_quadrature, ok_plan
from tests.solver.independent import (
    TABLE1,
    Ref,
    SystemParams,
    make_system,
    quartic_coefficients,
    reference_coefficients,
    x_of_w,
)
from tests.solver.limit_checks import assert_keeps, band_of, feasible_b4s, link_lengths_of
from tests.solver.test_properties import SETTINGS


@st.composite
def systems(draw: st.DrawFn) -> SystemParams:
    """Positive masses and inertias; link lengths with l1 + r1 and l2 >= 0.1 m (α3 > 0), r0 = 0."""
    mass, inertia, length = st.floats(1.0, 1000.0), st.floats(0.05, 200.0), st.floats(0.1, 1.2)
    return (
        (draw(mass), draw(inertia), draw(length), 0.0),
        (draw(mass), draw(inertia), draw(length), draw(length)),
        (draw(mass), draw(inertia), draw(length), draw(length)),
    )


@st.composite
def requests(draw: st.DrawFn) -> tuple[SystemParams, JointConfig, JointConfig, Limits]:
    """A system, endpoints with q2 on one branch away from 0 and π, a goal θ0 inside the unlimited tight
    bounds, and a q2 range around the endpoints' q2 and/or a keep-out radius that they keep."""
    params = draw(systems())
    sigma = draw(st.sampled_from([1.0, -1.0]))
    q2_in, q2_fin = (sigma * draw(st.floats(0.2, math.pi - 0.2)) for _ in range(2))
    theta1 = draw(st.floats(-math.pi, math.pi))
    d_theta1 = draw(st.sampled_from([1.0, -1.0])) * draw(st.floats(0.2, 2.0))
    start = JointConfig(draw(st.floats(-1.0, 1.0)), theta1, theta1 + q2_in)
    ref = reference_coefficients(params)
    lo, hi = ref.tight(d_theta1, q2_in, q2_fin)
    theta0_fin = start.theta0 + lo + draw(st.floats(0.1, 0.9)) * (hi - lo)
    goal = JointConfig(theta0_fin, theta1 + d_theta1, theta1 + d_theta1 + q2_fin)
    q2 = None
    if draw(st.booleans()):
        a, b = sorted((abs(q2_in), abs(q2_fin)))
        widen = st.floats(0.05, 0.6)
        a, b = a - draw(widen) * a, b + draw(widen) * (math.pi - b)
        assume(b - a > 1e-3)
        q2 = (a, b) if sigma > 0 else (-b, -a)
    radius = None
    if q2 is None or draw(st.booleans()):
        big_l1, big_l2 = link_lengths_of(params)
        reach = min(
            math.sqrt(big_l1**2 + big_l2**2 + 2 * big_l1 * big_l2 * math.cos(q)) for q in (q2_in, q2_fin)
        )
        radius = draw(st.floats(0.3, 1.0)) * min(big_l1, reach)
    return params, start, goal, Limits(q2=q2, keep_out_radius=radius)


#: Both endpoints on the ends of the range, and the unlimited optimum below it: the paper NLP must keep
#: the band (b4 in [0.0127, 6.57] does; found by this test when the NLP knew only |x| <= 1).
ENDS_ON_RANGE = (
    ((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0)),
    JointConfig(0.0, 0.0, 1.0),
    JointConfig(-5.923667825962726, 1.0, 3.5),
    Limits(q2=(0.5, 2.6603981633974483)),
)

#: Keep-out only: the NLP's grid misses x = 1.00006 between its nodes, so its optimum fails the exact
#: certificate, while b4 in [−4.51, −3.20] keeps the band (found by this test): the planner must answer
#: with a step of the exact b4 interval, not solver_failed.
GRID_MISSES = (
    ((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.09375, 1.1875), (2.0, 1.0, 0.75, 1.0)),
    JointConfig(0.0, 0.0, 0.5625),
    JointConfig(5.03468326454616, -1.0, 1.25),
    Limits(keep_out_radius=1.8030606738468702),
)

#: Keep-out only on a unit system: IPOPT reported Infeasible_Problem_Detected (an always-active zero
#: row), while b4 in [2.40, 3.53] keeps the band (found by this test).
ZERO_ROW = (
    ((1.0, 1.0, 1.0, 0.0), (1.0, 1.0, 1.0, 1.0), (1.0, 1.0, 1.0, 1.0)),
    JointConfig(0.0, 0.0, -2.25),
    JointConfig(3.0078336433147657, -1.0, -1.5625),
    Limits(keep_out_radius=0.8623530335973323),
)


@settings(SETTINGS, max_examples=80)
@given(requests())
@example(ENDS_ON_RANGE)
@example(GRID_MISSES)
@example(ZERO_ROW)
def test_single_steps_keep_the_limits_and_refusals_have_no_step(
    request_: tuple[SystemParams, JointConfig, JointConfig, Limits],
) -> None:
    """A success keeps the q2 range and the disc at 20001 instants and reaches the goal; a refusal has
    no b4 keeping x in the band on a 4001-point w grid (a subset of the segment, so none at all)."""
    params, start, goal, limits = request_
    note(f"system {params}; start {start}; goal {goal}; limits {limits}")
    result = solver.plan(
        start, goal, system=make_system(params), limits=limits, method=Method.SINGLE_STEP, allow_cycles=False
    )
    band = band_of(params, limits.q2, limits.keep_out_radius)
    if result.status is PlanStatus.OK:
        event("planned")
        plan = ok_plan(result)
        assert_keeps(plan, params, limits.q2, limits.keep_out_radius)
        final = plan.trajectory.evaluate(np.array([plan.duration]))
        assert abs(float(final.theta0[0]) - goal.theta0) <= 1e-9 * max(1.0, abs(goal.theta0))
        assert_momentum_quadrature(plan, reference_coefficients(params), tol=1e-6)
        return
    event(f"refused: {result.status.value}")
    assert result.plan is None
    found = feasible_b4s(reference_coefficients(params), start, goal, band)
    assert found.size == 0, (
        f"{result.status}: {result.message}; yet b4 in [{found[0]}, {found[-1]}] keeps the band"
    )


def _dense_keeps(
    ref: Ref, start: JointConfig, goal: JointConfig, b4: float, band: tuple[float, float]
) -> bool:
    """x(w) of the quartic (solved here) within ``band`` at 100001 points of the segment."""
    w = np.linspace(start.theta1, goal.theta1, 100001)[1:-1]
    x = x_of_w(ref, quartic_coefficients(ref, start, goal.theta1, goal.theta2, goal.theta0, b4), w)
    return bool(np.all((x >= band[0] - 1e-12) & (x <= band[1] + 1e-12)))


def test_exact_b4_interval_with_an_endpoint_on_the_range() -> None:
    """The start's q2 on the range's lower end (x_in = x_hi: the interval may end where x's slope at the
    start vanishes, fact 8): feasibility's exact b4 interval keeps the band just inside its ends and
    breaks it just outside (x solved here, on a dense grid), for seeded random Table 1 requests."""
    rng = np.random.default_rng(3)
    system, ref = make_system(TABLE1), reference_coefficients(TABLE1)
    checked = 0
    while checked < 25:
        q2_in, q2_fin = sorted(np.radians(rng.uniform(20.0, 160.0, 2)))
        theta1 = math.radians(rng.uniform(-60.0, 60.0))
        d_theta1 = math.radians(rng.choice([-1.0, 1.0]) * rng.uniform(20.0, 100.0))
        start = JointConfig(0.0, theta1, theta1 + q2_in)
        limits = Limits(q2=(float(q2_in), min(float(q2_fin) + 0.3, math.pi)))
        lo, hi = ref.tight(d_theta1, q2_in, q2_fin)  # unlimited, so some goals have no single step
        goal = JointConfig(
            lo + rng.uniform(0.2, 0.8) * (hi - lo), theta1 + d_theta1, theta1 + d_theta1 + q2_fin
        )
        interval = solver.feasibility(system, start, goal, limits=limits).single_step.b4_range
        band = band_of(TABLE1, limits.q2, None)
        if interval is None:
            assert feasible_b4s(ref, start, goal, band).size == 0
            continue
        checked += 1
        scale = interval.hi - interval.lo
        assert _dense_keeps(ref, start, goal, interval.lo + 1e-6 * scale, band)
        assert _dense_keeps(ref, start, goal, interval.hi - 1e-6 * scale, band)
        assert not _dense_keeps(ref, start, goal, interval.lo - 1e-4 * scale, band)
        assert not _dense_keeps(ref, start, goal, interval.hi + 1e-4 * scale, band)
