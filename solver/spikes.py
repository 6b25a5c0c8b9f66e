"""Peaks a uniform grid misses: the spikes of torque and rate where a step's elbow passes near (not
through) 0 or π, and the torques' jumps between a collocation step's intervals.

Where q2 comes within a small distance of 0 or π (1 − |cos q2| = δ, allowed: the certificate keeps
|x| < 1), q2's rate and acceleration, hence the torques, spike over a time of about √δ (inside a step)
or δ^(1/3) (at an end) of the step's duration: for δ ≤ 1e-6, narrower than the spacing of
:data:`~solver.segments.PEAK_GRID`. :func:`near_singular_peaks` samples geometrically about each such
instant; a sample that exceeds the grid's peak by more than rounding replaces it, so plans away from
q2 = 0, π keep their peaks to the last bit.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
from scipy.optimize import minimize_scalar

from solver.motion import Motion
from solver.segments import PEAK_GRID, Segment, SegmentKind, peak_of

__all__ = ["OFFSETS", "PEAK_FIELDS", "near_singular_peaks"]

FloatArray = npt.NDArray[np.float64]

#: Offsets, as fractions of a step's duration, from a near-singular instant at which peaks are sampled
#: (on both sides): from below any spike's width to four spacings of the uniform grid.
OFFSETS = np.geomspace(1e-12, 4.0 / (PEAK_GRID - 1), 161)
#: |sin q2| below which an end or the interior's closest approach is scanned (q2 = 0.1 rad: the spike
#: spans 20 and more spacings of the uniform grid, which resolves it).
NEAR_SINGULAR_SIN = 0.1
#: An extra sample within this factor of the grid's peak is that peak (rounding).
SAME_PEAK = 1.0 + 1e-9
#: The samples whose peaks :meth:`~solver.segments.Trajectory.peaks` reports, in its order.
PEAK_FIELDS = ("tau1", "tau2", "d_q1", "d_q2")
#: A local maximum of the uniform grid within this fraction of the peak is resampled between its
#: neighbours at :data:`LOBE_SAMPLES` instants: the parabola through three samples misses the top of a
#: narrow or lopsided lobe by up to 2e-6 relative (a min_time (5, 1) plan broke its torque limit so).
LOBE_WINDOW = 1e-4
LOBE_SAMPLES = 33
#: At most this many lobes per field are resampled (the highest).
LOBE_COUNT = 8


def near_singular_peaks(
    seg: Segment, grid: Motion, peaks: list[float], lobes: Sequence[tuple[npt.NDArray[np.intp], FloatArray]]
) -> list[float]:
    """``peaks`` (|τ1|, |τ2|, |q̇1|, |q̇2| of ``seg`` on its uniform ``grid``) raised to any larger spike
    next to an end or to the interior instant nearest q2 = 0 or π, when |sin q2| there is below
    :data:`NEAR_SINGULAR_SIN`; and to the one-sided limits of a collocation step's torques at its
    intervals' boundaries. Steps whose q2 does not follow θ1 (elbow, locked elbow) have no such spike.
    First, the grid's highest lobes are resampled finely (:func:`_lobe_tops`; ``lobes``: each field's
    :func:`~solver.segments.lobe_tops` on the grid)."""
    peaks = _lobe_tops(seg, grid, peaks, lobes)
    if hasattr(seg, "break_instants"):  # a collocation step's torques jump between intervals
        at = seg.evaluate(seg.break_instants())
        jumps = [float(np.max(np.abs(getattr(at, f)))) for f in PEAK_FIELDS]
        peaks = [jump if jump > v * SAME_PEAK else v for v, jump in zip(peaks, jumps, strict=True)]
    if seg.kind in (SegmentKind.ELBOW, SegmentKind.LOCKED_ELBOW):
        return peaks
    d = seg.duration
    sides: list[np.ndarray] = []
    if min(abs(math.sin(seg.q2_start)), abs(math.sin(seg.q2_end))) < NEAR_SINGULAR_SIN:
        sides += [OFFSETS * d, d - OFFSETS * d]
    sin_q2 = np.abs(np.sin(grid.q2[1:-1]))
    if sin_q2.size and float(np.min(sin_q2)) < NEAR_SINGULAR_SIN:
        j = int(np.argmin(sin_q2)) + 1
        centre = _closest_approach(seg, float(grid.t[j - 1]), float(grid.t[j + 1]))
        sides += [np.clip(centre - OFFSETS * d, 0.0, d), np.clip(centre + OFFSETS * d, 0.0, d)]
    for side in sides:
        peaks = _scan(seg, side, peaks)
    return peaks


def _closest_approach(seg: Segment, lo: float, hi: float) -> float:
    """The instant in [lo, hi] where |sin q2| is least (q2 nearest 0 or π) [s]."""
    found = minimize_scalar(
        lambda t: abs(math.sin(float(seg.evaluate(np.array([t])).q2[0]))),
        bounds=(lo, hi),
        method="bounded",
        options={"xatol": 1e-14 * max(seg.duration, 1e-300)},
    )
    return float(found.x)


def _scan(seg: Segment, t: np.ndarray, peaks: list[float]) -> list[float]:
    """``peaks`` raised to the largest sample at the instants ``t`` (ordered away from a centre) that
    exceeds them, refined between its neighbours."""
    m = seg.evaluate(t)
    n = t.size
    out = list(peaks)
    for k, name in enumerate(PEAK_FIELDS):
        a = np.abs(getattr(m, name))
        j = int(np.argmax(a))
        if not a[j] > out[k] * SAME_PEAK:
            continue
        lo, hi = sorted((float(t[max(j - 1, 0)]), float(t[min(j + 1, n - 1)])))
        fine = getattr(seg.evaluate(np.linspace(lo, hi, 65)), name)
        out[k] = max(float(a[j]), peak_of(fine))
    return out


def _lobe_tops(
    seg: Segment, grid: Motion, peaks: list[float], lobes: Sequence[tuple[npt.NDArray[np.intp], FloatArray]]
) -> list[float]:
    """``peaks`` raised to the tops of the grid's highest lobes: each interior local maximum whose
    parabola's top is within :data:`LOBE_WINDOW` of its field's peak is resampled between its neighbours
    (one evaluation for all)."""
    t = np.asarray(grid.t, dtype=float)
    windows: list[np.ndarray] = []
    owners: list[int] = []
    for k, (idx, vertex) in enumerate(lobes):
        keep = vertex >= peaks[k] * (1.0 - LOBE_WINDOW)
        i_kept, v_kept = idx[keep], vertex[keep]
        for i in i_kept[np.argsort(v_kept)[::-1][:LOBE_COUNT]]:
            windows.append(np.linspace(t[i - 1], t[i + 1], LOBE_SAMPLES))
            owners.append(k)
    if not windows:
        return peaks
    m = seg.evaluate(np.concatenate(windows))
    out = list(peaks)
    for w, k in enumerate(owners):
        fine = getattr(m, PEAK_FIELDS[k])[w * LOBE_SAMPLES : (w + 1) * LOBE_SAMPLES]
        out[k] = max(out[k], peak_of(fine))
    return out
