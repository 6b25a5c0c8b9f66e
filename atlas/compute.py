"""One chunk of an atlas: each case asked of the solver alone, the summary numbers as one Arrow table.

Columns: the inputs (``case``, start and goal poses in the spec's units, the attitude target), then per
``feasibility`` case the verdict, the tight and paper bounds on Δθ0, the single-step θ0_fin range and b4
interval, or per ``plan`` case the status, method, b4, θ0_fin, peak torques and rates, ∫τ² and the
duration. Angles in degrees, units in the column names; NaN where a value does not exist. A case the
solver refuses as input (say, an unreachable pose) is a row with its ``error`` code and verdict
``infeasible`` (feasibility) or status ``error`` (plan).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from typing import Any

import pyarrow as pa

import solver
from atlas.cases import Case, Cases
from atlas.spec import PlanCompute

__all__ = ["INPUT_FIELDS", "chunk_table", "outcome_column", "schema_for"]

_F64, _I8, _STR, _BOOL = pa.float64(), pa.int8(), pa.string(), pa.bool_()

#: The input columns, in every atlas.
INPUT_FIELDS: list[tuple[str, pa.DataType]] = [
    ("case", pa.int64()),
    ("start_theta0_deg", _F64),
    ("start_theta1_deg", _F64),
    ("start_theta2_deg", _F64),
    ("start_x_m", _F64),
    ("start_y_m", _F64),
    ("start_elbow", _I8),
    ("goal_theta1_deg", _F64),
    ("goal_theta2_deg", _F64),
    ("goal_x_m", _F64),
    ("goal_y_m", _F64),
    ("goal_elbow", _I8),
    ("delta_theta0_deg", _F64),
    ("goal_theta0_deg", _F64),
    ("goal_window_lo_deg", _F64),
    ("goal_window_hi_deg", _F64),
]

_FEASIBILITY_FIELDS: list[tuple[str, pa.DataType]] = [
    ("verdict", _STR),
    ("within_bounds", _BOOL),
    ("tight_lo_deg", _F64),
    ("tight_hi_deg", _F64),
    ("paper_lo_deg", _F64),
    ("paper_hi_deg", _F64),
    ("delta_theta1_deg", _F64),
    ("delta_q2_deg", _F64),
    ("single_step_status", _STR),
    ("theta0_fin_lo_deg", _F64),
    ("theta0_fin_hi_deg", _F64),
    ("theta0_fin_width_deg", _F64),
    ("b4_lo", _F64),
    ("b4_hi", _F64),
    ("error", _STR),
]

_PLAN_FIELDS: list[tuple[str, pa.DataType]] = [
    ("status", _STR),
    ("method", _STR),
    ("tight_lo_deg", _F64),
    ("tight_hi_deg", _F64),
    ("b4", _F64),
    ("theta0_fin_deg", _F64),
    ("peak_tau1_nm", _F64),
    ("peak_tau2_nm", _F64),
    ("peak_torque_nm", _F64),
    ("peak_q1_rate_deg_s", _F64),
    ("peak_q2_rate_deg_s", _F64),
    ("effort_n2m2s", _F64),
    ("duration_s", _F64),
    ("error", _STR),
]

_NAN = math.nan


def schema_for(cases: Cases) -> pa.Schema:
    """The Arrow schema of an atlas of ``cases`` (without metadata)."""
    fields = _PLAN_FIELDS if isinstance(cases.spec.compute, PlanCompute) else _FEASIBILITY_FIELDS
    return pa.schema([pa.field(n, t) for n, t in INPUT_FIELDS + fields])


def outcome_column(cases: Cases) -> str:
    """The column the summary counts: ``status`` for plans, ``verdict`` for feasibility."""
    return "status" if isinstance(cases.spec.compute, PlanCompute) else "verdict"


def _inputs(cases: Cases, index: int, case: Case) -> dict[str, Any]:
    i, j = case.start_row, case.goal_row
    s, g = cases.starts, cases.goals
    return {
        "case": index,
        "start_theta0_deg": float(s.theta0_deg[i]),
        "start_theta1_deg": float(s.theta1_deg[i]),
        "start_theta2_deg": float(s.theta2_deg[i]),
        "start_x_m": float(s.x_m[i]),
        "start_y_m": float(s.y_m[i]),
        "start_elbow": int(s.elbow[i]),
        "goal_theta1_deg": float(g.theta1_deg[j]),
        "goal_theta2_deg": float(g.theta2_deg[j]),
        "goal_x_m": float(g.x_m[j]),
        "goal_y_m": float(g.y_m[j]),
        "goal_elbow": int(g.elbow[j]),
        "delta_theta0_deg": case.delta_theta0_deg,
        "goal_theta0_deg": case.goal_theta0_deg,
        "goal_window_lo_deg": case.window_deg[0],
        "goal_window_hi_deg": case.window_deg[1],
    }


def _feasibility_row(cases: Cases, case: Case) -> dict[str, Any]:
    d = math.degrees
    try:
        report = solver.feasibility(cases.system, case.start, case.goal, goal_attitude=case.window)
    except solver.InputError as error:
        row: dict[str, Any] = {name: _NAN for name, _ in _FEASIBILITY_FIELDS}
        return row | {
            "verdict": "infeasible",
            "within_bounds": False,
            "single_step_status": "",
            "error": error.code,
        }
    single = report.single_step
    t_range, b_range = single.theta0_final_range, single.b4_range
    b = report.bounds
    return {
        "verdict": report.verdict.value,
        "within_bounds": report.within_bounds,
        "tight_lo_deg": d(b.tight.lo),
        "tight_hi_deg": d(b.tight.hi),
        "paper_lo_deg": d(b.paper.lo),
        "paper_hi_deg": d(b.paper.hi),
        "delta_theta1_deg": d(report.delta_theta1),
        "delta_q2_deg": d(report.delta_q2),
        "single_step_status": single.status.value,
        "theta0_fin_lo_deg": d(t_range.lo) if t_range is not None else _NAN,
        "theta0_fin_hi_deg": d(t_range.hi) if t_range is not None else _NAN,
        "theta0_fin_width_deg": d(t_range.hi - t_range.lo) if t_range is not None else _NAN,
        "b4_lo": b_range.lo if b_range is not None else _NAN,
        "b4_hi": b_range.hi if b_range is not None else _NAN,
        "error": "",
    }


def _plan_row(cases: Cases, case: Case) -> dict[str, Any]:
    compute = cases.spec.compute
    assert isinstance(compute, PlanCompute)
    d = math.degrees
    try:
        result = solver.plan(
            case.start,
            case.goal,
            system=cases.system,
            duration=compute.duration_s,
            objective=compute.objective,
            b4=compute.b4,
            method=compute.method,
            limits=cases.limits,
            goal_attitude=case.window,
            samples=2,  # the summary numbers do not depend on the samples
            u_degree=compute.u_degree,
            w_extra=compute.w_extra,
        )
    except solver.InputError as error:
        row: dict[str, Any] = {name: _NAN for name, _ in _PLAN_FIELDS}
        return row | {"status": "error", "method": "", "error": error.code}
    row = {
        "status": result.status.value,
        "method": "",
        "tight_lo_deg": d(result.bounds.tight.lo),
        "tight_hi_deg": d(result.bounds.tight.hi),
        "error": "",
    }
    p = result.plan
    if not result.success or p is None:
        return {name: _NAN for name, _ in _PLAN_FIELDS} | row
    return row | {
        "method": p.method.value,
        "b4": p.b4 if p.b4 is not None else _NAN,
        "theta0_fin_deg": d(p.theta0_final),
        "peak_tau1_nm": p.peak_torque[0],
        "peak_tau2_nm": p.peak_torque[1],
        "peak_torque_nm": max(p.peak_torque),
        "peak_q1_rate_deg_s": d(p.peak_joint_rate[0]),
        "peak_q2_rate_deg_s": d(p.peak_joint_rate[1]),
        "effort_n2m2s": p.effort,
        "duration_s": p.duration,
    }


def chunk_table(cases: Cases, indices: Iterable[int]) -> pa.Table:
    """The rows of the cases ``indices``, each computed by the solver alone, as an Arrow table."""
    schema = schema_for(cases)
    columns: dict[str, list[Any]] = {name: [] for name in schema.names}
    row_of = _plan_row if isinstance(cases.spec.compute, PlanCompute) else _feasibility_row
    for index in indices:
        case = cases.case(index)
        row = _inputs(cases, index, case) | row_of(cases, case)
        for name, value in row.items():
            columns[name].append(value)
    return pa.table(columns, schema=schema)
