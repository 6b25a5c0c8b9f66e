"""The check that a binding peak row of the active-set NLP does not overstate its maximum.

A peak slot's row estimates its curve's peak by the vertex of a parabola (:mod:`solver.slot_rows`),
exact when the slot sits on the maximum and off by about f'''·d³/6 at a distance d from it. An
estimate above its maximum is harmless unless its row binds: then the NLP holds the objective up
against a peak that is not there (a secondary maximum taken for as high as the main one), and its
optimum is biased by the overstatement. The dense check of :mod:`solver.step_slots` compares each
curve's largest row with its peak only; this one compares every binding row on a current maximum
with the largest maximum of its curve near the slot (refined: the core's dense maxima, parabola
shifted, evaluated at their instants).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from solver.slot_rows import PER_CURVE, REACH

__all__ = ["BIAS_TOL", "BIND", "overstated"]

FloatArray = npt.NDArray[np.float64]

#: A row binds when it lies within this (relative) of the largest row of its kind (torques, rates).
BIND = 1e-3
#: A binding row may overstate its maximum by this much (relative to the largest row of its kind).
BIAS_TOL = 1e-6


def overstated(
    refs: FloatArray,
    rows: FloatArray,
    slots: tuple[FloatArray, FloatArray],
    maxima: list[tuple[FloatArray, FloatArray]],
    values: FloatArray,
) -> bool:
    """True when a binding row at a current peak slot says more than its curve's maximum near the
    slot by more than BIAS_TOL. ``refs`` are the curves' references (one per curve), ``rows`` the
    NLP's squares at every slot (a row per curve), ``slots`` the peak slots and their flags (curve
    after curve), ``maxima`` each curve's refined maxima of the optimum (instants, dense values) and
    ``values`` the normalised curves (a row each) at all those instants, curve after curve."""
    taus, own = slots
    n = len(maxima)
    said = np.sqrt(np.maximum(rows[:n], 0.0)) / refs[:n, None]
    ts = [t for t, _ in maxima]
    groups = [range(min(2, n)), range(2, n)]
    start = 0
    for c in range(n):
        top = max(float(np.max(said[g, : n * PER_CURVE])) for g in groups if c in g)
        here = slice(c * PER_CURVE, (c + 1) * PER_CURVE)
        near_t = ts[c]
        near_v = values[c, start : start + near_t.size]
        start += near_t.size
        for j in np.flatnonzero(own[here] > 0.5):
            row = float(said[c, c * PER_CURVE + j])
            if row < (1.0 - BIND) * top:
                continue
            close = np.abs(near_t - taus[c * PER_CURVE + j]) <= REACH
            local = float(np.max(near_v[close])) if np.any(close) else -np.inf
            if abs(row - local) > BIAS_TOL * top:
                return True
    return False
