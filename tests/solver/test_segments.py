"""Peak measurement of sampled motions (solver.segments.peak_of)."""

from __future__ import annotations

import numpy as np
import pytest

from solver.segments import peak_of


@pytest.mark.parametrize("phase", [0.0, 0.123, 0.4999, 1.7])
def test_parabolic_peak_is_much_closer_than_the_largest_sample(phase: float) -> None:
    """f(t) = 3 sin(5t + phase) − 1 on 1001 points: the true max |f| is 4 (sin = −1) or 2 (sin = 1)."""
    t = np.linspace(0.0, 2.0, 1001)
    f = 3.0 * np.sin(5.0 * t + phase) - 1.0
    dense = np.linspace(0.0, 2.0, 2_000_001)
    truth = float(np.max(np.abs(3.0 * np.sin(5.0 * dense + phase) - 1.0)))
    assert abs(peak_of(f) - truth) < 1e-9
    assert peak_of(f) >= float(np.max(np.abs(f)))


def test_peak_at_an_end_is_the_sample() -> None:
    t = np.linspace(0.0, 1.0, 11)
    assert peak_of(t**2) == 1.0
    assert peak_of(-(t**3)) == 1.0
    assert peak_of(np.zeros(5)) == 0.0
