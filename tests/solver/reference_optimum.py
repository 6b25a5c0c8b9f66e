"""The reference optimum for the refinement's tests and the optimality benchmark (not on the request path).

It is the refinement's own collocation (:mod:`solver.refine`) solved on a fine mesh to a tight tolerance,
warm-started from the given plan: the best cost ∫(τ1² + τ2²) dt of any rest-to-rest motion, up to the
mesh error (a few 1e-10 relative; checked in ``tests/solver/test_refine.py`` against a second mesh).
"""

from __future__ import annotations

from solver.kinematics import JointConfig
from solver.model import System
from solver.problem import AttitudeWindow, Limits
from solver.refine import RefineOutcome, RefineSettings, refine
from solver.segments import Trajectory

__all__ = ["FINE", "FINER", "reference_optimum"]

#: The reference mesh: 160 intervals of 4 Radau points, IPOPT to 1e-12.
FINE = RefineSettings(intervals=160, degree=4, tol=1e-12, max_iter=500, max_cpu_time=120.0)
#: A second, different fine mesh, to show the reference has converged.
FINER = RefineSettings(intervals=240, degree=5, tol=1e-12, max_iter=500, max_cpu_time=120.0)


def reference_optimum(
    system: System,
    start: JointConfig,
    goal: JointConfig,
    initial: Trajectory,
    *,
    duration: float = 10.0,
    limits: Limits | None = None,
    window: AttitudeWindow | None = None,
    settings: RefineSettings = FINE,
) -> RefineOutcome:
    """The fine-mesh optimum of ∫(τ1² + τ2²) dt from ``start`` to ``goal``, warm-started from ``initial``."""
    return refine(
        system, start, goal, initial, duration=duration, limits=limits, window=window, settings=settings
    )
