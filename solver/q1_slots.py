"""The shoulder range in the active-set NLP: rows for q1 = θ1 − θ0 at its extremes, verified densely.

Along a quartic step θ0 = (u − α2 θ2 − α3 sin q2)/α0 with θ2 = w + q2 (docs/method.md, A.4), so

    q1(ω) = (1 + α2/α0) w − u(ω)/α0 + (α2 q2 + α3 sin q2)/α0,   q2 = σ acos x(ω):

u and x are affine in (b4, θ0_fin) at every ω (docs/method.md fact 1), q1 is not (q2 and sin q2 are
not affine in x), but it is a smooth function of ω whose extremes the NLP can hold with rows of the
kind of x's (:func:`solver.slot_rows.x_extremes`: the vertex of the parabola through three samples,
docs/method.md fact 10). At the goal q1 = θ1_fin − θ0_fin: a bound on θ0_fin (:func:`goal_bounds`), and
fixed with θ0_fin. The start's q1 is fixed. Between its extremes and its ends q1 is monotonic, so the
rows at the interior extremes and the ends keep the whole step in the range; the extremes are found on
a dense grid of ω after each solve (:meth:`Q1Slots.missed`), and the slots move onto them
(:meth:`Q1Slots.at`) while the step leaves the window or a binding row misstates its extreme
(docs/method.md fact 11). The start's scans see q1 too (:class:`Q1Pencil`).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from solver.joint_limits import LIMIT_TOL, path_q1, shoulder_q1
from solver.model import Coefficients
from solver.polynomial import QuarticPath
from solver.slot_rows import Q1_SLOTS, x_extremes

__all__ = ["Q1_TOL", "Q1Pencil", "Q1Slots", "goal_bounds", "shoulder_path"]

FloatArray = npt.NDArray[np.float64]

#: Points of normalised ω on which q1's extremes are found (then refined twice by parabolas).
DENSE = 1001
#: A q1 slot set holds while the step's extremes pass the rows' window by at most this [rad] (and by
#: at most half the margin, LIMIT_TOL / 2 where there is none), and a binding row (within BIND of the
#: window's end) says its extreme to this: a row on its extreme is the parabola's vertex, off by about
#: (f‴ δ²)²/(72 f″) with δ = SPAN (1e-9 for the sharp dips near an end of the bench's requests).
Q1_TOL = 1e-8
BIND = 1e-6

_DENSE_XI = np.linspace(0.0, 1.0, DENSE)
_COARSE = np.linspace(0.0, 1.0, Q1_SLOTS + 2)[1:-1]
#: The ω grid (normalised) of the start's scans (:class:`Q1Pencil`).
_SCAN_XI = np.linspace(0.0, 1.0, 41)
#: The half-width of the second refinement's parabola (normalised ω).
_FINE = 1e-5


def shoulder_path(k: Coefficients, sigma: int, path: QuarticPath, xi: FloatArray) -> FloatArray:
    """q1 = θ1 − θ0 [rad] of the quartic step ``path`` on the branch ``sigma`` at normalised ω ``xi``."""
    return np.asarray(path_q1(k, sigma, path, path.h * np.asarray(xi, dtype=float)), dtype=float)


class Q1Pencil:
    """q1 of the steps ``base`` + Σ w_i (``directions[i]`` − ``base``) (quartic paths with the same ends
    of θ1) on a grid of ω, for the start's scans: u and x are affine in (b4, θ0_fin) at every ω
    (docs/method.md fact 1) and θ1 = w does not move, so the q1 of many steps costs array arithmetic."""

    def __init__(
        self,
        k: Coefficients,
        sigma: int,
        base: QuarticPath,
        directions: Sequence[QuarticPath],
        window: tuple[float, float],
    ) -> None:
        self.k, self.sigma, self.window = k, sigma, window
        omega = base.h * _SCAN_XI
        self._theta1 = base.w_in + omega
        self._u, self._x = base.u(omega), base.x(omega)[0]
        self._slopes = [(d.u(omega) - self._u, d.x(omega)[0] - self._x) for d in directions]

    def excess(self, weights: FloatArray) -> FloatArray:
        """How far [rad] each step of ``weights`` (a row per step, a column per direction; a vector for
        one direction) takes q1 beyond the window on the grid, less Q1_TOL: <= 0 inside and on the
        window's ends (a window's θ0_fin on its bound from the goal's q1, :func:`goal_bounds`, is
        inside to the last bit only up to rounding); inf where not finite."""
        w = np.asarray(weights, dtype=float).reshape(-1, len(self._slopes))
        u, x = self._u, self._x
        for i, (du, dx) in enumerate(self._slopes):
            u, x = u + w[:, i : i + 1] * du, x + w[:, i : i + 1] * dx
        q1 = shoulder_q1(self.k, self.sigma, self._theta1, u, x)
        lo, hi = self.window
        excess = np.maximum(lo - np.min(q1, axis=1), np.max(q1, axis=1) - hi) - Q1_TOL
        return np.asarray(np.nan_to_num(excess, nan=np.inf), dtype=float)


def goal_bounds(theta1_goal: float, window: tuple[float, float]) -> tuple[float, float]:
    """The θ0_fin whose goal q1 = θ1_fin − θ0_fin lies in ``window`` (q1_lo, q1_hi)."""
    return theta1_goal - window[1], theta1_goal - window[0]


@dataclass(frozen=True)
class Q1Slots:
    """The q1 slots of an NLP under a q1 range ``limits``: ``path(z)`` is the step's quartic at the NLP
    point z, ``window`` the range the rows keep q1 in (the margin inside,
    :func:`solver.nlp_step.q1_window`)."""

    k: Coefficients
    sigma: int
    path: Callable[[FloatArray], QuarticPath]
    window: tuple[float, float]
    limits: tuple[float, float]
    #: the last point's extremes (missed, at and keeps look at the same optimum in turn)
    _seen: dict[bytes, list[tuple[float, float, bool]]] = field(
        default_factory=dict, init=False, compare=False, repr=False
    )

    def slack(self) -> tuple[float, float]:
        """How far q1 may pass the window below and above (Q1_TOL, at most half the margin there)."""
        (lo, hi), (q_lo, q_hi) = self.window, self.limits
        return (max(min(Q1_TOL, 0.5 * (lo - q_lo)), 0.5 * LIMIT_TOL),
                max(min(Q1_TOL, 0.5 * (q_hi - hi)), 0.5 * LIMIT_TOL))  # fmt: skip

    def extremes(self, z: FloatArray) -> list[tuple[float, float, bool]]:
        """q1's interior extremes at z: (normalised ω, value, True for a maximum), refined, the nearest
        to (or farthest beyond) the window first."""
        key = np.asarray(z, dtype=float).tobytes()
        if key not in self._seen:
            self._seen.clear()
            self._seen[key] = self._extremes(z)
        return self._seen[key]

    def _extremes(self, z: FloatArray) -> list[tuple[float, float, bool]]:
        path = self.path(z)
        q = shoulder_path(self.k, self.sigma, path, _DENSE_XI)
        lo, mid, hi = q[:-2], q[1:-1], q[2:]
        out = []
        for i in np.flatnonzero(((mid >= lo) & (mid > hi)) | ((mid <= lo) & (mid < hi))):
            top = bool(mid[i] >= lo[i])
            xi, value = _vertex_at(
                lambda t: shoulder_path(self.k, self.sigma, path, t), float(_DENSE_XI[i + 1])
            )
            danger = value - self.window[1] if top else self.window[0] - value
            out.append((danger, xi, value, top))
        out.sort(key=lambda item: -item[0])
        return [(xi, value, top) for _, xi, value, top in out]

    def at(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(q1is, own) at z: the Q1_SLOTS extremes nearest the window's ends, owned as maxima or minima
        (their rows are estimates there), then the coarse grid's points farthest from them (plain
        rows)."""
        chosen = self.extremes(z)[:Q1_SLOTS]
        xis = [xi for xi, _, _ in chosen]
        while len(xis) < Q1_SLOTS:
            gaps = np.min(np.abs(_COARSE[:, None] - np.asarray(xis)[None, :]), axis=1, initial=1.0)
            xis.append(float(_COARSE[int(np.argmax(gaps))]))
        own = np.zeros(2 * Q1_SLOTS)
        for i, (_, _, top) in enumerate(chosen):
            own[i if top else Q1_SLOTS + i] = 1.0
        return np.asarray(xis, dtype=float), own

    def keeps(self, z: FloatArray) -> bool:
        """True when q1 at z keeps the range itself (``limits``, to LIMIT_TOL) at its ends and its
        refined extremes: what the planner's check at 20001 instants will find (it samples them)."""
        ends = shoulder_path(self.k, self.sigma, self.path(z), np.asarray([0.0, 1.0]))
        values = [*ends.tolist(), *(value for _, value, _ in self.extremes(z))]
        lo, hi = self.limits
        return all(lo - LIMIT_TOL <= v <= hi + LIMIT_TOL for v in values)

    def missed(self, z: FloatArray, slots: tuple[FloatArray, FloatArray]) -> bool:
        """True when q1 at z leaves the window by more than :meth:`slack` at an extreme, or a binding row
        of ``slots`` (q1is, own) on an extreme says it wrong by more than Q1_TOL (an estimate from a
        slot the extreme moved away from: it would bias the optimum, or let the NLP hide the extreme)."""
        lo, hi = self.window
        below, above = self.slack()
        found = self.extremes(z)
        if any(value > hi + above if top else value < lo - below for _, value, top in found):
            return True
        xis, own = slots
        path = self.path(z)

        def q1(t: FloatArray) -> FloatArray:
            return shoulder_path(self.k, self.sigma, path, t)

        tops, bottoms = x_extremes(q1, xis, own, Q1_SLOTS, np.maximum)
        for j in range(Q1_SLOTS):
            for owned, row, top, end in (
                (own[j], tops[j], True, hi),
                (own[Q1_SLOTS + j], bottoms[j], False, lo),
            ):
                if owned < 0.5 or abs(row - end) > BIND:
                    continue
                near = [v for xi, v, t in found if t is top and abs(xi - xis[j]) <= 0.05]
                if not near or abs(row - (max(near) if top else min(near))) > Q1_TOL:
                    return True
        return False


def _vertex_at(f: Callable[[FloatArray], FloatArray], xi: float) -> tuple[float, float]:
    """The extreme of ``f`` near the dense grid's node ``xi``: the vertex of the parabola through the
    node and its neighbours, then of one through the vertex and _FINE either side."""
    best = xi
    value = float(f(np.asarray([xi]))[0])
    for half in (1.0 / (DENSE - 1), _FINE):
        lo, mid, hi = (float(v) for v in f(np.asarray([best - half, best, best + half])))
        bend = lo - 2.0 * mid + hi
        if bend == 0.0 or not math.isfinite(bend):
            break
        shift = 0.5 * (lo - hi) / bend
        if abs(shift) > 1.0:
            break
        best = min(max(best + shift * half, 0.0), 1.0)
        value = float(f(np.asarray([best]))[0])
    return best, value
