"""What a planning request asks for: the objective, limits, the goal attitude and the solver settings."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum
from typing import Any

from solver.errors import InputError

__all__ = ["AttitudeWindow", "Limits", "Objective", "SolverSettings", "ipopt_options"]


class Objective(Enum):
    """What the optimiser minimises when it chooses b4 (and θ0_fin when free)."""

    MIN_PEAK_TORQUE = "min_peak_torque"
    MIN_TORQUE_SQUARED = "min_torque_squared"
    MIN_TIME = "min_time"
    FIXED_B4 = "fixed_b4"


def _positive_pair(field: str, pair: tuple[float, float] | None) -> tuple[float, float] | None:
    if pair is None:
        return None
    if not isinstance(pair, tuple | list) or len(pair) != 2:
        raise InputError(field, pair, "must be a pair of numbers (joint 1, joint 2)")
    out = []
    for i, v in enumerate(pair):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or v <= 0.0:
            raise InputError(f"{field}[{i}]", v, "must be a finite number > 0")
        out.append(float(v))
    return out[0], out[1]


@dataclass(frozen=True)
class Limits:
    """Actuator limits: ``torque`` (|τ1|, |τ2|) [N m] and ``joint_rate`` (|q̇1|, |q̇2|) [rad/s].

    ``min_time`` needs ``torque``; for the other objectives a limit makes the plan fail
    (:attr:`~solver.result.PlanStatus.LIMITS_INFEASIBLE`) when the optimum breaks it.
    """

    torque: tuple[float, float] | None = None
    joint_rate: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "torque", _positive_pair("limits.torque", self.torque))
        object.__setattr__(self, "joint_rate", _positive_pair("limits.joint_rate", self.joint_rate))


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

    @classmethod
    def free(cls) -> AttitudeWindow:
        """No constraint on the final attitude."""
        return cls(-math.inf, math.inf)

    @property
    def is_free(self) -> bool:
        """True when unbounded on both sides."""
        return math.isinf(self.lo) and math.isinf(self.hi)


@dataclass(frozen=True)
class SolverSettings:
    """Options for every numerical solve, passed to IPOPT and used for the constraint grid.

    ``margin``: the optimiser keeps |x(w)| <= 1 − margin on ``grid`` points; ``time_grid`` instants per
    step carry the torque terms; ``max_iter`` and ``max_cpu_time`` [s] bound each IPOPT solve;
    ``tol`` is IPOPT's convergence tolerance.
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
        rules = [
            ("margin", 0.0 <= self.margin < 0.5, "must be in [0, 0.5)"),
            ("grid", isinstance(self.grid, int) and 3 <= self.grid <= 10_000,
             "must be an integer in [3, 10000]"),
            ("time_grid", isinstance(self.time_grid, int) and 7 <= self.time_grid <= 10_000,
             "must be an integer in [7, 10000]"),
            ("max_iter", isinstance(self.max_iter, int) and self.max_iter >= 1, "must be an integer >= 1"),
            ("max_cpu_time", math.isfinite(self.max_cpu_time) and self.max_cpu_time > 0.0, "must be > 0 s"),
            ("tol", math.isfinite(self.tol) and self.tol > 0.0, "must be > 0"),
        ]  # fmt: skip
        for name, ok, rule in rules:
            if not ok:
                raise InputError(f"settings.{name}", getattr(self, name), rule)

    def ipopt_options(self) -> dict[str, Any]:
        """The options dictionary for ``casadi.nlpsol(..., "ipopt", ...)``."""
        return ipopt_options(self.max_iter, self.max_cpu_time, self.tol, 1e-7)


def ipopt_options(max_iter: int, max_cpu_time: float, tol: float, acceptable_tol: float) -> dict[str, Any]:
    """IPOPT's options for every solve here: silent, bounded in iterations and CPU time [s]."""
    return {
        "ipopt.print_level": 0,
        "print_time": 0,
        "ipopt.sb": "yes",
        "ipopt.max_iter": max_iter,
        "ipopt.max_cpu_time": max_cpu_time,
        "ipopt.tol": tol,
        "ipopt.acceptable_tol": acceptable_tol,
        "ipopt.mu_strategy": "adaptive",
    }
