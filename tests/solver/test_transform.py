"""solver.transform: the paper's (A.3) and its inverse (A.4), and du + v dw = 0 ⇔ eq. (3)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from solver import System
from solver.transform import inverse_transform, transform
from tests.solver.independent import TABLE1, reference_coefficients, uvw

K = System.table1().coefficients
REF = reference_coefficients(TABLE1)


def test_transform_is_a3() -> None:
    """u = α0 θ0 + α2 θ2 − α3 sin(θ1 − θ2), v = α1 + 2 α3 cos(θ1 − θ2), w = θ1."""
    rng = np.random.default_rng(3)
    th = rng.uniform(-3, 3, (3, 40))
    u, v, w = transform(K, th[0], th[1], th[2])
    for i in range(40):
        assert (u[i], v[i], w[i]) == pytest.approx(uvw(REF, *th[:, i]), abs=1e-12)


@pytest.mark.parametrize("sigma", [1, -1])
def test_inverse_transform_round_trip(sigma: int) -> None:
    """(A.4) on branch σ recovers (θ0, θ1, θ2) whenever q2 = θ2 − θ1 has the sign σ (|q2| <= π)."""
    rng = np.random.default_rng(4)
    theta0 = rng.uniform(-3, 3, 100)
    theta1 = rng.uniform(-3, 3, 100)
    q2 = sigma * rng.uniform(0.0, math.pi, 100)
    q2[:2] = [0.0, sigma * math.pi]
    u, v, w = transform(K, theta0, theta1, theta1 + q2)
    t0, t1, t2 = inverse_transform(K, u, v, w, sigma)
    assert np.allclose(t0, theta0, atol=1e-12)
    assert np.array_equal(t1, theta1)
    assert np.allclose(t2 - t1, q2, atol=1e-7)  # acos loses accuracy only at q2 = 0, π
    mid = (np.abs(q2) > 1e-3) & (np.abs(q2) < math.pi - 1e-3)
    assert np.allclose((t2 - t1)[mid], q2[mid], atol=1e-11)


def test_inverse_transform_is_the_papers_a4_on_the_positive_branch() -> None:
    """Paper (A.4): θ0 = [u − α2 w − α2 acos x − α3 √(1 − x²)]/α0, θ2 = w + acos x, x = (v − α1)/(2 α3)."""
    for u, v, w in [(3.0, 40.0, 0.2), (-20.0, K.alpha1 + 2 * K.alpha3 * 0.3, -1.1), (0.0, K.alpha1, 2.0)]:
        x = (v - REF.alpha1) / (2 * REF.alpha3)
        theta0 = (
            u - REF.alpha2 * w - REF.alpha2 * math.acos(x) - REF.alpha3 * math.sqrt(1 - x * x)
        ) / REF.alpha0
        t0, t1, t2 = inverse_transform(K, u, v, w, 1)
        assert float(t0) == pytest.approx(theta0, abs=1e-12)
        assert float(t1) == w
        assert float(t2) == pytest.approx(w + math.acos(x), abs=1e-12)


def test_outside_the_restriction_gives_nan() -> None:
    """|x| > 1 (eq. 23 broken) has no inverse: NaN, as documented."""
    v = np.array([K.alpha1 + 2.0 * K.alpha3 * 1.001, K.alpha1 - 2.0 * K.alpha3 * 1.001])
    with np.errstate(invalid="ignore"):
        t0, _, t2 = inverse_transform(K, np.zeros(2), v, np.zeros(2), 1)
    assert np.all(np.isnan(t0)) and np.all(np.isnan(t2))


def test_du_plus_v_dw_is_the_momentum() -> None:
    """Along any smooth path, du/dt + v dw/dt = α0 θ̇0 + (α1 + α3 c2) θ̇1 + (α2 + α3 c2) θ̇2 (eq. 3, 6),
    with the derivative of u taken by central differences."""
    t = np.linspace(0.0, 1.0, 201)
    h = 1e-5

    def path(tt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return (
            0.3 * np.sin(2.0 * tt) - 0.5,
            1.2 * tt**2 - 0.7 * tt + 0.4,
            np.cos(3.0 * tt) + 2.0 * tt,
        )

    th = path(t)
    d_th = [(a - b) / (2 * h) for a, b in zip(path(t + h), path(t - h), strict=True)]
    u_p, _, _ = transform(K, *path(t + h))
    u_m, _, _ = transform(K, *path(t - h))
    _, v, _ = transform(K, *th)
    lhs = (u_p - u_m) / (2 * h) + v * d_th[1]
    c2 = np.cos(th[2] - th[1])
    momentum = (
        REF.alpha0 * d_th[0]
        + (REF.alpha1 + REF.alpha3 * c2) * d_th[1]
        + (REF.alpha2 + REF.alpha3 * c2) * d_th[2]
    )
    assert np.allclose(lhs, momentum, atol=1e-7)
    assert np.max(np.abs(momentum)) > 1.0  # the check is not vacuous
