"""solver.model: the Table 1 system, the coefficients (A.2, eq. 4) and the validation of parameters."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest
from scipy.integrate import quad

from solver import Body, InputError, System
from tests.solver.independent import (
    TABLE1,
    SystemParams,
    make_system,
    multibody_energy_and_momentum,
    multibody_points,
    reference_coefficients,
)

#: A few other valid systems (r0 = 0), including zero lengths where b, c stay > 0.
OTHER_SYSTEMS: list[SystemParams] = [
    ((120.0, 15.0, 0.7, 0.0), (12.0, 0.8, 0.3, 0.6), (9.0, 0.4, 0.45, 0.25)),
    ((50.0, 2.0, 0.0, 0.0), (20.0, 1.5, 0.0, 0.9), (20.0, 1.0, 0.4, 0.0)),
    ((1000.0, 900.0, 2.0, 0.0), (5.0, 0.01, 1.2, 1.1), (1.0, 0.002, 0.9, 0.3)),
    ((3.0, 0.1, 0.2, 0.0), (2.0, 0.05, 0.25, 0.15), (1.5, 0.03, 0.2, 0.1)),
]


def test_table1_matches_the_paper() -> None:
    """Paper, section 4 under Table 1: a = 0, b = 0.89 m, c = 0.97 m, R_max = 1.86 m (2 decimals);
    docs/method.md: R_min = |b − c| = 0.0745 m (the paper's 0.08 m is 0.97 − 0.89 of its rounded values)."""
    k = System.table1().coefficients
    assert k.a == 0.0
    assert round(k.b, 2) == 0.89
    assert round(k.c, 2) == 0.97
    assert round(k.r_max, 2) == 1.86
    assert k.r_max == pytest.approx(k.b + k.c, abs=1e-15)
    assert k.r_min == pytest.approx(abs(k.b - k.c), abs=1e-15)
    assert abs(k.r_min - 0.0745) < 1e-4
    assert round(0.97 - 0.89, 2) == 0.08  # where the paper's R_min comes from


def test_table1_bodies_are_the_papers() -> None:
    """Paper Table 1, body by body (m, I, l, r)."""
    bodies = System.table1().bodies
    assert [(b.mass, b.inertia, b.l, b.r) for b in bodies] == [tuple(p) for p in TABLE1]


@pytest.mark.parametrize("params", [TABLE1, *OTHER_SYSTEMS])
def test_coefficients_follow_appendix_a2(params: SystemParams) -> None:
    """α0..α3 (A.2) and a, b, c (eq. 4), computed here from the paper's formulas, agree to 1e-9."""
    ref = reference_coefficients(params)
    k = make_system(params).coefficients
    for name in ("alpha0", "alpha1", "alpha2", "alpha3", "a", "b", "c"):
        assert getattr(k, name) == pytest.approx(getattr(ref, name), rel=1e-12, abs=1e-9), name
    assert k.r_min == pytest.approx(abs(ref.b - ref.c), abs=1e-12)
    assert k.r_max == pytest.approx(ref.b + ref.c, abs=1e-12)


def test_table1_alphas_by_hand() -> None:
    """The Table 1 α's worked out by hand from (A.2): M = 470 kg."""
    k = System.table1().coefficients
    m = 470.0
    assert k.alpha0 == pytest.approx(66.67, abs=1e-9)
    assert k.alpha1 == pytest.approx(3.33 + (400 * 40 * 0.25 + 40 * 30 * 0.25 + 400 * 30 * 1.0) / m, abs=1e-9)
    assert k.alpha2 == pytest.approx(2.50 + 30 * 440 * 0.25 / m, abs=1e-9)
    assert k.alpha3 == pytest.approx((40 * 30 * 0.25 + 400 * 30 * 0.5) / m, abs=1e-9)
    assert k.b == pytest.approx((0.5 * 440 + 0.5 * 400) / m, abs=1e-12)
    assert k.c == pytest.approx(0.5 * 440 / m + 0.5, abs=1e-12)


@pytest.mark.parametrize("params", [TABLE1, *OTHER_SYSTEMS])
def test_coefficients_agree_with_a_multibody_model(params: SystemParams) -> None:
    """A body-by-body model (CM fixed at the origin) gives the end effector of eq. (4), the kinetic
    energy ½(α0 θ̇0² + α1 θ̇1² + α2 θ̇2² + 2 α3 cos q2 θ̇1 θ̇2) and the momentum of eq. (3)."""
    k = make_system(params).coefficients
    masses = np.array([p[0] for p in params])
    rng = np.random.default_rng(7)
    for _ in range(20):
        theta = rng.uniform(-math.pi, math.pi, 3)
        d_theta = rng.normal(size=3)
        points = multibody_points(params, theta)
        assert np.allclose(masses @ points[:3], 0.0, atol=1e-12)  # the system CM is the origin
        x = k.a * math.cos(theta[0]) + k.b * math.cos(theta[1]) + k.c * math.cos(theta[2])
        y = k.a * math.sin(theta[0]) + k.b * math.sin(theta[1]) + k.c * math.sin(theta[2])
        assert points[3] == pytest.approx([x, y], abs=1e-12)
        energy, momentum = multibody_energy_and_momentum(params, theta, d_theta)
        c2 = math.cos(theta[2] - theta[1])
        t_alpha = 0.5 * (
            k.alpha0 * d_theta[0] ** 2
            + k.alpha1 * d_theta[1] ** 2
            + k.alpha2 * d_theta[2] ** 2
            + 2 * k.alpha3 * c2 * d_theta[1] * d_theta[2]
        )
        assert energy == pytest.approx(t_alpha, rel=1e-11, abs=1e-12)
        l_alpha = (
            k.alpha0 * d_theta[0]
            + (k.alpha1 + k.alpha3 * c2) * d_theta[1]
            + (k.alpha2 + k.alpha3 * c2) * d_theta[2]
        )
        assert momentum == pytest.approx(l_alpha, rel=1e-11, abs=1e-12)


@pytest.mark.parametrize("params", [TABLE1, *OTHER_SYSTEMS])
def test_f1_f2_and_delta_theta02(params: SystemParams) -> None:
    """f1 (eq. 12), f2 (eq. 16) and the q2 part of the base rotation (docs/method.md fact 3, = ∫ f2 dq2)."""
    k = make_system(params).coefficients
    ref = reference_coefficients(params)
    for c2 in np.linspace(-1.0, 1.0, 9):
        assert k.f1(float(c2)) == pytest.approx(ref.f1(float(c2)), rel=1e-12)
        assert k.f2(float(c2)) == pytest.approx(ref.f2(float(c2)), rel=1e-12)
        assert k.f1(float(c2)) < 0.0  # eq. (12): f1 < 0 for every c2 (positive definite inertia)
    for q_in, q_fin in [(0.3, 1.2), (-2.9, -0.1), (2.5, 0.0), (-1.0, 1.0), (0.0, math.pi)]:
        integral, _ = quad(lambda q: ref.f2(math.cos(q)), q_in, q_fin, epsabs=1e-13, epsrel=1e-13)
        assert k.delta_theta02(q_in, q_fin) == pytest.approx(integral, abs=1e-11)


def test_table1_f2_changes_sign() -> None:
    """Paper (18): for Table 1, α2 − α3 < 0, so f2,max = f2(−1) > 0 > f2,min = f2(1)."""
    k = System.table1().coefficients
    assert k.alpha2 - k.alpha3 < 0.0
    assert k.f2(-1.0) > 0.0 > k.f2(1.0)


def _table1_with(index: int, **change: Any) -> tuple[Body, Body, Body]:
    bodies = list(System.table1().bodies)
    b = bodies[index]
    values = {"mass": b.mass, "inertia": b.inertia, "l": b.l, "r": b.r, **change}
    bodies[index] = Body(**values)
    return bodies[0], bodies[1], bodies[2]


BAD_BODY_VALUES = [
    (0, "mass", math.nan),
    (1, "mass", math.inf),
    (2, "mass", -math.inf),
    (0, "mass", -400.0),
    (1, "mass", 0.0),
    (0, "inertia", 0.0),
    (2, "inertia", -2.5),
    (1, "inertia", math.nan),
    (1, "l", -0.5),
    (2, "r", -0.1),
    (2, "l", math.inf),
    (1, "r", math.nan),
    (0, "l", -1.0),
    (1, "mass", "40"),
    (2, "inertia", True),
    (0, "r", 0.1),  # r0 != 0: the arm is not mounted at the base CM (a != 0)
    (0, "r", 1e-9),
]


@pytest.mark.parametrize(("index", "name", "value"), BAD_BODY_VALUES)
def test_bad_body_values_are_refused_naming_the_field(index: int, name: str, value: Any) -> None:
    """NaN, infinities, non-positive mass or inertia, negative lengths, non-numbers and r0 != 0 are
    refused with an InputError whose .field names the parameter."""
    with pytest.raises(InputError) as info:
        System(_table1_with(index, **{name: value}))
    err = info.value
    assert err.field == f"bodies[{index}].{name}"
    assert err.code == "validation_error"
    assert err.field in str(err)
    assert err.rule
    if isinstance(value, float) and math.isnan(value):
        assert isinstance(err.value, float) and math.isnan(err.value)
    else:
        assert err.value == value


def test_r0_message_explains_the_mounting() -> None:
    """r0 != 0 is refused with a message saying the method needs the arm at the base CM."""
    with pytest.raises(InputError) as info:
        System(_table1_with(0, r=0.2))
    assert "r0" in info.value.rule and "CM" in info.value.rule


@pytest.mark.parametrize(
    "bodies",
    [
        # b = 0: link 1 has no length at all
        (Body(400, 66.67, 1.0, 0.0), Body(40, 3.33, 0.0, 0.0), Body(30, 2.5, 0.5, 0.5)),
        # c = 0: link 2 has no length at all
        (Body(400, 66.67, 1.0, 0.0), Body(40, 3.33, 0.5, 0.5), Body(30, 2.5, 0.0, 0.0)),
    ],
)
def test_zero_reach_is_refused(bodies: tuple[Body, Body, Body]) -> None:
    """b and c must be > 0 (a non-degenerate annulus); the error names the bodies."""
    with pytest.raises(InputError) as info:
        System(bodies)
    assert info.value.field == "bodies"


def test_wrong_number_of_bodies_and_wrong_types() -> None:
    """Exactly three Body objects are needed."""
    base, link1, link2 = System.table1().bodies
    with pytest.raises(InputError) as info:
        System((base, link1))  # type: ignore[arg-type]
    assert info.value.field == "bodies"
    with pytest.raises(InputError) as info:
        System((base, (40.0, 3.33, 0.5, 0.5), link2))  # type: ignore[arg-type]
    assert info.value.field == "bodies[1]"


def test_integers_and_lists_are_accepted() -> None:
    """Integer parameters are numbers too; a list of bodies is normalised to a tuple of floats."""
    s = System([Body(400, 66.67, 1, 0), Body(40, 3.33, 0.5, 0.5), Body(30, 2.5, 0.5, 0.5)])  # type: ignore[arg-type]
    assert isinstance(s.bodies, tuple)
    assert all(isinstance(b.mass, float) for b in s.bodies)
    assert s.coefficients == System.table1().coefficients
