"""What the richer families' optimiser returns, its dense cost, and the plan it builds."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from solver.bounds import BaseRotationBounds
from solver.families.algebra import FamilyShape
from solver.families.polynomial import FamilyCertificate, FamilyPath, FamilySegment
from solver.kinematics import JointConfig
from solver.nlp_step import ranges_broken
from solver.objectives import criterion
from solver.problem import Limits, Objective
from solver.result import Method, Plan, PlanResult, PlanStatus, SolverStats
from solver.segments import Segment, Trajectory
from solver.single_step import SingleStepProblem

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FamilyOutcome:
    """Result of :func:`optimise_family`.

    ``cost`` is the objective measured on the core's dense grid (:meth:`Trajectory.effort` for
    min_torque_squared [N² m² s]; the largest peak |τi|/reference for min_peak_torque, the reference being
    the torque limit or 1 N m; the shortest duration [s] for min_time); NaN without a path.
    ``nlp_cost`` is the objective as the NLP measured it. ``duration`` is the shortest one for
    ``min_time``. ``kept_warm_start``: IPOPT ended worse than the warm start (a member of this family
    too), so the warm start was kept.
    """

    status: PlanStatus
    detail: str
    shape: FamilyShape
    theta0_final: float
    duration: float
    cost: float
    nlp_cost: float
    path: FamilyPath | None
    certificate: FamilyCertificate | None
    stats: SolverStats
    kept_warm_start: bool = False

    @property
    def success(self) -> bool:
        """True when the status is OK (then ``path`` and ``certificate`` are set)."""
        return self.status is PlanStatus.OK and self.path is not None

    def segment(self, q2_start: float, q2_end: float) -> FamilySegment:
        """The step as an evaluable segment (only for a successful outcome)."""
        if self.path is None:
            raise ValueError("no path: the optimisation did not succeed")
        return FamilySegment(self.path, self.duration, self.theta0_final, q2_start, q2_end)


def dense_cost(segment: Segment, objective: Objective, limits: Limits) -> float:
    """The objective of ``segment`` on the core's dense grid (see :attr:`FamilyOutcome.cost`,
    :meth:`solver.objectives.Criterion.dense_cost`)."""
    return criterion(objective).dense_cost(Trajectory((segment,)), limits)


def build_family_plan(
    problem: SingleStepProblem, outcome: FamilyOutcome, samples: int, bounds: BaseRotationBounds
) -> PlanResult:
    """The plan of a successful outcome (like :meth:`SingleStepProblem.build`): one segment, sampled.

    ``coefficients`` are those of u(w) (highest power first, absolute w); ``b4`` is set for n = 4.
    """
    if not outcome.success or outcome.path is None or outcome.certificate is None:
        cert_x = None if outcome.certificate is None else outcome.certificate.as_certificate()
        message = f"{outcome.status.message}: {outcome.detail}"
        return PlanResult(outcome.status, message, bounds, certificate=cert_x, solver=outcome.stats)
    segment = outcome.segment(problem.q2_in, problem.q2_fin)
    trajectory = Trajectory((segment,))
    peak_torque, peak_rate = trajectory.peaks()
    cert = outcome.certificate.as_certificate()
    coefficients = outcome.path.absolute_u()
    plan = Plan(
        method=Method.SINGLE_STEP,
        start=problem.start,
        goal=JointConfig(outcome.theta0_final, problem.goal.theta1, problem.goal.theta2),
        trajectory=trajectory,
        samples=trajectory.sample(samples),
        certificate=cert,
        peak_torque=peak_torque,
        peak_joint_rate=peak_rate,
        b4=coefficients[0] if outcome.shape.u_degree == 4 else None,
        coefficients=coefficients,
    )
    return PlanResult(
        PlanStatus.OK, PlanStatus.OK.message, bounds, plan=plan, certificate=cert, solver=outcome.stats
    )


def finish_segment(
    problem: SingleStepProblem, path: FamilyPath, objective: Objective, limits: Limits, duration: float
) -> tuple[FamilySegment, float]:
    """The segment of ``path`` (at its shortest duration for min_time) and its dense cost."""
    theta0_final = (path.u(1.0) - problem.u_fin_rest) / problem.k.alpha0
    seg = FamilySegment(path, duration, theta0_final, problem.q2_in, problem.q2_fin)
    if objective is Objective.MIN_TIME:
        shortest = Trajectory((seg,)).shortest_duration(limits.torque, limits.joint_rate)
        seg = FamilySegment(path, shortest, theta0_final, problem.q2_in, problem.q2_fin)
    return seg, dense_cost(seg, objective, limits)


def warm_epigraph(
    problem: SingleStepProblem,
    shape: FamilyShape,
    warm: tuple[tuple[float, ...], tuple[float, ...], float],
    duration: float,
    tref: tuple[float, float],
    rlim: tuple[float, float],
    limits: Limits,
) -> float:
    """The squared peak ratio max (τj/refj)² (and (q̇j/q̇max_j)⁴ under rate limits) of the warm start
    (u-, w-coefficients, θ0_fin) at ``duration`` on the dense grid; inf when it cannot be flown."""
    path = FamilyPath.of(problem, shape, *warm)
    if not path.certify().satisfied:
        return math.inf
    (t1, t2), (r1, r2) = Trajectory((FamilySegment(path, duration, 0.0, 0.0, 0.0),)).peaks()
    with np.errstate(over="ignore"):
        terms = [np.square(t1 / tref[0]), np.square(t2 / tref[1])]
        if limits.joint_rate is not None:
            terms += [np.power(r1 / rlim[0], 4), np.power(r2 / rlim[1], 4)]
    return float(np.max(terms))


def unit_segment(problem: SingleStepProblem, path: FamilyPath) -> FamilySegment:
    """The member ``path`` flown in 1 s (the joint ranges do not depend on the duration)."""
    theta0_final = (path.u(1.0) - problem.u_fin_rest) / problem.k.alpha0
    return FamilySegment(path, 1.0, theta0_final, problem.q2_in, problem.q2_fin)


def range_miss(
    problem: SingleStepProblem, limits: Limits, path: FamilyPath, status: PlanStatus, detail: str
) -> tuple[PlanStatus, str]:
    """A failed solve under joint ranges: when its last point is a flyable member that breaks a range,
    LIMITS_INFEASIBLE naming the limit and by how much that best attempt missed it; else unchanged."""
    if status is PlanStatus.SOLVER_TIMEOUT or not limits.has_ranges:
        return status, detail
    cert = path.certify()
    if not cert.satisfied:
        return status, detail
    broken = ranges_broken(problem, limits, unit_segment(problem, path), cert.as_certificate())
    if not broken:
        return status, detail
    return PlanStatus.LIMITS_INFEASIBLE, f"the best attempt ({detail}): {broken}"
