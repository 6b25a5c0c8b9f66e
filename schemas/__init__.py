"""The HTTP schemas (pydantic v2): one module per resource, units in the field names.

``schemas`` imports neither ``app`` nor solver internals; it uses the solver's public enums only.
"""

from schemas.configuration import (
    Elbow,
    EndEffectorConfiguration,
    GoalConfiguration,
    GoalEndEffectorConfiguration,
    GoalJointConfiguration,
    JointConfiguration,
    StartConfiguration,
)
from schemas.feasibility import (
    FeasibilityRequest,
    FeasibilityResponse,
    MultiStepOut,
    SingleStepOut,
    ThreeStepOut,
)
from schemas.health import Health
from schemas.plan import (
    BoundsDeg,
    CertificateOut,
    LimitsSpec,
    PlanRequest,
    PlanResponse,
    SegmentOut,
    SolverOut,
    TrajectoryOut,
)
from schemas.problem import PROBLEM_MEDIA_TYPE, FieldError, ProblemDetail, problem_type
from schemas.system import TABLE1, BodySpec, DerivedConstants, SystemResponse, SystemSpec

__all__ = [
    "PROBLEM_MEDIA_TYPE",
    "TABLE1",
    "BodySpec",
    "BoundsDeg",
    "CertificateOut",
    "DerivedConstants",
    "Elbow",
    "EndEffectorConfiguration",
    "FeasibilityRequest",
    "FeasibilityResponse",
    "FieldError",
    "GoalConfiguration",
    "GoalEndEffectorConfiguration",
    "GoalJointConfiguration",
    "Health",
    "JointConfiguration",
    "LimitsSpec",
    "MultiStepOut",
    "PlanRequest",
    "PlanResponse",
    "ProblemDetail",
    "SegmentOut",
    "SingleStepOut",
    "SolverOut",
    "StartConfiguration",
    "SystemResponse",
    "SystemSpec",
    "ThreeStepOut",
    "TrajectoryOut",
    "problem_type",
]
