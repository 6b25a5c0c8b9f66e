"""solver.bounds: the paper's bounds (eqs. 12–22) and the tight bounds (docs/method.md fact 4) on Δθ0."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver import EndEffectorConfig, JointConfig, System, base_rotation_bounds, resolve_endpoints
from solver.bounds import Interval, Side
from tests.solver.independent import (
    PAPER_CASES,
    TABLE1,
    Ref,
    deg,
    paper_endpoints,
    reference_coefficients,
)

SYS = System.table1()
REF = reference_coefficients(TABLE1)
D = math.degrees


def paper_bounds_reference(ref: Ref, d_theta1: float, q2_in: float, q2_fin: float) -> tuple[float, float]:
    """Paper (14)–(15) + (19) with (20)–(21), written out here (no crossing of 180°)."""
    f1_min, f1_max = ref.f1(1.0), ref.f1(-1.0)
    if d_theta1 > 0:
        lo01, hi01 = f1_min * d_theta1, f1_max * d_theta1
    else:
        lo01, hi01 = f1_max * d_theta1, f1_min * d_theta1
    c_in, c_fin = math.cos(q2_in), math.cos(q2_fin)
    c2_max = 1.0 if q2_in * q2_fin < 0 else max(c_in, c_fin)
    c2_min = min(c_in, c_fin)
    f2_min, f2_max = ref.f2(c2_max), ref.f2(c2_min)
    d_q2 = q2_fin - q2_in
    if d_q2 > 0:
        lo02, hi02 = f2_min * d_q2, f2_max * d_q2
    else:
        lo02, hi02 = f2_max * d_q2, f2_min * d_q2
    return lo01 + lo02, hi01 + hi02


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_joint_form_bounds_reproduce_the_paper(name: str) -> None:
    """Paper section 4: (Δθ1, Δq2) and the Δθ0 bounds (8.9, 91.8)°, (−42.3, 45.2)°, (−50.2, −14.0)°
    to 0.1°, for the joint-form cases of docs/method.md."""
    case = PAPER_CASES[name]
    s, g = resolve_endpoints(SYS, *paper_endpoints(name))
    b = base_rotation_bounds(SYS, s, g)
    assert D(b.delta_theta1) == pytest.approx(case.deltas_deg[0], abs=1e-9)
    assert D(b.delta_q2) == pytest.approx(case.deltas_deg[1], abs=1e-9)
    assert abs(D(b.paper.lo) - case.paper_bounds_deg[0]) <= 0.1
    assert abs(D(b.paper.hi) - case.paper_bounds_deg[1]) <= 0.1
    lo, hi = paper_bounds_reference(REF, b.delta_theta1, s.q2, g.q2)
    assert b.paper.lo == pytest.approx(lo, abs=1e-12)
    assert b.paper.hi == pytest.approx(hi, abs=1e-12)


@pytest.mark.parametrize("name", ["A", "B", "C"])
def test_tight_bounds_are_fact4_and_inside_the_papers(name: str) -> None:
    """Tight bounds = [min, max f1(±1)Δθ1] + Δθ02 (fact 4); strictly inside the paper's for A and B, equal
    for C (q2 ≡ 0, so the q2 term vanishes)."""
    s, g = resolve_endpoints(SYS, *paper_endpoints(name))
    b = base_rotation_bounds(SYS, s, g)
    lo, hi = REF.tight(g.theta1 - s.theta1, s.q2, g.q2)
    assert b.tight.lo == pytest.approx(lo, abs=1e-12)
    assert b.tight.hi == pytest.approx(hi, abs=1e-12)
    assert b.delta_theta02 == pytest.approx(REF.delta_theta02(s.q2, g.q2), abs=1e-12)
    if name == "C":
        assert b.tight.lo == pytest.approx(b.paper.lo, abs=1e-12)
        assert b.tight.hi == pytest.approx(b.paper.hi, abs=1e-12)
        assert b.tight.lo == pytest.approx(REF.f1(1.0) * deg(45.0), abs=1e-12)
        assert D(b.tight.lo) == pytest.approx(-50.1774, abs=1e-4)  # docs/method.md
    else:
        assert b.paper.lo < b.tight.lo - deg(1.0)
        assert b.tight.hi < b.paper.hi - deg(1.0)


def _ee(cfg: tuple[float, float, float, int]) -> EndEffectorConfig:
    return EndEffectorConfig(deg(cfg[0]), cfg[1], cfg[2], cfg[3])  # type: ignore[arg-type]


@pytest.mark.parametrize(("name", "angle_tol", "bound_tol"), [("A", 0.2, 0.15), ("B", 5.0, 2.5)])
def test_end_effector_form_bounds_are_near_the_papers(name: str, angle_tol: float, bound_tol: float) -> None:
    """The paper's rounded coordinates give (Δθ1, Δq2) and bounds near the paper's; docs/method.md: case B
    differs by about 2° because its goal lies near the inner radius, where 0.01 m moves q2 by degrees."""
    case = PAPER_CASES[name]
    s, g = resolve_endpoints(SYS, _ee(case.start_ee), _ee(case.goal_ee))
    b = base_rotation_bounds(SYS, s, g)
    assert abs(D(b.delta_theta1) - case.deltas_deg[0]) <= angle_tol
    assert abs(D(b.delta_q2) - case.deltas_deg[1]) <= angle_tol
    assert abs(D(b.paper.lo) - case.paper_bounds_deg[0]) <= bound_tol
    assert abs(D(b.paper.hi) - case.paper_bounds_deg[1]) <= bound_tol
    lo, hi = REF.tight(b.delta_theta1, s.q2, g.q2)
    assert (b.tight.lo, b.tight.hi) == pytest.approx((lo, hi), abs=1e-12)


def test_end_effector_form_case_c() -> None:
    """C in end-effector form: (1.86, 0) to the point at 45° on the same radius (it rounds to the paper's
    (1.32, 1.32), which itself lies outside R_max): Δθ1 = 45°, Δq2 = 0, bounds ≈ (−50.2, −14.0)°."""
    start = EndEffectorConfig(0.0, 1.86, 0.0, 1)
    goal = EndEffectorConfig(deg(-30.0), 1.86 * math.cos(deg(45.0)), 1.86 * math.sin(deg(45.0)), 1)
    assert (round(goal.x, 2), round(goal.y, 2)) == (1.32, 1.32)
    s, g = resolve_endpoints(SYS, start, goal)
    b = base_rotation_bounds(SYS, s, g)
    assert D(b.delta_theta1) == pytest.approx(45.0, abs=1e-9)
    assert b.delta_q2 == pytest.approx(0.0, abs=1e-12)
    assert abs(D(b.tight.lo) - -50.2) <= 0.1 and abs(D(b.tight.hi) - -14.0) <= 0.1


def _integrate_delta_theta0(ref: Ref, theta1: np.ndarray, q2: np.ndarray) -> float:
    """Δθ0 = ∫ f1(c2) dθ1 + f2(c2) dq2 (paper 10–11) along a sampled path, trapezoid on a dense grid."""
    c2 = np.cos(q2)
    f1 = -(ref.alpha1 + ref.alpha2 + 2 * ref.alpha3 * c2) / ref.alpha0
    f2 = -(ref.alpha2 + ref.alpha3 * c2) / ref.alpha0
    integrand_1 = 0.5 * (f1[1:] + f1[:-1]) * np.diff(theta1)
    integrand_2 = 0.5 * (f2[1:] + f2[:-1]) * np.diff(q2)
    return float(np.sum(integrand_1) + np.sum(integrand_2))


def test_tight_bounds_hold_for_random_monotonic_paths() -> None:
    """Any path with θ1 monotonic and q2 inside (−π, π) turns the base by a Δθ0 within the tight bounds
    (for q2 monotonic and of one sign also within the paper's bounds), by direct integration of eq. (10)."""
    rng = np.random.default_rng(11)
    s = np.linspace(0.0, 1.0, 40001)
    for _ in range(60):
        d_theta1 = rng.uniform(-2.5, 2.5)
        sign = rng.choice([-1.0, 1.0])
        q2_in, q2_fin = sign * rng.uniform(0.05, 3.0), sign * rng.uniform(0.05, 3.0)
        # monotonic θ1 (time warp), q2 wandering anywhere in (−π, π)
        warp = s + rng.uniform(-0.15, 0.15) * np.sin(np.pi * s) * rng.uniform(0.0, 1.0)
        theta1 = d_theta1 * warp
        assert np.all(np.diff(theta1) * d_theta1 >= 0)
        wander = rng.uniform(-1.0, 1.0) * np.sin(np.pi * s * rng.integers(1, 4))
        q2 = np.clip(q2_in + (q2_fin - q2_in) * s + wander, -math.pi + 1e-6, math.pi - 1e-6)
        q2[0], q2[-1] = q2_in, q2_fin
        start = JointConfig(0.0, 0.0, q2_in)
        goal = JointConfig(0.0, d_theta1, d_theta1 + q2_fin)
        b = base_rotation_bounds(SYS, start, goal)
        d0 = _integrate_delta_theta0(REF, theta1, q2)
        assert b.tight.lo - 1e-6 <= d0 <= b.tight.hi + 1e-6
        q2_mono = q2_in + (q2_fin - q2_in) * s**2
        d0_mono = _integrate_delta_theta0(REF, theta1, q2_mono)
        assert b.tight.lo - 1e-6 <= d0_mono <= b.tight.hi + 1e-6
        assert b.paper.lo - 1e-6 <= d0_mono <= b.paper.hi + 1e-6
        assert b.paper.lo <= b.tight.lo + 1e-12 and b.tight.hi <= b.paper.hi + 1e-12


def test_paper_bounds_when_q2_crosses_zero() -> None:
    """(20): when q2 crosses 0 during the motion, c2,max = 1."""
    start, goal = JointConfig(0.0, 0.0, deg(-40.0)), JointConfig(0.0, deg(30.0), deg(30.0 + 70.0))
    b = base_rotation_bounds(SYS, start, goal)
    lo, hi = paper_bounds_reference(REF, deg(30.0), deg(-40.0), deg(70.0))
    assert (b.paper.lo, b.paper.hi) == pytest.approx((lo, hi), abs=1e-12)
    assert b.delta_q2 == pytest.approx(deg(110.0))


def test_check_classifies_requests() -> None:
    """check(): inside (within 1e-9 rad counts as inside), below or above by the excess, with a sentence."""
    s, g = paper_endpoints("C")
    b = base_rotation_bounds(SYS, s, g)
    inside = b.check(deg(-30.0))
    assert inside.within and inside.side is Side.INSIDE and inside.excess == 0.0
    assert b.check(b.tight.lo - 5e-10).within
    below = b.check(deg(-50.18))
    assert not below.within and below.side is Side.BELOW
    assert below.excess == pytest.approx(b.tight.lo - deg(-50.18), abs=1e-15)
    assert "-50.1774" in below.describe() and "lower" in below.describe()
    above = b.check(deg(0.0))
    assert above.side is Side.ABOVE and above.excess == pytest.approx(-b.tight.hi)
    assert "upper" in above.describe()
    assert "within" in inside.describe()


def test_interval() -> None:
    """Interval: spanning, sum, contains, width."""
    i = Interval.spanning(3.0, -1.0, 2.0)
    assert (i.lo, i.hi, i.width) == (-1.0, 3.0, 4.0)
    j = i + Interval(1.0, 2.0)
    assert (j.lo, j.hi) == (0.0, 5.0)
    assert i.contains(3.0) and not i.contains(3.1) and i.contains(3.1, tol=0.2)
