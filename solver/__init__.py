"""ffplan's numerical core: smooth motion planning for a planar free-floating space robot.

The public names; everything here is SI units and radians. The core imports neither FastAPI nor
pydantic nor matplotlib, and does no I/O.
"""

from solver.bounds import BaseRotationBounds, BoundCheck, Interval, base_rotation_bounds
from solver.certificate import Certificate, certify
from solver.cycle_bounds import Attitude, CycleCapacity, CycleRange, CycleReport, cycle_capacity, least_cycles
from solver.errors import InputError
from solver.families import U_DEGREES, W_EXTRAS, FamilyShape
from solver.feasibility import FeasibilityReport, SingleStepRange, Verdict, feasibility
from solver.joint_limits import LimitMargins, XBand, x_band
from solver.kinematics import (
    Configuration,
    EndEffectorConfig,
    JointConfig,
    forward_kinematics,
    inverse_kinematics,
    resolve_endpoints,
)
from solver.model import Body, Coefficients, System
from solver.motion import Motion
from solver.planner import PlanningProblem, plan, plan_single_step, plan_three_step
from solver.problem import AttitudeWindow, Limits, Objective, SolverSettings
from solver.refine import MomentumCertificate, RefineSettings
from solver.result import Method, Plan, PlanResult, PlanStatus, Refinement, SolverStats
from solver.segments import SegmentKind
from solver.single_step import SingleStepProblem
from solver.validation import DURATION_RANGE

__all__ = [
    "DURATION_RANGE",
    "U_DEGREES",
    "W_EXTRAS",
    "Attitude",
    "AttitudeWindow",
    "BaseRotationBounds",
    "Body",
    "BoundCheck",
    "Certificate",
    "Coefficients",
    "Configuration",
    "CycleCapacity",
    "CycleRange",
    "CycleReport",
    "EndEffectorConfig",
    "FamilyShape",
    "FeasibilityReport",
    "InputError",
    "Interval",
    "JointConfig",
    "LimitMargins",
    "Limits",
    "Method",
    "MomentumCertificate",
    "Motion",
    "Objective",
    "Plan",
    "PlanResult",
    "PlanStatus",
    "PlanningProblem",
    "RefineSettings",
    "Refinement",
    "SegmentKind",
    "SingleStepProblem",
    "SingleStepRange",
    "SolverSettings",
    "SolverStats",
    "System",
    "Verdict",
    "XBand",
    "base_rotation_bounds",
    "certify",
    "cycle_capacity",
    "feasibility",
    "forward_kinematics",
    "inverse_kinematics",
    "least_cycles",
    "plan",
    "plan_single_step",
    "plan_three_step",
    "resolve_endpoints",
    "x_band",
]
