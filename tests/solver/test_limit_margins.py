"""The x band of the joint ranges and the keep-out disc, the margins of a plan, and the range rules
checked before solving (solver/joint_limits.py, solver/validation.py; docs/method.md fact 8)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import solver
from solver import InputError, JointConfig, Limits, System
from solver.joint_limits import keep_out_x, limit_margins, link_lengths, x_band

r = math.radians
#: Table 1, example A in joint form (docs/method.md, the paper's cases).
START_A = JointConfig(r(-50.0), r(30.0), r(60.0))
GOAL_A = JointConfig(0.0, r(-60.0), r(30.0))


def test_keep_out_bound_matches_the_geometry_of_the_arm() -> None:
    """Build the arm's points from the system CM (origin) outwards, independently of the code's b, c:
    the end effector's distance from the base CM is √(L1² + L2² + 2 L1 L2 cos q2), and x >= keep_out_x
    exactly when it is at least the radius."""
    system = System.table1()
    (m0, m1, m2), (b1, b2) = (b.mass for b in system.bodies), system.bodies[1:]
    total = m0 + m1 + m2
    big_l1, big_l2 = b1.l + b1.r, b2.l + b2.r
    assert link_lengths(system) == (big_l1, big_l2)
    rng = np.random.default_rng(7)
    for _ in range(200):
        t0, t1, t2 = rng.uniform(-math.pi, math.pi, 3)
        e1, e2 = np.array([math.cos(t1), math.sin(t1)]), np.array([math.cos(t2), math.sin(t2)])
        # base CM p0 with the system CM at the origin: m0 p0 + m1 (p0 + l1 e1) + m2 (p0 + L1 e1 + l2 e2) = 0
        p0 = -(m1 * b1.l * e1 + m2 * (big_l1 * e1 + b2.l * e2)) / total
        effector = p0 + big_l1 * e1 + big_l2 * e2
        xe, ye = solver.forward_kinematics(system, t0, t1, t2)
        assert np.allclose(effector, [float(xe), float(ye)], atol=1e-12)
        dist = float(np.linalg.norm(effector - p0))
        x = math.cos(t2 - t1)
        assert dist == pytest.approx(math.sqrt(big_l1**2 + big_l2**2 + 2 * big_l1 * big_l2 * x), abs=1e-12)
        radius = float(rng.uniform(0.0, 2.0))
        assert (x >= keep_out_x(system, radius)) == (dist >= radius)


@pytest.mark.parametrize(
    ("q2_deg", "radius", "band"),
    [
        ((20.0, 100.0), None, (math.cos(r(100.0)), math.cos(r(20.0)))),
        ((-170.0, -10.0), None, (math.cos(r(-170.0)), math.cos(r(-10.0)))),
        (None, 1.0, (-0.5, 1.0)),  # Table 1: (1 − 1 − 1)/2
        ((20.0, 150.0), 1.0, (-0.5, math.cos(r(20.0)))),
        (None, 0.0, (-1.0, 1.0)),
    ],
)
def test_x_band_of_ranges_and_disc(
    q2_deg: tuple[float, float] | None, radius: float | None, band: tuple[float, float]
) -> None:
    q2 = None if q2_deg is None else (r(q2_deg[0]), r(q2_deg[1]))
    got = x_band(System.table1(), Limits(q2=q2, keep_out_radius=radius))
    assert (got.lo, got.hi) == pytest.approx(band, abs=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "field", "rule"),
    [
        ({"q2": (r(40.0), r(100.0))}, "limits.q2", "start's q2 = 30°"),
        ({"q2": (r(20.0), r(80.0))}, "limits.q2", "goal's q2 = 90°"),
        ({"q2": (r(-100.0), r(-20.0))}, "limits.q2", "elbow -1 branch"),
        ({"q1": (r(-100.0), r(70.0))}, "limits.q1", "start's q1 = θ1 − θ0 = 80°"),
        ({"q1": (r(-10.0), r(200.0))}, "limits.q1", "goal's q1 = θ1 − θ0 = -60°"),
        ({"keep_out_radius": 1.2}, "limits.keep_out_radius", "elbow is always"),
    ],
)
def test_ranges_the_endpoints_break_are_refused_before_solving(
    kwargs: dict[str, object], field: str, rule: str
) -> None:
    with pytest.raises(InputError) as err:
        solver.plan(START_A, GOAL_A, limits=Limits(**kwargs))  # type: ignore[arg-type]
    assert err.value.field == field
    assert rule in err.value.rule


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"q1": (1.0, 1.0)}, "limits.q1"),
        ({"q1": (1.0, float("nan"))}, "limits.q1[1]"),
        ({"q2": (r(-10.0), r(10.0))}, "limits.q2"),
        ({"q2": (0.0, 4.0)}, "limits.q2[1]"),
        ({"keep_out_radius": -0.1}, "limits.keep_out_radius"),
        ({"keep_out_radius": float("inf")}, "limits.keep_out_radius"),
    ],
)
def test_bad_ranges_name_their_field(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(InputError) as err:
        Limits(**kwargs)  # type: ignore[arg-type]
    assert err.value.field == field


def test_margins_agree_with_a_dense_check_of_the_plan() -> None:
    """The margins of a plan equal the distances the test measures on 200001 samples of its motion."""
    limits = Limits(q1=(r(-200.0), r(200.0)), q2=(r(10.0), r(130.0)), keep_out_radius=0.5)
    result = solver.plan(START_A, GOAL_A, limits=limits)
    assert result.success and result.plan is not None
    m = result.plan.trajectory.evaluate(np.linspace(0.0, result.plan.duration, 200001))
    q1, q2 = m.theta1 - m.theta0, m.theta2 - m.theta1
    big_l1, big_l2 = link_lengths(System.table1())
    reach = np.sqrt(big_l1**2 + big_l2**2 + 2 * big_l1 * big_l2 * np.cos(q2))
    margins = result.plan.margins
    assert margins.q1 == pytest.approx(min(q1.min() - r(-200.0), r(200.0) - q1.max()), abs=1e-9)
    assert margins.q2 == pytest.approx(min(q2.min() - r(10.0), r(130.0) - q2.max()), abs=1e-7)
    assert margins.keep_out == pytest.approx(min(big_l1, reach.min()) - 0.5, abs=1e-7)
    unlimited = solver.plan(START_A, GOAL_A)
    assert unlimited.plan is not None
    assert unlimited.plan.margins == solver.LimitMargins()


def test_margins_of_a_plan_outside_a_range_are_negative() -> None:
    plan = solver.plan(START_A, GOAL_A).plan
    assert plan is not None
    limits = Limits(q2=(r(20.0), r(100.0)))
    margins = limit_margins(System.table1(), limits, plan.trajectory, plan.certificate)
    assert margins.q2 is not None
    assert margins.q2 == pytest.approx(r(100.0) - math.acos(plan.certificate.x_min), abs=1e-12)
    assert margins.q2 < 0.0
    assert "q2 leaves its range [20°, 100°] by 9.98" in margins.broken(limits)
