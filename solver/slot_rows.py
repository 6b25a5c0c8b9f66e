"""The rows of the active-set NLPs (:mod:`solver.step_slots`) in CasADi: the curves' peaks at slots.

Each curve (τ1, τ2, and q̇1, q̇2 when rates carry rows) has :data:`PER_CURVE` peak slots, placed on
its largest local maxima; :data:`PLAIN` slots on a uniform grid follow. At its own peak slots a
curve's row is the vertex of the parabola through its square at the slot and :data:`SPAN` either side,
when it opens downwards: the peak near the slot, not the value at the slot, so that the NLP cannot
lower its rows by moving a peak off its slot (exact for a parabola, third-order otherwise; docs/method.md
fact 10). Everywhere
else a row is the plain value, a lower bound of the peak (an estimate far from its peak could
overshoot it). x = cos q2 has rows of the same kind at :data:`X_SLOTS` slots of normalised ω when
θ0_fin is free, and so has q1 = θ1 − θ0 at :data:`Q1_SLOTS` slots under a q1 range.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import casadi as ca

__all__ = [
    "CURVES",
    "PER_CURVE",
    "PLAIN",
    "Q1_SLOTS",
    "REACH",
    "SPAN",
    "X_SLOTS",
    "curve_count",
    "peak_squares",
    "slot_count",
    "x_extremes",
]

#: The curves: τ1, τ2, q̇1, q̇2.
CURVES = 4
#: Peak slots per curve, and plain (uniform) slots after them.
PER_CURVE = 4
PLAIN = 6
#: Slots of normalised ω for the rows of x = cos q2 when θ0_fin is free. x is a cubic in ω: one
#: interior maximum and one minimum at most, each on a slot it owns (bench/plan_latency.py's window
#: row: 2 slots instead of 6 leave the iterations as they are and take ~15% off each one).
X_SLOTS = 2
#: Slots of normalised ω for the rows of the shoulder angle q1 = θ1 − θ0 (a q1 range; solver.q1_slots):
#: its interior extremes, each on a slot it owns (the bench's requests have at most one).
Q1_SLOTS = 2
#: Half-width of the parabola a peak slot fits (normalised time), and the farthest its vertex counts
#: (saturated smoothly beyond).
SPAN = 2e-3
REACH = 0.04


def curve_count(rates: bool) -> int:
    """The curves with peak slots: τ1, τ2, and q̇1, q̇2 when ``rates``."""
    return CURVES if rates else 2


def slot_count(rates: bool) -> int:
    """The slots of an NLP (its ``taus``): the peak slots, curve after curve, then PLAIN."""
    return curve_count(rates) * PER_CURVE + PLAIN


def _vertex(
    f_lo: Any, f: Any, f_hi: Any, own: Any, scale: Any, fmax: Callable[[Any, Any], Any] = ca.fmax
) -> Any:
    """f at a slot, plus, where ``own``, the rise to the vertex of the parabola through
    (f_lo, f, f_hi) at −SPAN, 0, SPAN when it opens downwards: ½ a d² with a = −f'' (else 0) and
    d = f'/a, saturated smoothly at REACH: d (1 + (d/REACH)⁸)^(−1/8), d itself to 2e-6 for |d| <= REACH/4
    (``scale``: the size of f, which keeps d finite as a → 0; ``fmax``: np.maximum for numpy arrays)."""
    slope = (f_hi - f_lo) / (2.0 * SPAN)
    bend = fmax(-(f_hi - 2.0 * f + f_lo) / SPAN**2, 0.0)
    offset = slope * bend / (bend * bend + (1e-3 * scale) ** 2 + 1e-300)
    reach = offset / (1.0 + (offset / REACH) ** 8) ** 0.125  # d itself up to about REACH / 2
    return f + own * 0.5 * bend * reach * reach


def peak_squares(signals: Callable[[Any], Sequence[Any]], taus: Any, own: Any, rates: bool) -> list[Any]:
    """The squares of ``signals(nodes)`` (τ1, τ2, q̇1, q̇2 at normalised instants) at the slots
    ``taus`` (:func:`slot_count`), each curve's estimated at its peak on its own peak slots where
    ``own`` (a flag per peak slot: a slot padded onto the uniform grid has a plain row)."""
    n_peak = curve_count(rates) * PER_CURVE
    peak_t = taus[:n_peak]
    mids, lows, highs = signals(taus), signals(peak_t - SPAN), signals(peak_t + SPAN)
    out = []
    for c in range(CURVES):
        f = mids[c] * mids[c]
        if c < curve_count(rates):
            a, b = c * PER_CURVE, (c + 1) * PER_CURVE
            est = _vertex(lows[c][a:b] ** 2, f[a:b], highs[c][a:b] ** 2, own[a:b], f[a:b])
            f = ca.vertcat(f[:a], est, f[b:])
        out.append(f)
    return out


def x_extremes(
    x: Callable[[Any], Any], xis: Any, own: Any, n: int = X_SLOTS, fmax: Callable[[Any, Any], Any] = ca.fmax
) -> tuple[Any, Any]:
    """x = cos q2 (or any smooth function of normalised ω: q1 with ``n`` = Q1_SLOTS) at the ``n`` slots
    ``xis`` (normalised ω), estimated at its maxima and at its minima near the slots it owns (``own``:
    ``n`` flags for maxima, then ``n`` for minima); elsewhere x itself. Returns (highs, lows); CasADi,
    or numpy with ``fmax`` np.maximum."""
    low, mid, high = x(xis - SPAN), x(xis), x(xis + SPAN)
    top = _vertex(low, mid, high, own[:n], 1.0, fmax)
    bottom = -_vertex(-low, -mid, -high, own[n:], 1.0, fmax)
    return top, bottom
