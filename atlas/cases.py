"""The cases of an atlas: the start set × goal set × attitude targets, checked against the system.

Cases are never listed whole: each set is a small array of poses, and case ``i`` is the triple
``numpy.unravel_index(i, (starts, goals, targets))``. A chunk is a range of case indices, so a worker
rebuilds its own cases from the spec alone.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Literal

import numpy as np
import numpy.typing as npt

import solver
from app.convert import to_limits, to_system
from app.errors import ApiProblem
from atlas.spec import (
    AtlasSpec,
    AtlasSpecError,
    DeltaAttitude,
    EndEffectorGrid,
    EndEffectorPoint,
    GoalList,
    JointGrid,
    PlanCompute,
    StartEndEffectorGrid,
    StartJointGrid,
    StartList,
    WindowAttitude,
    axis_values,
)
from schemas import EndEffectorConfiguration

__all__ = ["Case", "Cases", "Poses", "build_cases", "cases_for"]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int8]

#: Relative tolerance of the annulus test (the solver's own: points this close are clamped onto it).
_REACH_TOL = 1e-9


@dataclass(frozen=True)
class Poses:
    """A set of poses in the spec's units (degrees, metres). Joint-form rows have ``elbow`` 0 and NaN
    positions; end-effector rows have NaN θ1, θ2. ``theta0_deg`` is NaN for goals (see the targets)."""

    theta0_deg: FloatArray
    theta1_deg: FloatArray
    theta2_deg: FloatArray
    x_m: FloatArray
    y_m: FloatArray
    elbow: IntArray

    def __len__(self) -> int:
        return int(self.elbow.size)

    @classmethod
    def joint(cls, theta0: FloatArray, theta1: FloatArray, theta2: FloatArray) -> Poses:
        """Joint-form poses."""
        nan = np.full(theta1.size, math.nan)
        return cls(theta0, theta1, theta2, nan, nan.copy(), np.zeros(theta1.size, dtype=np.int8))

    @classmethod
    def end_effector(cls, theta0: FloatArray, x: FloatArray, y: FloatArray, elbow: IntArray) -> Poses:
        """End-effector-form poses."""
        nan = np.full(x.size, math.nan)
        return cls(theta0, nan, nan.copy(), x, y, elbow)


@dataclass(frozen=True)
class Case:
    """One case in the solver's terms (radians), its start and goal rows, and its attitude target in
    degrees (the stored inputs)."""

    start_row: int
    goal_row: int
    start: solver.Configuration
    goal: solver.Configuration
    window: solver.AttitudeWindow | None
    goal_theta0_deg: float
    window_deg: tuple[float, float]
    delta_theta0_deg: float


@dataclass(frozen=True)
class Cases:
    """The cases of a spec: the three sets, the system and the solver options."""

    spec: AtlasSpec
    system: solver.System
    starts: Poses
    goals: Poses
    targets: FloatArray
    limits: solver.Limits

    @property
    def shape(self) -> tuple[int, int, int]:
        """(starts, goals, targets)."""
        return len(self.starts), len(self.goals), int(self.targets.size)

    @property
    def count(self) -> int:
        """Number of cases."""
        s, g, t = self.shape
        return s * g * t

    @property
    def chunks(self) -> int:
        """Number of chunks."""
        return -(-self.count // self.spec.chunk_size)

    def chunk_range(self, index: int) -> range:
        """The case indices of chunk ``index``."""
        size = self.spec.chunk_size
        return range(index * size, min((index + 1) * size, self.count))

    def case(self, index: int) -> Case:
        """Case ``index`` (0 <= index < count)."""
        rest, k = divmod(index, self.shape[2])
        i, j = divmod(rest, self.shape[1])
        s, g = self.starts, self.goals
        theta0_in = float(s.theta0_deg[i])
        r = math.radians
        start: solver.Configuration
        if s.elbow[i] == 0:
            start = solver.JointConfig(r(theta0_in), r(float(s.theta1_deg[i])), r(float(s.theta2_deg[i])))
        else:
            elbow: Literal[1, -1] = 1 if s.elbow[i] > 0 else -1
            start = solver.EndEffectorConfig(r(theta0_in), float(s.x_m[i]), float(s.y_m[i]), elbow)
        attitude = self.spec.attitude
        window: solver.AttitudeWindow | None = None
        nan = math.nan
        goal_theta0, window_deg, delta = nan, (nan, nan), nan
        if isinstance(attitude, DeltaAttitude):
            delta = float(self.targets[k])
            goal_theta0 = theta0_in + delta
        elif isinstance(attitude, WindowAttitude):
            lo, hi = attitude.delta_theta0_window_deg
            window_deg = (theta0_in + lo, theta0_in + hi)
            window = solver.AttitudeWindow(r(window_deg[0]), r(window_deg[1]))
        else:
            window_deg = (-math.inf, math.inf)
            window = solver.AttitudeWindow.free()
        theta0_fin = r(goal_theta0) if window is None else 0.0
        goal: solver.Configuration
        if g.elbow[j] == 0:
            goal = solver.JointConfig(theta0_fin, r(float(g.theta1_deg[j])), r(float(g.theta2_deg[j])))
        else:
            elbow = 1 if g.elbow[j] > 0 else -1
            goal = solver.EndEffectorConfig(theta0_fin, float(g.x_m[j]), float(g.y_m[j]), elbow)
        return Case(i, j, start, goal, window, goal_theta0, window_deg, delta)


def _in_annulus(system: solver.System, x: FloatArray, y: FloatArray) -> npt.NDArray[np.bool_]:
    k = system.coefficients
    radius = np.hypot(x, y)
    inside: npt.NDArray[np.bool_] = (radius >= k.r_min * (1.0 - _REACH_TOL) - 1e-12) & (
        radius <= k.r_max * (1.0 + _REACH_TOL)
    )
    return inside


def _annulus_text(system: solver.System) -> str:
    k = system.coefficients
    return f"the reachable annulus R_min = {k.r_min:.6g} m <= r <= R_max = {k.r_max:.6g} m"


def _grid_poses(
    field: str, grid: EndEffectorGrid | JointGrid, theta0: FloatArray, system: solver.System
) -> Poses:
    """The poses of a grid: θ0 outermost, then x (θ1), then y (θ2)."""
    if isinstance(grid, JointGrid):
        t0, t1, t2 = (
            m.ravel()
            for m in np.meshgrid(
                theta0, axis_values(grid.theta1_deg), axis_values(grid.theta2_deg), indexing="ij"
            )
        )
        return Poses.joint(t0, t1, t2)
    x, y = (m.ravel() for m in np.meshgrid(axis_values(grid.x_m), axis_values(grid.y_m), indexing="ij"))
    inside = _in_annulus(system, x, y)
    if not inside.any():
        raise AtlasSpecError(
            f"{field}: none of the {x.size} grid points lies in {_annulus_text(system)}; "
            "move the grid (x_m, y_m) into the workspace"
        )
    if not inside.all():
        if not grid.skip_outside:
            bad = int(np.flatnonzero(~inside)[0])
            raise AtlasSpecError(
                f"{field}: {int((~inside).sum())} of the {x.size} grid points lie outside "
                f"{_annulus_text(system)}, e.g. ({x[bad]:.6g}, {y[bad]:.6g}) m at r = "
                f"{math.hypot(x[bad], y[bad]):.6g} m; shrink the grid or set skip_outside: true"
            )
        x, y = x[inside], y[inside]
    t0 = np.repeat(theta0, x.size)
    xs, ys = np.tile(x, theta0.size), np.tile(y, theta0.size)
    elbow = np.full(xs.size, grid.elbow.sign, dtype=np.int8)
    return Poses.end_effector(t0, xs, ys, elbow)


def _list_poses(field: str, configs: list[object], system: solver.System) -> Poses:
    n = len(configs)
    columns = {name: np.full(n, math.nan) for name in ("theta0", "theta1", "theta2", "x", "y")}
    elbow = np.zeros(n, dtype=np.int8)
    for i, config in enumerate(configs):
        columns["theta0"][i] = getattr(config, "theta0_deg", math.nan)
        if isinstance(config, EndEffectorConfiguration | EndEffectorPoint):
            columns["x"][i], columns["y"][i] = config.end_effector_m
            elbow[i] = config.elbow.sign
            if not _in_annulus(system, columns["x"][i : i + 1], columns["y"][i : i + 1])[0]:
                raise AtlasSpecError(
                    f"{field}.configurations[{i}].end_effector_m: {list(config.end_effector_m)} lies "
                    f"outside {_annulus_text(system)}"
                )
        else:
            columns["theta1"][i] = getattr(config, "theta1_deg")  # noqa: B009
            columns["theta2"][i] = getattr(config, "theta2_deg")  # noqa: B009
    c = columns
    return Poses(c["theta0"], c["theta1"], c["theta2"], c["x"], c["y"], elbow)


def build_cases(spec: AtlasSpec) -> Cases:
    """The cases of ``spec``, checked against its system before any work starts.

    Raises :class:`AtlasSpecError` for a system the solver refuses and for grid points or listed
    positions outside the reachable annulus (unless the grid says ``skip_outside``)."""
    try:
        system = to_system(spec.system)
        limits = to_limits(spec.compute.limits) if isinstance(spec.compute, PlanCompute) else solver.Limits()
    except ApiProblem as problem:
        fields = "; ".join(f"{e.field}: {e.message}" for e in problem.errors or []) or problem.detail
        raise AtlasSpecError(fields) from None
    start = spec.start
    if isinstance(start, StartList):
        starts = _list_poses("start", list(start.configurations), system)
    else:
        assert isinstance(start, StartEndEffectorGrid | StartJointGrid)
        starts = _grid_poses("start", start, axis_values(start.theta0_deg), system)
    goal = spec.goal
    if isinstance(goal, GoalList):
        goals = _list_poses("goal", list(goal.configurations), system)
    else:
        goals = _grid_poses("goal", goal, np.asarray([math.nan]), system)
    attitude = spec.attitude
    # One target per Δθ0 of a delta axis; a window or a free attitude is one target.
    targets = axis_values(attitude.delta_theta0_deg) if isinstance(attitude, DeltaAttitude) else np.zeros(1)
    return Cases(spec, system, starts, goals, targets, limits)


@lru_cache(maxsize=4)
def cases_for(spec_json: str) -> Cases:
    """The cases of a spec given as JSON (cached: a worker rebuilds them once per spec)."""
    return build_cases(AtlasSpec.model_validate_json(spec_json))
