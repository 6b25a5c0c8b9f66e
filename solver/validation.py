"""Every input check of the core, in one place: numbers, durations, sample counts, choices, limit
pairs, and the cross-field rules of a planning request.

Each check raises :class:`~solver.errors.InputError` naming the field (the solver's SI name; the
service maps it onto the API's field with its unit), the value and the rule.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from solver.errors import InputError

if TYPE_CHECKING:
    from solver.kinematics import JointConfig
    from solver.model import System
    from solver.planner import PlanningProblem
    from solver.problem import Limits

__all__ = [
    "DURATION_RANGE",
    "check_choice",
    "check_duration",
    "check_finite",
    "check_pair",
    "check_range",
    "check_ranges",
    "check_real",
    "check_request",
    "check_samples",
    "check_types",
]

#: Durations [s] a request may ask for (a microsecond to about 32 years): beyond, the torques' 1/T² and
#: the optimisers' scaling over- or underflow (1e-300 s and 1e200 s raised OverflowError).
DURATION_RANGE = (1e-6, 1e9)


def check_real(field: str, value: Any) -> float:
    """``value`` as a float, or InputError unless it is a real, finite number (bodies, poses)."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise InputError(field, value, "must be a real number")
    if not math.isfinite(value):
        raise InputError(field, value, "must be a finite number (not NaN or infinity)")
    return float(value)


def check_finite(field: str, value: Any) -> float:
    """``value`` as a float, or :class:`InputError` unless it is a finite number."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise InputError(field, value, "must be a finite number")
    return float(value)


def check_duration(duration: Any, field: str = "duration") -> float:
    """``duration`` as a float, or :class:`InputError` unless it is finite and > 0 s."""
    if isinstance(duration, bool) or not isinstance(duration, int | float) or not math.isfinite(duration):
        raise InputError(field, duration, "must be a finite number of seconds")
    if duration <= 0.0:
        raise InputError(field, duration, "must be > 0 s")
    lo, hi = DURATION_RANGE
    if not lo <= duration <= hi:
        raise InputError(field, duration, f"must be in [{lo:g}, {hi:g}] s")
    return float(duration)


def check_samples(samples: Any, field: str = "samples") -> int:
    """``samples`` as an int, or :class:`InputError` unless it is an integer from 2 to 1,000,000."""
    if (
        isinstance(samples, bool)
        or not isinstance(samples, int | np.integer)
        or not 2 <= samples <= 1_000_000
    ):
        raise InputError(field, samples, "must be an integer from 2 to 1000000")
    return int(samples)


def check_choice(field: str, value: Any, allowed: Sequence[int]) -> int:
    """``value`` as an int, or InputError unless it is an integer in ``allowed`` (consecutive)."""
    integer = isinstance(value, int | np.integer) and not isinstance(value, bool)
    if not integer or int(value) not in allowed:
        raise InputError(field, value, f"must be an integer from {allowed[0]} to {allowed[-1]}")
    return int(value)


def check_pair(field: str, pair: Any, allowed: tuple[float, float], unit: str) -> tuple[float, float] | None:
    """A (joint 1, joint 2) pair of limits within ``allowed`` [``unit``], or None; InputError naming
    the element otherwise."""
    if pair is None:
        return None
    if not isinstance(pair, tuple | list) or len(pair) != 2:
        raise InputError(field, pair, "must be a pair of numbers (joint 1, joint 2)")
    lo, hi = allowed
    out = []
    for i, v in enumerate(pair):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise InputError(f"{field}[{i}]", v, "must be a finite number")
        if not lo <= v <= hi:
            raise InputError(f"{field}[{i}]", v, f"must be in [{lo:g}, {hi:g}] {unit}")
        out.append(float(v))
    return out[0], out[1]


def check_range(
    field: str, pair: Any, allowed: tuple[float, float] = (-math.inf, math.inf)
) -> tuple[float, float] | None:
    """A range [lo, hi] (finite, lo < hi, inside ``allowed``) of a joint angle [rad], or None;
    InputError naming the field otherwise."""
    if pair is None:
        return None
    if not isinstance(pair, tuple | list) or len(pair) != 2:
        raise InputError(field, pair, "must be a pair of numbers [lo, hi]")
    for i, v in enumerate(pair):
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
            raise InputError(f"{field}[{i}]", v, "must be a finite number")
        if not allowed[0] <= v <= allowed[1]:
            raise InputError(f"{field}[{i}]", v, f"must be in [{allowed[0]:.6g}, {allowed[1]:.6g}] rad")
    lo, hi = float(pair[0]), float(pair[1])
    if not lo < hi:
        raise InputError(field, pair, "needs lo < hi")
    return lo, hi


def check_types(
    system: Any, limits: Any, goal_attitude: Any, settings: Any, allow_cycles: Any, attitude: Any
) -> None:
    """InputError unless the arguments :func:`solver.plan` and :func:`solver.feasibility` share have
    their types: ``system`` a System, ``limits`` a Limits, ``goal_attitude`` an AttitudeWindow or None,
    ``settings`` a SolverSettings, ``allow_cycles`` a bool and ``attitude`` an Attitude."""
    from solver.cycle_bounds import Attitude
    from solver.model import System
    from solver.problem import AttitudeWindow, Limits, SolverSettings

    if not isinstance(system, System):
        raise InputError("system", system, "must be a System")
    if not isinstance(limits, Limits):
        raise InputError("limits", limits, "must be a Limits")
    if goal_attitude is not None and not isinstance(goal_attitude, AttitudeWindow):
        raise InputError("goal_attitude", goal_attitude, "must be an AttitudeWindow or None")
    if not isinstance(settings, SolverSettings):
        raise InputError("settings", settings, "must be a SolverSettings")
    if not isinstance(allow_cycles, bool):
        raise InputError("allow_cycles", allow_cycles, "must be true or false")
    if not isinstance(attitude, Attitude):
        raise InputError("attitude", attitude, f"must be one of {[a.value for a in Attitude]}")


def check_request(problem: PlanningProblem) -> None:
    """The rules of a planning request, its fields alone and across fields (see
    :class:`~solver.planner.PlanningProblem`); the first broken one raises InputError."""
    from solver.families import FamilyShape
    from solver.problem import Objective
    from solver.refine import RefineSettings
    from solver.result import Method

    check_types(
        problem.system,
        problem.limits,
        problem.goal_attitude,
        problem.settings,
        problem.allow_cycles,
        problem.attitude,
    )
    if not isinstance(problem.objective, Objective):
        raise InputError("objective", problem.objective, f"must be one of {[o.value for o in Objective]}")
    if not isinstance(problem.method, Method):
        raise InputError("method", problem.method, f"must be one of {[m.value for m in Method]}")
    check_duration(problem.duration)
    check_samples(problem.samples)
    objective = problem.objective
    if objective is Objective.FIXED_B4:
        if problem.b4 is None:
            raise InputError("b4", None, "objective fixed_b4 needs a value for b4")
        check_finite("b4", problem.b4)
    elif problem.b4 is not None:
        raise InputError("b4", problem.b4, "b4 is only used with objective fixed_b4; leave it empty")
    if objective is Objective.MIN_TIME and problem.limits.torque is None:
        raise InputError("limits.torque", None, "objective min_time needs torque limits")
    shape = FamilyShape(problem.u_degree, problem.w_extra)
    if objective is Objective.FIXED_B4 and not shape.is_paper:
        raise InputError(
            "u_degree", problem.u_degree, "objective fixed_b4 uses the paper's family: u_degree 4, w_extra 0"
        )
    if not isinstance(problem.refine, bool):
        raise InputError("refine", problem.refine, "must be true or false")
    if problem.refine_settings is not None and not isinstance(problem.refine_settings, RefineSettings):
        raise InputError("refine_settings", problem.refine_settings, "must be a RefineSettings")
    if problem.refine and objective is not Objective.MIN_TORQUE_SQUARED:
        raise InputError("refine", problem.refine, "refine needs objective min_torque_squared")


def check_ranges(
    system: System, limits: Limits, start: JointConfig, goal: JointConfig, goal_theta0: bool = True
) -> None:
    """The cross-field rules of joint ranges and the keep-out disc (resolved endpoints): the start and
    the goal inside every range (the goal's q1 only when ``goal_theta0``, i.e. its θ0 is fixed) and
    outside the disc; the q2 range on the endpoints' elbow branch; an elbow that can stay outside."""
    from solver.joint_limits import LIMIT_TOL, link_lengths

    d = math.degrees
    ends = (("start", start), ("goal", goal))
    if limits.q2 is not None:
        lo, hi = limits.q2
        branch = 1 if lo >= 0.0 else -1
        for name, end in ends:
            q2 = end.q2
            if q2 * branch < 0.0 and abs(q2) < math.pi:
                raise InputError(
                    "limits.q2", limits.q2,
                    f"lies on the elbow {branch:+d} branch, but the {name}'s q2 = {d(q2):.6g}° is on the "
                    f"elbow {-branch:+d} branch (choose a range of the request's elbow)",
                )  # fmt: skip
            if q2 * branch < 0.0:  # q2 = ±π belongs to both branches
                q2 = -q2
            if not lo - LIMIT_TOL <= q2 <= hi + LIMIT_TOL:
                raise InputError(
                    "limits.q2", limits.q2,
                    f"must contain the {name}'s q2 = {d(q2):.6g}° "
                    f"(the range is [{d(lo):.6g}°, {d(hi):.6g}°])",
                )  # fmt: skip
    if limits.q1 is not None:
        lo, hi = limits.q1
        for name, end in ends:
            if name == "goal" and not goal_theta0:
                continue
            if not lo - LIMIT_TOL <= end.q1 <= hi + LIMIT_TOL:
                raise InputError(
                    "limits.q1", limits.q1,
                    f"must contain the {name}'s q1 = θ1 − θ0 = {d(end.q1):.6g}° "
                    f"(the range is [{d(lo):.6g}°, {d(hi):.6g}°])",
                )  # fmt: skip
    radius = limits.keep_out_radius
    if radius is not None:
        l1, l2 = link_lengths(system)
        if l1 < radius - LIMIT_TOL:
            raise InputError(
                "limits.keep_out_radius", radius,
                f"the elbow is always L1 = l1 + r1 = {l1:.6g} m from the base CM, inside this radius: "
                "no motion keeps out",
            )  # fmt: skip
        for name, end in ends:
            reach = math.sqrt(max(0.0, l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * math.cos(end.q2)))
            if reach < radius - LIMIT_TOL:
                raise InputError(
                    "limits.keep_out_radius", radius,
                    f"the {name}'s end effector is {reach:.6g} m from the base CM, inside the keep-out "
                    "radius",
                )  # fmt: skip
