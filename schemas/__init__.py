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
from schemas.limits import (
    JOINT_RATE_RANGE_DEG_S,
    Q2_LIMIT_DEG,
    TORQUE_RANGE_NM,
    LimitsSpec,
    MarginsOut,
    RangeLimitsSpec,
)
from schemas.plan import (
    B4_LIMIT,
    BoundsDeg,
    CertificateOut,
    PlanRequest,
    PlanResponse,
    RefinementOut,
    SegmentOut,
    SolverOut,
    TrajectoryOut,
)
from schemas.problem import PROBLEM_MEDIA_TYPE, FieldError, ProblemDetail, problem_type
from schemas.system import TABLE1, BodySpec, DerivedConstants, SystemResponse, SystemSpec

__all__ = [
    "B4_LIMIT",
    "JOINT_RATE_RANGE_DEG_S",
    "PROBLEM_MEDIA_TYPE",
    "Q2_LIMIT_DEG",
    "TABLE1",
    "TORQUE_RANGE_NM",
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
    "MarginsOut",
    "MultiStepOut",
    "PlanRequest",
    "PlanResponse",
    "ProblemDetail",
    "RangeLimitsSpec",
    "RefinementOut",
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
