"""Many quartic steps at once: :class:`QuarticPencil`, the steps of an affine family of (b4, θ0_fin).

x = cos q2 and its ω-derivatives are affine in (b4, θ0_fin) (docs/method.md fact 1), so the steps of
many points cost array arithmetic on a few steps' x values; the active-set NLPs' scans
(:mod:`solver.step_slots`, :mod:`solver.window_scan`) measure their points with it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from solver.dynamics import arm_loads, base_acceleration, joint_torques
from solver.polynomial import quintic_in_time
from solver.segments import QuarticSegment

__all__ = ["QuarticPencil"]

FloatArray = npt.NDArray[np.float64]


class QuarticPencil:
    """The steps ``base`` + Σ w_i (``directions[i]`` − ``base``) of quartic steps with the same ends of
    q2, timing and branch, at local instants ``t``: x and its ω-derivatives are affine in (b4, θ0_fin)
    (docs/method.md fact 1), so :meth:`loads` of many steps costs array arithmetic only; what does not
    depend on the weights (the time law, every step's x) is computed once here. The active-set NLPs'
    scans use it: along b4 with θ0_fin fixed (one direction, solver.step_slots), and over (b4, θ0_fin)
    in a window (two, solver.window_scan)."""

    def __init__(self, base: QuarticSegment, directions: Sequence[QuarticSegment], t: FloatArray) -> None:
        self.base = base
        p = base.path
        s, ds, dds = quintic_in_time(t, base.duration)
        omega = p.h * s
        self._rates = (p.h * ds, p.h * dds)
        self._at = p.x(omega)
        self._slopes = [
            tuple(b - a for a, b in zip(self._at, d.path.x(omega), strict=True)) for d in directions
        ]

    def part(self, instants: slice) -> QuarticPencil:
        """The same pencil at the instants ``instants`` of its own (the same numbers, no recomputation)."""
        out = object.__new__(QuarticPencil)
        out.base = self.base
        out._rates = (self._rates[0][instants], self._rates[1][instants])
        out._at = _columns(self._at, instants)
        out._slopes = [_columns(slope, instants) for slope in self._slopes]
        return out

    def loads(self, weights: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """τ1, τ2 [N m] and q̇1, q̇2 [rad/s] of the steps of ``weights`` (one row per step, a column per
        direction; a vector for one direction), one row per step."""
        c2, s2, d_q2, dd_q2 = self._elbow(weights)
        d_omega, dd_omega = self._rates
        _, tau1, tau2, d_q1 = arm_loads(self.base.k, c2, s2, d_omega, dd_omega, d_q2, dd_q2)
        return tau1, tau2, d_q1, d_q2

    def torques(self, weights: FloatArray) -> tuple[FloatArray, FloatArray]:
        """τ1, τ2 [N m] of the steps of ``weights``, as :meth:`loads` gives them (without the rates)."""
        c2, s2, d_q2, dd_q2 = self._elbow(weights)
        d_omega, dd_omega = self._rates
        dd_theta0 = base_acceleration(self.base.k, c2, s2, d_omega, dd_omega, d_q2, dd_q2)
        tau1, tau2 = joint_torques(self.base.k, c2, s2, dd_theta0, d_omega, dd_omega, dd_omega + dd_q2)
        return tau1, tau2

    def _elbow(self, weights: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """(cos q2, sin q2, q̇2, q̈2) of the steps of ``weights``, one row per step."""
        w = np.asarray(weights, dtype=float).reshape(-1, len(self._slopes))
        x, dx, ddx = self._at
        for i, (sx, sdx, sddx) in enumerate(self._slopes):
            wi = w[:, i : i + 1]
            x, dx, ddx = x + wi * sx, dx + wi * sdx, ddx + wi * sddx
        return self.base._elbow_at(x, dx, ddx, *self._rates)


def _columns(
    values: tuple[FloatArray, FloatArray, FloatArray], instants: slice
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """x, dx/dω and d²x/dω² at the instants ``instants`` of their own."""
    return values[0][instants], values[1][instants], values[2][instants]
