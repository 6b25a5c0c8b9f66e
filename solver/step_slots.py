"""The active-set loop of the paper family's NLP: torque and rate rows at a few slots, verified densely.

With θ0_fin fixed, b4 is boxed in its exact interval (tangency roots, docs/method.md fact 1), so the
NLP needs no rows for x = cos q2; with θ0_fin free, x has rows at its extremes only
(:class:`XSlots`). What remains are the rows of the torques and rates (the epigraph and the limits),
at slots instead of a fixed time grid (:mod:`solver.slot_rows`): each curve's peak slots on its
largest local maxima, where its rows estimate the peak, and a coarse uniform grid.

The start is the best of :data:`SCAN` points of the b4 box, then of SCAN points around it, ZOOMS times
(the NLP's terms on the placement grid, :class:`BoxMerit`: the steps of one θ0_fin are affine in b4,
so the points are measured at once in array arithmetic), so that the slots start on the maxima of
the scan's best point, near the optimum's. :func:`solve_slots` solves, evaluates
the optimum on the core's dense grid and, if a curve peaks higher than its rows say, moves the peak
slots onto the optimum's maxima and solves again from it (the active-set loop of issue 9: solve on a
few points, verify on the dense grid, add the violated points).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from solver.certificate import certify
from solver.joint_limits import XBand
from solver.nlp import Nlp, Run
from solver.objectives import Criterion, NlpRefs
from solver.pencil import QuarticPencil
from solver.polynomial import QuarticPath
from solver.q1_slots import Q1Pencil, Q1Slots
from solver.segments import PEAK_GRID, QuarticSegment, Segment
from solver.slot_bias import overstated
from solver.slot_rows import PER_CURVE, PLAIN, X_SLOTS, curve_count

__all__ = [
    "DENSE",
    "ROUNDS",
    "SCAN",
    "SLOT_TOL",
    "BoxMerit",
    "Merit",
    "SlotCurves",
    "XSlots",
    "best_point",
    "solve_slots",
    "step_loads",
]

FloatArray = npt.NDArray[np.float64]

#: Points of the b4 box scanned for the start, at each of ZOOMS levels (each SCAN + 1 times finer).
SCAN = 8
ZOOMS = 3
#: Points of the dense grid on which the maxima are found (then refined by parabolas) and the rows
#: verified: the core's grid for peaks (solver.segments.PEAK_GRID).
DENSE = PEAK_GRID
#: A slot set is kept when no curve peaks higher than its rows say by more than this (relative to the
#: largest normalised peak).
SLOT_TOL = 1e-5
#: ... and when its rows say more than its peak by more than this (an estimate from the flank of a peak
#: is conservative: it only biases the optimum, by about as much).
OVER_TOL = 1e-4
#: Solves at most per request (the last optimum is kept if its slots still miss a peak; the planner's
#: dense gate judges its limits and the plan reports its dense peaks).
ROUNDS = 6
#: An x slot set holds while the step's exact extremes of x pass its rows' window by at most this.
X_TOL = 1e-9

_DENSE_T = np.linspace(0.0, 1.0, DENSE)
#: The grid the slots are first placed on (the peak estimates cover the grid's error).
_PLACE_T = np.linspace(0.0, 1.0, 201)
_PLAIN_T = (np.arange(PLAIN) + 0.5) / PLAIN
_COARSE_T = np.linspace(0.0, 1.0, 2 * PER_CURVE + 3)[1:-1]
_X_COARSE = np.linspace(0.0, 1.0, X_SLOTS + 2)[1:-1]

#: Peak slots (curve after curve) and their flags: 1.0 where a slot is on its curve's maximum.
Slots = tuple[FloatArray, FloatArray]
#: The x or q1 slots (normalised ω) and their flags (maxima, then minima).
SlotPair = tuple[FloatArray, FloatArray]


@dataclass(frozen=True)
class SlotCurves:
    """Which curves carry rows, normalised: |τj|/torque_ref_j, and |q̇j|/rate_ref_j when ``rates``."""

    torque_ref: tuple[float, float]
    rate_ref: tuple[float, float]
    rates: bool

    def of(self, segment: Segment, taus: FloatArray) -> FloatArray:
        """The normalised curves (one row each) of ``segment`` at normalised instants ``taus``."""
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            return self.normalised(*step_loads(segment, taus))

    def normalised(
        self, tau1: FloatArray, tau2: FloatArray, d_q1: FloatArray, d_q2: FloatArray
    ) -> FloatArray:
        """The normalised curves (stacked on a new first axis) of the loads τ1, τ2, q̇1, q̇2."""
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            rows = [np.abs(tau1) / self.torque_ref[0], np.abs(tau2) / self.torque_ref[1]]
            if self.rates:
                rows += [np.abs(d_q1) / self.rate_ref[0], np.abs(d_q2) / self.rate_ref[1]]
        return np.asarray(rows, dtype=float)


def step_loads(segment: Segment, taus: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """τ1, τ2, q̇1, q̇2 of ``segment`` at normalised instants ``taus`` (the quartic step's
    :meth:`~solver.segments.QuarticSegment.loads`, else its motion's)."""
    t = np.asarray(taus, dtype=float) * segment.duration
    if isinstance(segment, QuarticSegment):
        return segment.loads(t)
    m = segment.evaluate(t)
    return m.tau1, m.tau2, m.d_q1, m.d_q2


@dataclass(frozen=True)
class XSlots:
    """The x slots of an NLP with θ0_fin free: ``path(z)`` is the step's quartic at the NLP point z,
    ``window`` the band its rows keep x in (the margin inside the joint ranges' band)."""

    path: Callable[[FloatArray], QuarticPath]
    window: XBand

    def at(self, z: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(xis, own) at z: x's interior extremes (normalised ω), owned as maxima or minima (their rows
        are estimates there), then the coarse grid's points farthest from them (plain rows)."""
        path = self.path(z)
        crit = [float(w) for w in path.critical_points()][:X_SLOTS]
        xis = [w / path.h for w in crit]
        cubic = path.x_polynomial()  # x'' = 6 a ω + 2 b
        bends = [6.0 * float(cubic[0]) * w + 2.0 * float(cubic[1]) for w in crit]
        xis = _padded(xis, _X_COARSE, X_SLOTS) if len(xis) < X_SLOTS else xis
        own = np.zeros(2 * X_SLOTS)
        for i, bend in enumerate(bends):
            own[i if bend < 0.0 else X_SLOTS + i] = 1.0
        return np.asarray(xis, dtype=float), own

    def missed(self, z: FloatArray) -> bool:
        """True when the step's exact extremes of x (the certificate) leave the window by > X_TOL."""
        cert = certify(self.path(z), self.window)
        return not (self.window.lo - X_TOL <= cert.x_min and cert.x_max <= self.window.hi + X_TOL)


def _padded(chosen: list[float], grid: FloatArray, n: int) -> list[float]:
    """``chosen`` and then, up to ``n`` instants, the points of ``grid`` farthest from those so far."""
    out = list(chosen)
    points = grid.tolist()
    while len(out) < n:
        gaps = [min([1.0, *(abs(g - c) for c in out)]) for g in points]
        out.append(points[gaps.index(max(gaps))])
    return out


def _refined_maxima(curves: FloatArray, grid: FloatArray = _DENSE_T) -> list[tuple[FloatArray, FloatArray]]:
    """Per curve: its interior local maxima on ``grid`` (uniform, the curves' instants), refined by the
    parabola through each one and its neighbours (instants), with their grid values, largest first
    (none for a curve not finite everywhere)."""
    lo, mid, hi = curves[:, :-2], curves[:, 1:-1], curves[:, 2:]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):  # an unverified step: inf
        rows, cols = np.nonzero((mid >= lo) & (mid > hi))
        denom = (lo - 2.0 * mid + hi)[rows, cols]
        shift = np.where(denom < 0.0, 0.5 * (lo - hi)[rows, cols] / denom, 0.0)
    ts = np.clip(grid[cols + 1] + shift * (grid[1] - grid[0]), 0.0, 1.0)
    values = mid[rows, cols]
    finite = np.all(np.isfinite(curves), axis=1).tolist()
    bounds = np.searchsorted(rows, np.arange(curves.shape[0] + 1)).tolist()  # rows ascend (np.nonzero)
    out = []
    for c in range(curves.shape[0]):
        first, end = (bounds[c], bounds[c + 1]) if finite[c] else (0, 0)
        order = np.argsort(-values[first:end]) + first
        out.append((ts[order], values[order]))
    return out


#: A kept maximum this close (normalised time) to one of the new optimum's follows it.
FOLLOW = 0.02

#: Per curve, the maxima its peak slots hold: (instant, score, current), the score being the largest
#: height relative to the curve's peak seen in any round, current whether it is a maximum of the last
#: iterate (its row an estimate) or one kept from an earlier round (a plain row).
Kept = list[list[tuple[float, float, bool]]]


def _keep(kept: Kept, maxima: list[tuple[FloatArray, FloatArray]], n_curves: int) -> Kept:
    """The maxima the peak slots hold after a round: each curve's new maxima, a kept one within FOLLOW
    following the nearest, then the kept ones no new maximum is near, by score, PER_CURVE in all. A
    maximum that was high in an earlier round keeps a spare slot with a plain row (an estimate there,
    on the flank of a moved peak, could overshoot and bias the optimum): the NLP may have moved away
    from it, and then it is the row that stops the NLP moving back."""
    out: Kept = []
    for c in range(n_curves):
        old = list(kept[c]) if c < len(kept) else []
        ts, vals = maxima[c] if c < len(maxima) else (np.zeros(0), np.zeros(0))
        top = float(vals[0]) if vals.size else 1.0
        current: list[tuple[float, float, bool]] = []
        for t, v in zip(ts.tolist(), vals.tolist(), strict=True):
            score = v / (top or 1.0)
            near = [j for j, item in enumerate(old) if abs(item[0] - t) <= FOLLOW]
            if near:
                j = min(near, key=lambda j: abs(old[j][0] - t))
                score = max(score, old.pop(j)[1])
            current.append((t, score, True))
        current.sort(key=lambda item: -item[1])
        stale = sorted(((t, score, False) for t, score, _ in old), key=lambda item: -item[1])
        out.append((current + stale)[:PER_CURVE])
    return out


def _slots(kept: Kept) -> Slots:
    """The peak slots of the kept maxima (flag 1.0 for a current maximum, 0.0 for a kept one), each
    curve's padded with the coarse grid's points farthest from them (flag 0.0: plain rows)."""
    taus = np.empty(len(kept) * PER_CURVE)
    own = np.zeros(len(kept) * PER_CURVE)
    for c, held in enumerate(kept):
        chosen = [t for t, _, _ in held]
        flags = [1.0 if current else 0.0 for _, _, current in held]
        flags += [0.0] * (PER_CURVE - len(chosen))
        chosen = _padded(chosen, _COARSE_T, PER_CURVE)
        order = np.argsort(chosen)
        taus[c * PER_CURVE : (c + 1) * PER_CURVE] = np.asarray(chosen)[order]
        own[c * PER_CURVE : (c + 1) * PER_CURVE] = np.asarray(flags)[order]
    return taus, own


def _missed(curves: SlotCurves, segment: Segment, rows: FloatArray) -> tuple[bool, list[Any], FloatArray]:
    """(missed, maxima, the curves at the maxima's instants, curve after curve) of ``segment``: missed
    when a curve's peak (on the dense grid or at its refined maxima) is above the largest of its
    ``rows`` (the NLP's values of the squares, curve by curve at every slot) by more than SLOT_TOL of
    the largest peak, or below it by more than OVER_TOL."""
    dense = curves.of(segment, _DENSE_T)
    maxima = _refined_maxima(dense)
    at = curves.of(segment, np.concatenate([t for t, _ in maxima]))
    refs = np.asarray([*curves.torque_ref, *curves.rate_ref])[: dense.shape[0], None]
    said = np.sqrt(np.maximum(rows[: dense.shape[0]], 0.0)) / refs
    if not (np.all(np.isfinite(dense)) and np.all(np.isfinite(at)) and np.all(np.isfinite(said))):
        return True, maxima, at
    top = np.maximum(np.max(dense, axis=1), np.max(at, axis=1, initial=0.0))
    # either way: rows below a peak let the NLP hide it, rows above it (an estimate from a slot on the
    # flank of its peak) bias the optimum; on the optimum's own maxima the estimates are exact
    gap = (top - np.max(said, axis=1)) / (float(np.max(top)) or 1.0)
    return bool(np.any(gap > SLOT_TOL) or np.any(gap < -OVER_TOL)), maxima, at


#: What the scan measures of SCAN points z[0] at once: (objective, largest limit term, curves), the
#: curves normalised (:class:`SlotCurves`) on the placement grid, shaped (curve, point, instant).
Merit = Callable[[FloatArray], tuple[FloatArray, FloatArray, FloatArray]]


class BoxMerit:
    """The scan's measure of the steps of one θ0_fin (:data:`Merit`): ``low`` and ``high`` are the steps at
    z[0] = 0 and 1 (the others lie between them, :class:`~solver.pencil.QuarticPencil`), their loads on
    the placement grid give the NLP's terms (``criterion`` with the numeric ``refs``), the largest over
    the grid; the objective is 0 for the integral objective. ``limits``: (torque limits, rate limits);
    ``q1``: the steps' q1 under a q1 range (its excess joins the limit terms)."""

    def __init__(
        self,
        low: QuarticSegment,
        high: QuarticSegment,
        criterion: Criterion,
        refs: NlpRefs,
        limits: tuple[bool, bool],
        curves: SlotCurves,
        q1: Q1Pencil | None = None,
    ) -> None:
        self.pencil = QuarticPencil(low, (high,), _PLACE_T * low.duration)
        self.criterion, self.refs, self.limits, self.curves = criterion, refs, limits, curves
        self.q1 = q1

    def __call__(self, zs: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """(objective, largest limit term, curves) of the points ``zs`` (their z[0])."""
        with np.errstate(divide="ignore", over="ignore", invalid="ignore"):  # inf where sin q2 = 0
            loads = self.pencil.loads(zs)
            tau, rate = (loads[0] ** 2, loads[1] ** 2), (loads[2] ** 2, loads[3] ** 2)
            peaks = self.criterion.squared_peak_terms(tau, rate, self.refs, self.limits[1])
            rows = self.criterion.squared_limit_terms(tau, rate, self.refs, *self.limits)

            def largest(terms: list[FloatArray], empty: float) -> FloatArray:
                out = np.max(np.asarray(terms), axis=(0, 2)) if terms else np.full(len(zs), empty)
                return np.where(np.isnan(out), np.inf, out)

            viol = largest(rows, -1.0)
            if self.q1 is not None:  # a q1 range: its excess [rad] counts as a limit's
                viol = np.maximum(viol, self.q1.excess(zs))
            return largest(peaks, 0.0), viol, self.curves.normalised(*loads)


def best_point(obj: FloatArray, viol: FloatArray) -> int | None:
    """The index of a scan's best point: the least objective ``obj`` among the points within the limits
    (largest limit term ``viol`` <= 0), else the least violation; None when no point is finite."""
    ok = np.isfinite(obj) & (viol <= 0.0)
    finite = np.isfinite(viol)
    if np.any(ok):
        return int(np.flatnonzero(ok)[np.argmin(obj[ok])])
    if np.any(finite):
        return int(np.flatnonzero(finite)[np.argmin(viol[finite])])
    return None


def _scan(merit: Merit, z: FloatArray, box: tuple[float, float]) -> tuple[float, FloatArray | None]:
    """The best z[0] in ``box`` and its curves: of SCAN points, the least objective among those within
    the limits (else the least violation), then of SCAN points around that one (ZOOMS levels); the
    start's z[0] and None when no point is finite."""
    lo, hi = box
    best, step = float(z[0]), 0.5 * (hi - lo)
    mid = 0.5 * (lo + hi)
    curves = None
    for _zoom in range(ZOOMS):
        zs = np.clip(np.linspace(mid - step, mid + step, SCAN + 2)[1:-1], lo, hi)
        obj, viol, each = merit(zs)
        i = best_point(obj, viol)
        if i is None:
            return best, curves
        best, curves = float(zs[i]), each[:, i, :]
        mid, step = best, 2.0 * step / (SCAN + 1)
    return best, curves


def solve_slots(
    nlp: Nlp,
    run: Run,
    deadline: float | None,
    *,
    start: list[float],
    box: tuple[float, float],
    scan: Merit | None,
    segment: Callable[[FloatArray], Segment],
    curves: SlotCurves | None,
    rows: Callable[[FloatArray, list[float]], Any],
    x_slots: XSlots | None,
    params: Callable[[FloatArray, FloatArray, SlotPair | None, SlotPair | None], list[float]],
    epigraph: Callable[[list[float], list[float]], list[float]],
    bounds: Mapping[str, Any],
    q1_slots: Q1Slots | None = None,
) -> FloatArray:
    """The active-set loop: scan the ``box`` of z[0] (b4) from ``start`` (:func:`_scan`), solve with
    the peak slots of the scan's best point, then while the optimum's curves peak higher than its rows
    say (or x leaves its window between its slots), move the slots onto the optimum's maxima (x's
    extremes; :func:`_keep`) and solve again from it, at most :data:`ROUNDS` solves; with ``x_slots``
    (θ0_fin free) also while a binding row misstates its maximum (:func:`solver.slot_bias.overstated`);
    with ``q1_slots`` (a q1 range) also while q1 leaves its window or a binding q1 row misstates its
    extreme (:meth:`solver.q1_slots.Q1Slots.missed`); without ``curves`` (no torque rows: the integral
    objective without limits) only x and q1 are checked.

    ``segment(z)`` is the step of the NLP point z at the NLP's duration, ``rows(z, p)`` the NLP's
    values of the curves' squares at every slot (:func:`solver.slot_rows.peak_squares`),
    ``params(taus, own, x)`` the parameter vector with the slots ``taus`` (peak slots then the plain
    ones), the peak slots' flags ``own``, the x slots ``x`` (xis, own) when θ0_fin is free and the q1
    slots ``q1`` (q1is, own) under a q1 range.
    Returns the last optimum; ``run`` has the statistics."""
    z = np.asarray(start, dtype=float)
    n_curves = curve_count(curves is not None and curves.rates)

    def kept_at(at: FloatArray) -> Kept:  # the maxima of the curves ``at`` (placement grid)
        return _keep([], _refined_maxima(at, _PLACE_T), n_curves)

    def packed(slots: Slots, x: SlotPair | None, q1: SlotPair | None) -> list[float]:
        return params(np.concatenate((slots[0], _PLAIN_T)), slots[1], x, q1)

    placed = None
    if scan is not None and curves is not None:  # the integral objective: IPOPT from the centre
        z[0], placed = _scan(scan, z, box)
    if curves is None:
        kept: Kept = [[] for _ in range(n_curves)]
    else:
        kept = kept_at(curves.of(segment(z), _PLACE_T) if placed is None else placed)
    x_at = None if x_slots is None else x_slots.at(z)
    q1_at = None if q1_slots is None else q1_slots.at(z)
    for _round in range(ROUNDS):
        slots = _slots(kept)
        p = packed(slots, x_at, q1_at)
        with nlp.lock:
            solve = run.add(nlp.solve(deadline, x0=epigraph(z.tolist(), p), p=p, **bounds))
        z = solve.x
        if not solve.converged:
            break
        x_missed = x_slots is not None and x_slots.missed(z)
        if x_slots is not None and x_missed:
            x_at = x_slots.at(z)
        q1_missed = q1_slots is not None and q1_at is not None and q1_slots.missed(z, q1_at)
        if q1_slots is not None and q1_missed:
            q1_at = q1_slots.at(z)
        missed = False
        if curves is not None:
            said = np.asarray(rows(z, p), dtype=float)
            missed, maxima, at = _missed(curves, segment(z), said)
            if not missed and x_slots is not None:  # θ0_fin free: a binding row above its maximum
                refs = np.asarray([*curves.torque_ref, *curves.rate_ref])
                missed = overstated(refs, said, slots, maxima, at)
            if missed:
                kept = _keep(kept, maxima, n_curves)
        if not (missed or x_missed or q1_missed):
            break
    return z
