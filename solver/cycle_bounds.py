"""How far cycles turn the base: the largest rotation per cycle and the least number of cycles.

Along any path in (θ1, q2), dθ0 = f1(cos q2) dθ1 + f2(cos q2) dq2 (the momentum equation), and the
f2 part is exact: it adds the path-independent Δθ02 (docs/method.md fact 3). Write f1(c) = f̄ − h·ĉ with
f̄ the mid-value and h the half-width of f1 over the cosines c ∈ [c_min, c_max] the elbow range allows
(ĉ ∈ [−1, 1] rescales c). Then for any path whose θ1 travels a total |dθ1|-length L,

    E := Δθ0 − Δθ02 − f̄ Δθ1 = −h ∫ ĉ dθ1,  so  |E| <= h L.

A manoeuvre of n cycles reverses θ1 at most 2n times, so θ1 moves in at most 2n + 1 monotonic pieces;
with each piece at most S = ``max_sweep`` long and |Δθ1| <= S, the travel is at most 2nS + |Δθ1|, hence
|E| <= h (2nS + |Δθ1|). Rectangle cycles (sweep by S at c_min, back by S at c_max, joined by elbow-only
steps) attain it, each turning the base by g·S = 2hS, and the final three-step manoeuvre covers the
remaining h|Δθ1| exactly. So the least number of cycles is the least n with |E| <= h(2nS + |Δθ1|):
``least_cycles``. For the Table 1 system, q2 in [0, π] and S = 90°, g·S = 4 α3/α0 · π/2 ≈ 72°.

Joint ranges are parameters (:class:`CycleRange`): without limits q2 spans [0, π] on the positive elbow
branch and [−π, 0] on the negative one; with a q2 range and a keep-out disc (docs/method.md fact 8,
:meth:`CycleRange.for_limits`) it spans the range, cut to |q2| <= acos of the disc's least x, so the
rectangles run at the x band's ends: (2 α3/α0)(x_hi − x_lo)·S per cycle, and more cycles are needed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum

from solver.errors import InputError
from solver.joint_limits import keep_out_x
from solver.kinematics import JointConfig
from solver.model import System
from solver.problem import Limits

__all__ = [
    "Attitude",
    "CycleCapacity",
    "CycleRange",
    "CycleReport",
    "check_max_sweep",
    "cycle_capacity",
    "cycle_report",
    "least_cycles",
    "orientation_targets",
    "window_target",
]

#: Counts beyond this are not computed (least_cycles answers None).
MAX_COUNT = 1e15
#: Equivalent goal attitudes (θ0 + 2πm) within the tight bounds that attitude orientation tries at most,
#: nearest the bounds' middle first: a base that barely resists its arm (f1 ~ 1e16) has ~1e15 of them.
MAX_EQUIVALENTS = 64
#: Relative slack [rad per rad] in the cycle count, so that a request on a bound needs no extra cycle.
COUNT_TOL = 1e-9


class Attitude(Enum):
    """What the goal's θ0 means: ``angle`` (that angle exactly) or ``orientation`` (any θ0 + 2πm)."""

    ANGLE = "angle"
    ORIENTATION = "orientation"


def check_max_sweep(value: float) -> float:
    """``value`` [rad] if it is a finite number in (0, 2π]; else :class:`InputError`."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError("max_sweep", value, "must be a finite number")
    if not 0.0 < value <= 2.0 * math.pi + 1e-12:
        raise InputError("max_sweep", value, "must be > 0 and at most 2π rad (360°)")
    return float(value)


@dataclass(frozen=True)
class CycleRange:
    """The joint ranges cycles may use: q2 in [``q2_lo``, ``q2_hi``] [rad] and sweeps of θ1 of at most
    ``max_sweep`` [rad] per step."""

    q2_lo: float
    q2_hi: float
    max_sweep: float = math.pi

    def __post_init__(self) -> None:
        check_max_sweep(self.max_sweep)
        if not (-math.pi <= self.q2_lo <= self.q2_hi <= math.pi) or self.q2_lo * self.q2_hi < 0.0:
            raise InputError("q2_range", (self.q2_lo, self.q2_hi), "must lie within one elbow branch")

    @classmethod
    def for_branch(cls, sigma: int, max_sweep: float = math.pi) -> CycleRange:
        """[0, π] for the positive elbow branch (σ = +1), [−π, 0] for the negative one."""
        return cls(0.0, math.pi, max_sweep) if sigma >= 0 else cls(-math.pi, 0.0, max_sweep)

    @classmethod
    def for_start(cls, start: JointConfig, max_sweep: float = math.pi) -> CycleRange:
        """The range of the start's elbow branch (the sign of q2 decides; q2 = 0 counts as positive)."""
        return cls.for_branch(1 if start.q2 >= 0.0 else -1, max_sweep)

    @classmethod
    def for_limits(
        cls, system: System, start: JointConfig, limits: Limits, max_sweep: float = math.pi
    ) -> CycleRange:
        """The range cycles may use under ``limits``: the q2 range if given (its branch; validated to hold
        the start), else the start's branch, with |q2| cut to acos of the keep-out disc's least x
        (:func:`solver.joint_limits.keep_out_x`) so that the end effector stays out of the disc."""
        if limits.q2 is not None:
            lo, hi = limits.q2
            sigma = 1 if lo >= 0.0 else -1
        else:
            base = cls.for_start(start, max_sweep)
            lo, hi, sigma = base.q2_lo, base.q2_hi, (1 if base.q2_hi > 0.0 else -1)
        if limits.keep_out_radius is not None:
            least = keep_out_x(system, limits.keep_out_radius)
            if least > -1.0:
                cap = math.acos(min(1.0, least))
                lo, hi = (lo, min(hi, cap)) if sigma > 0 else (max(lo, -cap), hi)
        return cls(lo, max(lo, hi), max_sweep)

    @property
    def q2_cos_max(self) -> float:
        """The q2 in range where cos q2 is largest (the arm most stretched)."""
        if self.q2_lo <= 0.0 <= self.q2_hi:
            return 0.0
        return min((self.q2_lo, self.q2_hi), key=abs)

    @property
    def q2_cos_min(self) -> float:
        """The q2 in range where cos q2 is smallest (the arm most folded)."""
        return max((self.q2_lo, self.q2_hi), key=abs)

    @property
    def cos_range(self) -> tuple[float, float]:
        """(c_min, c_max): the cosines of q2 the range allows."""
        return math.cos(self.q2_cos_min), math.cos(self.q2_cos_max)


@dataclass(frozen=True)
class CycleCapacity:
    """What cycles do for one system and range: f1's mid-value ``f1_mid`` and half-width ``half_width``
    over the range, the base rotation ``gain`` per radian of a cycle's sweep (2·half_width) and the largest
    rotation of one cycle, ``per_cycle`` = gain·max_sweep [rad]."""

    f1_mid: float
    half_width: float
    gain: float
    per_cycle: float
    max_sweep: float

    def excess(self, delta_theta0: float, delta_theta02: float, delta_theta1: float) -> float:
        """E = Δθ0 − Δθ02 − f̄ Δθ1: the part of the rotation that depends on the path [rad]."""
        return delta_theta0 - delta_theta02 - self.f1_mid * delta_theta1


def cycle_capacity(system: System, rng: CycleRange) -> CycleCapacity:
    """The :class:`CycleCapacity` of ``system`` within ``rng``."""
    k = system.coefficients
    c_min, c_max = rng.cos_range
    hi, lo = k.f1(c_min), k.f1(c_max)  # f1 decreases with cos q2
    half = 0.5 * (hi - lo)
    return CycleCapacity(0.5 * (hi + lo), half, 2.0 * half, 2.0 * half * rng.max_sweep, rng.max_sweep)


def least_cycles(cap: CycleCapacity, excess: float, delta_theta1: float) -> int | None:
    """The least number of cycles that reaches the path-dependent rotation ``excess`` (module docstring);
    0 within the tight bounds. None when no count does: |Δθ1| exceeds ``max_sweep`` (the final approach
    would break the cap) or the range allows no cycle (gain 0) and ``excess`` lies beyond the bounds; also
    None beyond :data:`MAX_COUNT` cycles (a vanishing rotation per cycle)."""
    if abs(delta_theta1) > cap.max_sweep * (1.0 + COUNT_TOL):
        return None
    beyond = abs(excess) - cap.half_width * abs(delta_theta1)
    slack = COUNT_TOL * max(1.0, abs(excess))
    if beyond <= slack:
        return 0
    ratio = (beyond - slack) / cap.per_cycle if cap.per_cycle > 0.0 else math.inf
    if not ratio <= MAX_COUNT:
        return None
    return max(1, math.ceil(ratio))


def orientation_targets(
    system: System, start: JointConfig, goal: JointConfig, rng: CycleRange
) -> tuple[list[float], float]:
    """The goal attitudes equivalent to the goal's θ0 (θ0 + 2πm): those within the tight bounds, nearest
    to the middle of the bounds first (the :data:`MAX_EQUIVALENTS` nearest), and the one that needs the
    fewest cycles (fewest: the least rotation). ``rng`` gives the cycles' capacity."""
    k = system.coefficients
    cap = cycle_capacity(system, rng)
    d02 = k.delta_theta02(start.q2, goal.q2)
    d1 = goal.theta1 - start.theta1
    e0 = cap.excess(goal.theta0 - start.theta0, d02, d1)
    width = cap.half_width * abs(d1)
    two_pi = 2.0 * math.pi
    lo_m, hi_m = math.ceil((-width - e0) / two_pi - COUNT_TOL), math.floor((width - e0) / two_pi + COUNT_TOL)
    mid = min(max(round(-e0 / two_pi), lo_m), hi_m)  # every one of the nearest lies within ±MAX of it
    near = range(max(lo_m, mid - MAX_EQUIVALENTS), min(hi_m, mid + MAX_EQUIVALENTS) + 1)
    inside = sorted(near, key=lambda m: abs(e0 + two_pi * m))[:MAX_EQUIVALENTS]
    centre = round(-e0 / two_pi)
    candidates = [centre - 1, centre, centre + 1]

    def need(m: int) -> tuple[float, float]:
        n = least_cycles(cap, e0 + two_pi * m, d1)
        return (math.inf if n is None else float(n), abs(goal.theta0 + two_pi * m - start.theta0))

    best = min(candidates, key=need)
    return [goal.theta0 + two_pi * m for m in inside], goal.theta0 + two_pi * best


@dataclass(frozen=True)
class CycleReport:
    """What multi-cycle manoeuvres can do for a request: ``feasible`` when some count reaches the goal's
    θ0 (``target`` [rad]; for a window, its point nearest the tight bounds' middle), ``cycles`` the least
    count (None when none reaches), ``per_cycle`` [rad] the largest rotation of one cycle for the system,
    the elbow range and ``max_sweep`` [rad]; ``detail`` says why not when not feasible."""

    feasible: bool
    cycles: int | None
    per_cycle: float
    max_sweep: float
    target: float
    detail: str = ""


def window_target(
    window_lo: float,
    window_hi: float,
    start: JointConfig,
    goal: JointConfig,
    system: System,
    rng: CycleRange | None = None,
) -> float:
    """The θ0_fin [rad] a multi-cycle manoeuvre aims at for a window: its point nearest the middle of the
    tight bounds over ``rng``'s elbow range (default: the start's branch; the fewest cycles, none when
    the window meets the bounds)."""
    k = system.coefficients
    d1 = goal.theta1 - start.theta1
    mid = cycle_capacity(system, rng if rng is not None else CycleRange.for_start(start)).f1_mid
    middle = start.theta0 + k.delta_theta02(start.q2, goal.q2) + mid * d1
    return min(window_hi, max(window_lo, middle))


def cycle_report(system: System, start: JointConfig, goal: JointConfig, rng: CycleRange) -> CycleReport:
    """The :class:`CycleReport` for resolved endpoints; the goal's θ0 is the target."""
    cap = cycle_capacity(system, rng)
    d1 = goal.theta1 - start.theta1
    e = cap.excess(goal.theta0 - start.theta0, system.coefficients.delta_theta02(start.q2, goal.q2), d1)
    n = least_cycles(cap, e, d1)
    detail = ""
    if n is None:
        detail = (
            f"the final approach turns θ1 by {math.degrees(d1):.6g}°, more than max_sweep = "
            f"{math.degrees(rng.max_sweep):.6g}°"
            if abs(d1) > rng.max_sweep
            else "the elbow range allows no cycle"
        )
    return CycleReport(n is not None, n, cap.per_cycle, rng.max_sweep, goal.theta0, detail)
