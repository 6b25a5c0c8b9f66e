"""The start of the active-set NLP when θ0_fin is free in a window: a 2-D scan of (b4, θ0_fin).

x = cos q2 is affine in (b4, θ0_fin) at every ω (docs/method.md fact 1), so the steps that keep x in
the band make a convex polygon, and at each θ0_fin its b4 are an interval, here found from the affine
rows on a grid of ω (a few numpy operations, not the exact tangency roots). The scan maps the polygon
onto the unit square (θ0_fin across the window, b4 as the fraction of its interval at that θ0_fin),
evaluates the NLP's own terms (the criterion's peak and limit terms, from the curves' squared peaks on
a time grid, each refined by the parabola through its largest node) at a grid of points at once, and
zooms onto the best one, level after level (:data:`LEVELS`). The window's optimum lies on an end of
it in 60 of the 102 bench requests (bench/plan_latency.py's window row), so the lines are clipped to
the window, not kept inside it: the first level has both ends, and an end stays a line while the best
point lies on it.

The NLP then starts there with its slots on that point's maxima, which are near the optimum's, so
that one solve usually suffices (:func:`solver.step_slots.solve_slots`).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from solver.bounds import Interval
from solver.joint_limits import XBand
from solver.objectives import Criterion, NlpRefs
from solver.pencil import QuarticPencil
from solver.problem import AttitudeWindow
from solver.q1_slots import Q1Pencil
from solver.result import PlanStatus
from solver.segments import QuarticSegment
from solver.single_step import SingleStepProblem
from solver.step_range import SingleStepRange
from solver.step_slots import best_point
from solver.theta_range import EndKind, theta0_range_ends

__all__ = ["LEVELS", "WindowScan", "window_map", "window_start"]

FloatArray = npt.NDArray[np.float64]

#: Per level: θ0_fin lines, b4 fractions and instants of the time grid (each level zooms onto the
#: best point so far; the later ones rank close points, on a finer grid).
LEVELS = ((9, 9, 31), (9, 9, 31), (9, 9, 41), (9, 9, 61))
#: Points of ω on which the b4 interval of each θ0_fin line is found (x affine there).
OMEGA_GRID = 81
#: The fractions of the b4 interval stay this far from its ends (the grid's interval is approximate).
EDGE = 1e-3

_OMEGA_T = np.linspace(0.0, 1.0, OMEGA_GRID)[1:-1]


@dataclass(frozen=True)
class WindowScan:
    """What the scan evaluates: the NLP's ``criterion`` with its references ``refs`` (limits already
    tightened), which limits have rows, and the duration [s] the NLP is solved at."""

    criterion: Criterion
    refs: NlpRefs
    torque_limits: bool
    rate_limits: bool
    duration: float
    q1_window: tuple[float, float] | None = None  # a q1 range's rows: their excess joins the limits


class _Intervals:
    """The b4 interval at any θ0_fin from x = A b4 + B θ0_fin + C in ``band`` at the ω grid's nodes
    (where A is not ~0: the ends of the segment, where x is fixed, bound nothing)."""

    def __init__(self, problem: SingleStepProblem, band: XBand) -> None:
        a, b, c = problem.x_affine(problem.h * _OMEGA_T)
        use = np.abs(a) > 1e-12 * (float(np.max(np.abs(a))) or 1.0)
        a, b, c = a[use], b[use], c[use]
        rising = a > 0.0
        # b4 >= (x_lo − B θ − C)/A where A > 0, (x_hi − B θ − C)/A where A < 0; <= the other one
        self.inv = 1.0 / a
        self.b, self.c = b, c
        self.low_x = np.where(rising, band.lo, band.hi)
        self.high_x = np.where(rising, band.hi, band.lo)

    def at(self, thetas: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(lo, hi) of b4 at each θ0_fin of ``thetas`` (empty where lo > hi)."""
        rest = thetas[:, None] * self.b + self.c
        lower = (self.low_x - rest) * self.inv
        upper = (self.high_x - rest) * self.inv
        return lower.max(axis=1, initial=-np.inf), upper.min(axis=1, initial=np.inf)


class _Curves:
    """The steps of many points (b4, θ0_fin) at once on a time grid (a
    :class:`~solver.pencil.QuarticPencil` from (0, 0) towards (1, 0) and (0, 1)), and the NLP's
    terms from their curves' squares."""

    def __init__(self, pencil: QuarticPencil, scan: WindowScan, instants: int, q1: Q1Pencil | None) -> None:
        self.pencil, self.scan, self.q1 = pencil, scan, q1
        self.times = np.linspace(0.0, 1.0, instants) if not scan.criterion.epigraph else np.zeros(0)

    def terms(self, weights: FloatArray) -> tuple[FloatArray, FloatArray]:
        """(objective, largest limit term) of the points (b4, θ0_fin) of ``weights`` (a row each), as the
        NLP's merit states them, from the curves' squares on the time grid (peak squares refined by a
        parabola at the largest node; ∫(τ1² + τ2²) dt by the trapezoid rule for an integral criterion)."""
        scan = self.scan
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            curves = np.stack(
                self.pencil.loads(weights) if scan.rate_limits else self.pencil.torques(weights)
            )
            squares = curves * curves
            peaks = list(_peak(squares))
            tau, rates = peaks[:2], peaks[2:] if scan.rate_limits else [peaks[0] * 0.0] * 2
            crit, refs = scan.criterion, scan.refs
            if crit.epigraph:
                obj = _largest(crit.squared_peak_terms(tau, rates, refs, scan.rate_limits))
            else:
                obj = scan.duration * np.trapezoid(squares[0] + squares[1], self.times, axis=1)
            limit = crit.squared_limit_terms(tau, rates, refs, scan.torque_limits, scan.rate_limits)
            viol = _largest(limit) if limit else np.full(weights.shape[0], -1.0)
            if self.q1 is not None:
                viol = np.maximum(viol, self.q1.excess(weights))
        return np.asarray(obj, dtype=float), np.asarray(viol, dtype=float)


def _largest(terms: list[FloatArray]) -> FloatArray:
    """The elementwise largest of ``terms`` (NaN where any is NaN, as ``np.max`` over them)."""
    out = terms[0]
    for term in terms[1:]:
        out = np.maximum(out, term)
    return out


def _peak(sq: FloatArray) -> FloatArray:
    """Per curve and point (the first two axes), the largest value over the instants (the last axis),
    raised to the vertex of the parabola through it and its neighbours."""
    n = sq.shape[-1]
    flat = sq.reshape(-1)
    first = np.arange(0, flat.size, n)
    i = sq.reshape(-1, n).argmax(axis=1)
    near = first + i.clip(1, n - 2)
    lo, mid, hi = flat[near - 1], flat[near], flat[near + 1]
    bend = np.maximum(2.0 * mid - lo - hi, 1e-300)
    rise = np.minimum((hi - lo) ** 2 / (8.0 * bend), mid)
    top = np.maximum(flat[first + i], mid + rise)
    return np.asarray(top.reshape(sq.shape[:-1]), dtype=float)


def _spaced(lo: float, hi: float, n: int) -> FloatArray:
    """``np.linspace(lo, hi, n)`` to the last bit (lo + i·(hi − lo)/(n − 1), the last one hi), without
    its per-call overhead."""
    out = np.arange(n, dtype=float) * ((hi - lo) / (n - 1)) + lo
    out[-1] = hi
    return out


def _level_points(
    intervals: _Intervals, ts: FloatArray, fs: FloatArray
) -> tuple[FloatArray, FloatArray] | None:
    """The lines of ``ts`` that have a b4 interval, and the points (b4, θ0_fin) of a level on them (a
    row each, line after line, each line at the fractions ``fs`` of its interval); None when no line
    has one."""
    lo, hi = intervals.at(ts)
    ok_line = np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
    if not ok_line.all():
        if not ok_line.any():
            return None
        ts, lo, hi = ts[ok_line], lo[ok_line], hi[ok_line]
    points = np.empty((ts.size, fs.size, 2))
    points[:, :, 0] = lo[:, None] + fs * (hi - lo)[:, None]
    points[:, :, 1] = ts[:, None]
    return ts, points.reshape(-1, 2)


def window_start(
    problem: SingleStepProblem, thetas: tuple[float, float], band: XBand, scan: WindowScan
) -> tuple[float, float] | None:
    """The best (b4, θ0_fin) of the scan over θ0_fin in ``thetas`` and b4 keeping x in ``band`` (on the
    ω grid): the least objective among the points within the limits, else the least violation; None
    when no θ0_fin line has a b4 interval."""
    t_lo, t_hi = thetas
    intervals = _Intervals(problem, band)
    corners = [
        problem.segment(b4, theta, scan.duration) for b4, theta in ((0.0, 0.0), (1.0, 0.0), (0.0, 1.0))
    ]
    if not all(isinstance(seg, QuarticSegment) for seg in corners):
        return None  # the locked step of a degenerate problem: nothing to scan
    base, *directions = (seg for seg in corners if isinstance(seg, QuarticSegment))
    q1 = None
    if scan.q1_window is not None:
        q1 = Q1Pencil(problem.k, problem.sigma, base.path, [d.path for d in directions], scan.q1_window)
    sizes = sorted({level[2] for level in LEVELS})
    # one pencil on every level's time grid, each level's the columns of its grid
    pencil = QuarticPencil(base, directions, np.concatenate([_spaced(0.0, scan.duration, n) for n in sizes]))
    ends = itertools.accumulate(sizes, initial=0)
    curves = {
        n: _Curves(pencil.part(slice(a, a + n)), scan, n, q1) for n, a in zip(sizes, ends, strict=False)
    }
    best: tuple[float, float, float] | None = None  # (θ0_fin, fraction, b4)
    t_step, f_step = 0.5 * (t_hi - t_lo), 0.5
    t_mid, f_mid = 0.5 * (t_lo + t_hi), 0.5
    for n_theta, n_frac, instants in LEVELS:
        # the lines clipped to the window (the ends may repeat: each once) and the interior fractions
        ts = np.minimum(np.maximum(_spaced(t_mid - t_step, t_mid + t_step, n_theta), t_lo), t_hi)
        ts = ts[np.concatenate(([True], ts[1:] != ts[:-1]))]
        fs = _spaced(f_mid - f_step, f_mid + f_step, n_frac + 2)[1:-1]
        fs = np.minimum(np.maximum(fs, EDGE), 1.0 - EDGE)
        level = _level_points(intervals, ts, fs)
        if level is None:
            if best is None:
                return None
            break
        ts, points = level
        j = best_point(*curves[instants].terms(points))
        if j is None:
            break
        best = (float(ts[j // fs.size]), float(fs[j % fs.size]), float(points[j, 0]))
        t_mid, f_mid = best[0], best[1]
        t_step, f_step = 2.0 * t_step / (n_theta - 1), 2.0 * f_step / (n_frac + 1)
    if best is None:
        return None
    return best[2], best[0]


def window_map(problem: SingleStepProblem, window: AttitudeWindow) -> SingleStepRange | None:
    """The feasibility map of a plan with θ0_fin in ``window``, without the LP: the exact θ0_fin range
    in closed form (the strip of docs/method.md fact 9, both ends confirmed by the exact certificate),
    clipped to the window, and a centre inside the polygon (the middle of that range, and there the
    middle of the b4 interval of the ω grid), the NLP's start should the scan find none. None, for the
    LP's map to answer, when the step is singular or degenerate, an end is not the strip's or the
    window's, or the window misses the range."""
    if not problem.structure().ok or problem.degenerate or problem.singular_start or problem.singular_end:
        return None
    ends = theta0_range_ends(problem, Interval(0.0, 0.0), Interval(window.lo, window.hi))
    if any(end.kind not in (EndKind.STRIP, EndKind.WINDOW) for end in ends):
        return None
    t_range = Interval(ends[0].theta0_final, ends[1].theta0_final)
    if not (math.isfinite(t_range.lo) and math.isfinite(t_range.hi) and t_range.lo <= t_range.hi):
        return None
    middle = 0.5 * (t_range.lo + t_range.hi)
    lo, hi = (float(v[0]) for v in _Intervals(problem, problem.band).at(np.asarray([middle])))
    if not (math.isfinite(lo) and math.isfinite(hi) and hi > lo):
        return None
    return SingleStepRange(True, PlanStatus.OK, "", t_range, None, (0.5 * (lo + hi), middle))
