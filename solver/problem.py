"""What a planning request asks for: the objective, limits, the goal attitude and the solver settings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from solver.errors import InputError
from solver.nlp import ipopt_options
from solver.validation import check_pair, check_range

__all__ = ["AttitudeWindow", "Limits", "Objective", "SolverSettings", "ipopt_options"]


class Objective(Enum):
    """What the optimiser minimises when it chooses b4 (and θ0_fin when free)."""

    MIN_PEAK_TORQUE = "min_peak_torque"
    MIN_TORQUE_SQUARED = "min_torque_squared"
    MIN_TIME = "min_time"
    FIXED_B4 = "fixed_b4"


#: Physical ranges of the limits: torque [N m] and joint rate [rad/s] (outside, arithmetic on them
#: over- or underflows and no actuator is meant).
TORQUE_RANGE = (1e-6, 1e6)
RATE_RANGE = (1e-6, 1e3)


@dataclass(frozen=True)
class Limits:
    """Actuator limits and the arm's ranges; None everywhere: unlimited.

    ``torque`` (|τ1|, |τ2|) [N m] and ``joint_rate`` (|q̇1|, |q̇2|) [rad/s]: ``min_time`` needs
    ``torque``; for the other objectives a limit makes the plan fail
    (:attr:`~solver.result.PlanStatus.LIMITS_INFEASIBLE`) when the optimum breaks it.
    ``q1`` and ``q2`` [rad]: [lo, hi] ranges of the shoulder q1 = θ1 − θ0 and the elbow q2 = θ2 − θ1 (a
    q2 range lies on one elbow branch, inside [0, π] or [−π, 0]); ``keep_out_radius`` [m]: the elbow
    and the end effector stay at least this far from the base CM (:mod:`solver.joint_limits`).
    """

    torque: tuple[float, float] | None = None
    joint_rate: tuple[float, float] | None = None
    q1: tuple[float, float] | None = None
    q2: tuple[float, float] | None = None
    keep_out_radius: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "torque", check_pair("limits.torque", self.torque, TORQUE_RANGE, "N m"))
        rate = check_pair("limits.joint_rate", self.joint_rate, RATE_RANGE, "rad/s")
        object.__setattr__(self, "joint_rate", rate)
        object.__setattr__(self, "q1", check_range("limits.q1", self.q1))
        q2 = check_range("limits.q2", self.q2, (-math.pi, math.pi))
        if q2 is not None and q2[0] < 0.0 < q2[1]:
            rule = "must lie on one elbow branch: inside [0, π] (elbow +1) or [−π, 0] (elbow −1)"
            raise InputError("limits.q2", q2, rule)
        object.__setattr__(self, "q2", q2)
        r = self.keep_out_radius
        if r is not None:
            if isinstance(r, bool) or not isinstance(r, int | float) or not math.isfinite(r):
                raise InputError("limits.keep_out_radius", r, "must be a finite number of metres")
            if r < 0.0:
                raise InputError("limits.keep_out_radius", r, "must be >= 0 m")
            object.__setattr__(self, "keep_out_radius", float(r))

    @property
    def has_ranges(self) -> bool:
        """True when a q1 or q2 range or a keep-out radius is given."""
        return self.q1 is not None or self.q2 is not None or self.keep_out_radius is not None

    @property
    def elbow_branch(self) -> int | None:
        """The elbow branch (+1: q2 >= 0, −1: q2 <= 0) a q2 range fixes, or None."""
        if self.q2 is None:
            return None
        return 1 if self.q2[0] >= 0.0 else -1

    def broken_by(self, peak_torque: tuple[float, float], peak_rate: tuple[float, float]) -> str:
        """A description of the limits these peaks break (relative tolerance 1e-6), or ''."""
        out = []
        for symbol, limit, peaks, unit in (
            ("τ", self.torque, peak_torque, "N m"),
            ("q̇", self.joint_rate, peak_rate, "rad/s"),
        ):
            if limit is None:
                continue
            for i in range(2):
                if peaks[i] > limit[i] * (1.0 + 1e-6):
                    out.append(f"peak |{symbol}{i + 1}| = {peaks[i]:.6g} {unit} > {limit[i]:.6g} {unit}")
        return "; ".join(out)


@dataclass(frozen=True)
class AttitudeWindow:
    """A final base attitude left free within [lo, hi] [rad]; ``AttitudeWindow.free()`` is unbounded."""

    lo: float
    hi: float

    def __post_init__(self) -> None:
        for name in ("lo", "hi"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or math.isnan(v):
                raise InputError(f"goal.theta0_window.{name}", v, "must be a number")
        if self.lo > self.hi:
            raise InputError("goal.theta0_window", (self.lo, self.hi), "needs lo <= hi")
        if self.lo == math.inf:
            raise InputError(
                "goal.theta0_window.lo", self.lo, "must be below +inf (the window holds no attitude)"
            )
        if self.hi == -math.inf:
            raise InputError(
                "goal.theta0_window.hi", self.hi, "must be above -inf (the window holds no attitude)"
            )

    @classmethod
    def free(cls) -> AttitudeWindow:
        """No constraint on the final attitude."""
        return cls(-math.inf, math.inf)

    @property
    def is_free(self) -> bool:
        """True when unbounded on both sides."""
        return math.isinf(self.lo) and math.isinf(self.hi)

    def inset(self, by: float) -> tuple[float, float]:
        """(lo, hi), each finite end moved ``by`` × max(1, |end|) inwards (both to the middle when the
        window is narrower than that). IPOPT relaxes a variable's bounds by its ``bound_relax_factor``
        times max(1, |bound|): bounds imposed twice that inside hold exactly."""
        lo = self.lo + by * max(1.0, abs(self.lo)) if math.isfinite(self.lo) else self.lo
        hi = self.hi - by * max(1.0, abs(self.hi)) if math.isfinite(self.hi) else self.hi
        if lo > hi:
            mid = 0.5 * (self.lo + self.hi)
            return mid, mid
        return lo, hi


@dataclass(frozen=True)
class SolverSettings:
    """Options for every numerical solve, passed to IPOPT and used for the constraint grid.

    ``margin``: the optimiser keeps |x(w)| <= 1 − margin on ``grid`` points; ``time_grid`` instants per
    step carry the torque terms; ``max_iter`` and ``max_cpu_time`` [s] bound each IPOPT solve;
    ``tol`` is IPOPT's convergence tolerance. ``deadline`` (an absolute :func:`time.monotonic`
    instant, or None) ends the whole request: it is checked between stages and stops every IPOPT
    solve when it passes (the answer is then ``solver_timeout``); it is not part of the settings'
    identity (solvers are cached per settings without it).
    """

    margin: float = 1e-3
    grid: int = 11
    time_grid: int = 31
    max_iter: int = 200
    max_cpu_time: float = 2.0
    tol: float = 1e-10
    #: time.monotonic() instant by which the whole request's work must end (None: no deadline); not part
    #: of equality or hash, so that the NLP caches keyed by settings are shared across requests.
    deadline: float | None = field(default=None, compare=False)

    def __post_init__(self) -> None:
        real = {n: isinstance(v, int | float) and not isinstance(v, bool) for n, v in vars(self).items()}
        whole = {n: is_real and isinstance(getattr(self, n), int) for n, is_real in real.items()}
        rules = [
            ("margin", real["margin"] and 0.0 <= self.margin < 0.5, "must be in [0, 0.5)"),
            ("grid", whole["grid"] and 3 <= self.grid <= 10_000, "must be an integer in [3, 10000]"),
            ("time_grid", whole["time_grid"] and 7 <= self.time_grid <= 10_000,
             "must be an integer in [7, 10000]"),
            ("max_iter", whole["max_iter"] and self.max_iter >= 1, "must be an integer >= 1"),
            ("max_cpu_time", real["max_cpu_time"] and math.isfinite(self.max_cpu_time)
             and self.max_cpu_time > 0.0, "must be > 0 s"),
            ("tol", real["tol"] and math.isfinite(self.tol) and self.tol > 0.0, "must be > 0"),
            ("deadline", self.deadline is None or (isinstance(self.deadline, int | float)
                                                  and math.isfinite(self.deadline)),
             "must be None or a finite time.monotonic() instant"),
        ]  # fmt: skip
        for name, ok, rule in rules:
            if not ok:
                raise InputError(f"settings.{name}", getattr(self, name), rule)

    def ipopt_options(self) -> dict[str, Any]:
        """The options dictionary for ``casadi.nlpsol(..., "ipopt", ...)``."""
        return ipopt_options(self.max_iter, self.max_cpu_time, self.tol, 1e-7)
