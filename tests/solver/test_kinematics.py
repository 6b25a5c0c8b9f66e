"""solver.kinematics: eq. (4), the end-effector form of a configuration and the endpoint resolution."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from solver import (
    EndEffectorConfig,
    InputError,
    JointConfig,
    System,
    forward_kinematics,
    inverse_kinematics,
    resolve_endpoints,
)
from solver.kinematics import wrap_angle
from tests.solver.independent import TABLE1, deg, end_effector, reference_coefficients

REF = reference_coefficients(TABLE1)
SYS = System.table1()


def test_forward_kinematics_is_eq4() -> None:
    """xE = a cos θ0 + b cos θ1 + c cos θ2, yE likewise (eq. 4), scalars and arrays."""
    rng = np.random.default_rng(1)
    th = rng.uniform(-4, 4, (3, 50))
    x, y = forward_kinematics(SYS, th[0], th[1], th[2])
    for i in range(50):
        ex, ey = end_effector(REF, *th[:, i])
        assert x[i] == pytest.approx(ex, abs=1e-14)
        assert y[i] == pytest.approx(ey, abs=1e-14)
    xs, ys = forward_kinematics(SYS, 0.1, 0.2, 0.3)
    assert float(xs) == pytest.approx(end_effector(REF, 0.1, 0.2, 0.3)[0], abs=1e-14)
    assert float(ys) == pytest.approx(end_effector(REF, 0.1, 0.2, 0.3)[1], abs=1e-14)


@pytest.mark.parametrize("elbow", [1, -1])
def test_inverse_kinematics_round_trip(elbow: int) -> None:
    """IK of reachable points reproduces the point through eq. (4), on the requested elbow branch."""
    rng = np.random.default_rng(2 + elbow)
    for _ in range(200):
        r = rng.uniform(REF.b - REF.c if REF.b > REF.c else REF.c - REF.b, REF.b + REF.c)
        phi = rng.uniform(-math.pi, math.pi)
        theta0 = rng.uniform(-3, 3)
        cfg = EndEffectorConfig(theta0, r * math.cos(phi), r * math.sin(phi), elbow)  # type: ignore[arg-type]
        j = inverse_kinematics(SYS, cfg)
        assert j.theta0 == theta0
        assert -math.pi < j.theta1 <= math.pi
        q2 = j.theta2 - j.theta1
        assert elbow * q2 >= 0.0 and abs(q2) <= math.pi
        assert end_effector(REF, j.theta0, j.theta1, j.theta2) == pytest.approx((cfg.x, cfg.y), abs=1e-11)


#: The paper's cases in joint form (docs/method.md) and the paper's rounded coordinates (section 4).
JOINT_VS_PAPER = [
    ("A start", (-50.0, 30.0, 60.0), (1.26, 1.28)),
    ("A goal", (0.0, -60.0, 30.0), (1.28, -0.29)),
    ("B start", (0.0, 50.0, 40.0), (1.32, 1.31)),
    ("B goal", (0.0, 80.0, -90.0), (0.16, -0.09)),
    ("C start", (0.0, 0.0, 0.0), (1.86, 0.0)),
    ("C goal", (-50.177, 45.0, 45.0), (1.32, 1.32)),
]


@pytest.mark.parametrize(("name", "joint_deg", "paper_xy"), JOINT_VS_PAPER)
def test_joint_form_cases_reproduce_the_papers_coordinates(
    name: str, joint_deg: tuple[float, float, float], paper_xy: tuple[float, float]
) -> None:
    """docs/method.md: the joint-form cases reproduce the paper's coordinates to 0.01 m."""
    x, y = forward_kinematics(SYS, *(deg(a) for a in joint_deg))
    assert abs(float(x) - paper_xy[0]) <= 0.01, name
    assert abs(float(y) - paper_xy[1]) <= 0.01, name


def test_paper_c_goal_as_rounded_is_outside_the_workspace() -> None:
    """The paper's rounded C goal (1.32, 1.32) lies 1.8668 m from the CM, beyond R_max = b + c = 1.8617 m:
    it is refused as unreachable (code 'unreachable_pose', field 'goal'), not clamped silently."""
    assert math.hypot(1.32, 1.32) > REF.b + REF.c + 1e-3
    start = EndEffectorConfig(0.0, 1.86, 0.0, 1)
    goal = EndEffectorConfig(deg(-50.18), 1.32, 1.32, 1)
    with pytest.raises(InputError) as info:
        resolve_endpoints(SYS, start, goal)
    assert info.value.code == "unreachable_pose"
    assert info.value.field == "goal"
    assert "R_max" in info.value.rule


def test_paper_c_start_is_inside_the_workspace() -> None:
    """(1.86, 0) is inside R_max = 1.8617 m: q2 = acos((r² − b² − c²)/(2bc)) is small but not 0."""
    j = inverse_kinematics(SYS, EndEffectorConfig(0.0, 1.86, 0.0, 1))
    q2 = math.acos((1.86**2 - REF.b**2 - REF.c**2) / (2 * REF.b * REF.c))
    assert j.theta2 - j.theta1 == pytest.approx(q2, abs=1e-12)
    assert 0.05 < q2 < 0.1


@pytest.mark.parametrize(
    ("x", "y"),
    [(1.87, 0.0), (0.0, -2.0), (1e3, 1e3), (0.0, 0.0), (0.05, 0.03), (-0.07, 0.0)],
)
@pytest.mark.parametrize("which", ["start", "goal"])
def test_points_outside_the_annulus_are_unreachable(x: float, y: float, which: str) -> None:
    """Outside R_min <= r <= R_max: InputError with code 'unreachable_pose' naming the endpoint."""
    r = math.hypot(x, y)
    assert r > REF.b + REF.c or r < abs(REF.b - REF.c)
    bad = EndEffectorConfig(0.0, x, y, 1)
    ok = EndEffectorConfig(0.0, 1.0, 0.5, 1)
    pair = (bad, ok) if which == "start" else (ok, bad)
    with pytest.raises(InputError) as info:
        resolve_endpoints(SYS, *pair)
    assert info.value.code == "unreachable_pose"
    assert info.value.field == which


def test_the_annulus_boundaries_are_reachable() -> None:
    """r = R_max gives q2 = 0 (arm stretched), r = R_min gives q2 = ±π (folded)."""
    j = inverse_kinematics(SYS, EndEffectorConfig(0.0, 0.0, REF.b + REF.c, 1))
    assert j.theta2 - j.theta1 == pytest.approx(0.0, abs=1e-7)
    assert j.theta1 == pytest.approx(math.pi / 2, abs=1e-7)
    j = inverse_kinematics(SYS, EndEffectorConfig(0.0, abs(REF.b - REF.c), 0.0, -1))
    assert j.theta2 - j.theta1 == pytest.approx(-math.pi, abs=1e-7)
    assert end_effector(REF, j.theta0, j.theta1, j.theta2) == pytest.approx(
        (abs(REF.b - REF.c), 0.0), abs=1e-9
    )


BAD_CONFIGS: list[tuple[Any, str]] = [
    (EndEffectorConfig(math.nan, 1.0, 0.5, 1), "theta0"),
    (EndEffectorConfig(0.0, math.inf, 0.5, 1), "x"),
    (EndEffectorConfig(0.0, 1.0, -math.inf, 1), "y"),
    (EndEffectorConfig(0.0, 1.0, math.nan, 1), "y"),
    (EndEffectorConfig(0.0, 1.0, 0.5, 0), "elbow"),  # type: ignore[arg-type]
    (EndEffectorConfig(0.0, 1.0, 0.5, 2), "elbow"),  # type: ignore[arg-type]
    (JointConfig(math.nan, 0.0, 0.0), "theta0"),
    (JointConfig(0.0, math.inf, 0.0), "theta1"),
    (JointConfig(0.0, 0.0, -math.inf), "theta2"),
    (JointConfig(0.0, "1", 0.0), "theta1"),  # type: ignore[arg-type]
]


@pytest.mark.parametrize(("config", "name"), BAD_CONFIGS)
@pytest.mark.parametrize("which", ["start", "goal"])
def test_bad_configurations_name_the_field(config: Any, name: str, which: str) -> None:
    """Non-finite or non-numeric coordinates and a bad elbow sign: InputError naming e.g. 'goal.x'."""
    ok = JointConfig(0.0, 0.1, 0.2)
    pair = (config, ok) if which == "start" else (ok, config)
    with pytest.raises(InputError) as info:
        resolve_endpoints(SYS, *pair)
    assert info.value.field == f"{which}.{name}"
    assert info.value.code == "validation_error"


def test_not_a_configuration() -> None:
    """Anything but a JointConfig or EndEffectorConfig is refused, naming the endpoint."""
    with pytest.raises(InputError) as info:
        resolve_endpoints(SYS, (0.0, 0.0, 0.0), JointConfig(0, 0, 0))  # type: ignore[arg-type]
    assert info.value.field == "start"


def test_joint_form_q2_is_wrapped() -> None:
    """q2 = θ2 − θ1 is wrapped to [−π, π]; θ2 is rewritten as θ1 + q2 by resolve_endpoints."""
    assert JointConfig(0.0, 0.0, 1.5 * math.pi).q2 == pytest.approx(-0.5 * math.pi)
    assert JointConfig(0.0, 1.0, 1.0 - 1.25 * math.pi).q2 == pytest.approx(0.75 * math.pi)
    assert JointConfig(0.0, 0.0, -math.pi).q2 == -math.pi
    s, g = resolve_endpoints(
        SYS, JointConfig(0.1, 0.2, 0.2 + 2 * math.pi + 0.3), JointConfig(0.0, 5.0, 5.0 - 0.4)
    )
    assert s.theta2 - s.theta1 == pytest.approx(0.3)
    assert g.theta2 - g.theta1 == pytest.approx(-0.4)
    assert g.theta1 == 5.0  # joint form: Δθ1 taken as given, even beyond half a turn


def test_end_effector_form_takes_the_short_way_round() -> None:
    """With an end-effector endpoint, Δθ1 is the wrapped difference in (−π, π]."""
    start = JointConfig(0.0, deg(170.0), deg(200.0))
    goal_joint = (0.0, deg(-170.0), deg(-140.0))
    x, y = forward_kinematics(SYS, *goal_joint)
    s, g = resolve_endpoints(SYS, start, EndEffectorConfig(0.0, float(x), float(y), 1))
    assert g.theta1 - s.theta1 == pytest.approx(deg(20.0), abs=1e-9)
    assert g.theta2 - g.theta1 == pytest.approx(deg(30.0), abs=1e-9)
    xe, ye = end_effector(REF, g.theta0, g.theta1, g.theta2)
    assert (xe, ye) == pytest.approx((float(x), float(y)), abs=1e-12)


def test_q2_at_pi_takes_the_other_ends_sign() -> None:
    """q2 = π lies on both elbow branches; it is written −π when the other end has q2 < 0."""
    s, g = resolve_endpoints(SYS, JointConfig(0.0, 0.0, math.pi), JointConfig(0.0, 0.5, 0.5 - 1.0))
    assert s.theta2 - s.theta1 == pytest.approx(-math.pi)
    s, g = resolve_endpoints(SYS, JointConfig(0.0, 0.0, 1.0), JointConfig(0.0, 0.5, 0.5 - math.pi))
    assert g.theta2 - g.theta1 == pytest.approx(math.pi)


def test_wrap_angle() -> None:
    """wrap_angle maps to (−π, π]."""
    assert wrap_angle(math.pi) == math.pi
    assert wrap_angle(-math.pi) == math.pi
    assert wrap_angle(3 * math.pi) == pytest.approx(math.pi)
    for a in np.linspace(-20, 20, 101):
        w = wrap_angle(float(a))
        assert -math.pi < w <= math.pi
        assert math.remainder(float(a) - w, 2 * math.pi) == pytest.approx(0.0, abs=1e-12)
