"""Plan statuses (an enum with a readable message each) and the plan result object."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from solver.bounds import BaseRotationBounds
from solver.certificate import Certificate
from solver.joint_limits import LimitMargins
from solver.kinematics import JointConfig
from solver.motion import Motion
from solver.segments import Trajectory

__all__ = ["Method", "Plan", "PlanResult", "PlanStatus", "Refinement", "SolverStats", "timed_out"]


class PlanStatus(Enum):
    """Outcome of a planning request. Only :attr:`OK` carries a plan that may be executed."""

    OK = "ok"
    OUTSIDE_BOUNDS = "outside_physical_bounds"
    RESTRICTION_VIOLATED = "restriction_violated"
    ELBOW_SIGN_CHANGE = "elbow_sign_change"
    SINGULAR_ENDPOINT = "singular_endpoint"
    NO_ARM_ROTATION = "no_arm_rotation"
    NO_SINGLE_STEP_SOLUTION = "no_single_step_solution"
    LIMITS_INFEASIBLE = "limits_infeasible"
    SOLVER_FAILED = "solver_failed"
    SOLVER_TIMEOUT = "solver_timeout"

    @property
    def message(self) -> str:
        """A readable sentence saying what the status means."""
        return _MESSAGES[self]


_MESSAGES = {
    PlanStatus.OK: "planned: the manoeuvre reaches the goal and satisfies |x(w)| <= 1 along the motion",
    PlanStatus.OUTSIDE_BOUNDS: "the requested base rotation lies outside the physical (tight) bounds: "
    "no manoeuvre with monotonic θ1 reaches it",
    PlanStatus.RESTRICTION_VIOLATED: "the single step violates the algorithmic restriction |x(w)| <= 1 "
    "(eq. 23) somewhere along the motion",
    PlanStatus.ELBOW_SIGN_CHANGE: "q2 has opposite signs at start and goal; one smooth step keeps the "
    "elbow's sign, so a three-step manoeuvre is needed",
    PlanStatus.SINGULAR_ENDPOINT: "q2 is 0 or π at an end but not held there; a single smooth step cannot "
    "leave or enter that singular configuration, so a three-step manoeuvre is needed",
    PlanStatus.NO_ARM_ROTATION: "θ1 does not change, so w = θ1 cannot parametrise a single step; "
    "a three-step manoeuvre (elbow motion only) is needed",
    PlanStatus.NO_SINGLE_STEP_SOLUTION: "no single smooth step satisfies |x(w)| <= 1 for this request",
    PlanStatus.LIMITS_INFEASIBLE: "the manoeuvre cannot meet the given limits (torque, rate, joint ranges "
    "or keep-out zone)",
    PlanStatus.SOLVER_FAILED: "the numerical solver failed to find a solution",
    PlanStatus.SOLVER_TIMEOUT: "the numerical solver ran out of time (its time limit or the request's "
    "deadline)",
}


class Method(Enum):
    """How a manoeuvre is built."""

    AUTO = "auto"
    SINGLE_STEP = "single_step"
    THREE_STEP = "three_step"
    MULTI_STEP = "multi_step"


@dataclass(frozen=True)
class SolverStats:
    """What ran to produce a result: ``name`` ("closed_form", "ipopt", ...), its status string,
    iterations, wall time [s] and ``objective``, the objective value as the NLP measured it on its
    own nodes (NaN when not reported)."""

    name: str = "closed_form"
    status: str = "not_run"
    iterations: int = 0
    solve_time: float = 0.0
    objective: float = math.nan


@dataclass(frozen=True)
class Refinement:
    """What became of a requested collocation refinement (``refine: true``).

    ``converged`` True: the plan is the refined one (it passed its momentum certificate and the
    limits). False: the refinement did not give a plan that may be flown, ``reason`` says why, and the
    result carries the unrefined polynomial plan instead. ``stats``: the refinement's own solver run.
    """

    converged: bool
    reason: str = ""
    stats: SolverStats = field(default_factory=SolverStats)


@dataclass(frozen=True)
class Plan:
    """A computed manoeuvre (angles in radians, SI units).

    ``trajectory`` evaluates the motion at any instant; ``samples`` holds it at the requested instants.
    ``b4`` and ``coefficients`` ([b4, b3, b2, b1, b0] of u(w), w in rad) describe a quartic single step
    and are empty for plans without one. ``cycle_rotations`` [rad] gives the base rotation of each cycle
    of a multi-step plan (empty otherwise). ``certificate`` is the exact range of x = cos q2 over the
    whole motion. ``margins``: the smallest distance to each joint range and to the keep-out circle
    (fields None where the request gave no such limit).
    """

    method: Method
    start: JointConfig
    goal: JointConfig
    trajectory: Trajectory
    samples: Motion
    certificate: Certificate
    peak_torque: tuple[float, float]
    peak_joint_rate: tuple[float, float]
    b4: float | None = None
    coefficients: tuple[float, ...] = ()
    cycle_rotations: tuple[float, ...] = ()
    margins: LimitMargins = field(default_factory=LimitMargins)

    @property
    def cycles(self) -> int:
        """Number of cycles of a multi-step plan (0 for the other methods)."""
        return len(self.cycle_rotations)

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return self.trajectory.duration

    @property
    def effort(self) -> float:
        """∫ (τ1² + τ2²) dt [N² m² s], the ``min_torque_squared`` objective."""
        return self.trajectory.effort()

    @property
    def theta0_final(self) -> float:
        """Final base attitude [rad]."""
        return self.goal.theta0


@dataclass(frozen=True)
class PlanResult:
    """Outcome of planning: an explicit ``status`` and ``message``, the bounds that were checked, the
    certificate of the candidate step (when one was built), solver statistics and, on success, the plan.
    ``refinement`` is None unless a refinement was asked for; then it says whether ``plan`` is the
    refined plan or, the refinement having failed, the unrefined one.
    """

    status: PlanStatus
    message: str
    bounds: BaseRotationBounds
    plan: Plan | None = None
    certificate: Certificate | None = None
    solver: SolverStats = field(default_factory=SolverStats)
    refinement: Refinement | None = None

    @property
    def success(self) -> bool:
        """True exactly when ``status`` is :attr:`PlanStatus.OK` (and then ``plan`` is set)."""
        return self.status is PlanStatus.OK and self.plan is not None


def timed_out(bounds: BaseRotationBounds) -> PlanResult:
    """The answer when the request's deadline passed (:attr:`PlanStatus.SOLVER_TIMEOUT`)."""
    status = PlanStatus.SOLVER_TIMEOUT
    return PlanResult(status, f"{status.message}: the request's deadline passed", bounds)
