"""The one-screen summaries ``ffplan`` prints for a plan and for a feasibility report."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from schemas import FeasibilityResponse, PlanRequest, PlanResponse

__all__ = ["deg", "feasibility_summary", "plan_summary"]


def deg(value: float | None, digits: int = 3) -> str:
    """An angle in degrees with ``digits`` decimals (no "-0"); "–" for None."""
    if value is None:
        return "–"
    text = f"{value:.{digits}f}"
    if text.startswith("-") and float(text) == 0.0:
        text = text[1:]
    return f"{text}°"


def _span(pair: Sequence[float] | None, digits: int = 2) -> str:
    return f"[{deg(pair[0], digits)}, {deg(pair[1], digits)}]" if pair else "–"


def _rows(rows: Sequence[tuple[str, str]]) -> str:
    width = max(len(k) for k, _ in rows)
    return "".join(f"{k.ljust(width)}  {v}\n" for k, v in rows)


def plan_summary(request: PlanRequest, plan: PlanResponse) -> str:
    """The one-screen summary of a plan: method, b4, θ0_fin, peaks, certificate, solver."""
    theta0_in = plan.trajectory.theta0_deg[0]
    delta = plan.theta0_final_deg - theta0_in
    tau, rate = plan.peak_torque_nm, plan.peak_joint_rate_deg_s
    cert = plan.certificate
    exact = " (exact)" if cert.exact else ""
    steps = " → ".join(f"{s.kind} {s.duration_s:.3g} s" for s in plan.segments)
    if len(plan.segments) > 3:  # a multi-step plan: the count of each kind
        kinds = [s.kind for s in plan.segments]
        steps = f"{len(kinds)}: " + ", ".join(f"{kinds.count(k)} {k}" for k in dict.fromkeys(kinds))
    cycles = (
        f"{plan.cycles}, turning the base by " + ", ".join(deg(r, 2) for r in plan.cycle_rotation_deg)
        if plan.cycles
        else "0"
    )
    s = plan.solver
    rows = [
        ("status", plan.status),
        ("method", plan.method),
        ("objective", request.objective.value),
        ("steps", steps),
        ("cycles", cycles),
        ("duration", f"{plan.duration_s:.6g} s"),
        ("b4", f"{plan.b4:.6g}" if plan.b4 is not None else f"– ({plan.method.replace('_', '-')} plan)"),
        ("θ0_fin", f"{deg(plan.theta0_final_deg)}  (θ0_in {deg(theta0_in)}, Δθ0 {deg(delta)})"),
        ("bounds Δθ0", f"tight {_span(plan.bounds_deg.tight)}, paper {_span(plan.bounds_deg.paper)}"),
        ("peak torque", f"|τ1| = {tau[0]:.4g} N m, |τ2| = {tau[1]:.4g} N m"),
        ("peak rate", f"|q̇1| = {rate[0]:.4g} deg/s, |q̇2| = {rate[1]:.4g} deg/s"),
        ("certificate", f"cos q2 ∈ [{cert.x_min:.6g}, {cert.x_max:.6g}]{exact}: |x| <= 1 holds"),
        ("solver", f"{s.name} ({s.status}), {s.iterations} iterations, {s.solve_time_ms:.3g} ms"),
    ]
    margins = _margins(plan)
    if margins:
        rows.append(("margins", margins))
    if plan.refinement is not None and not plan.refinement.converged:
        rows.append(("refinement", f"not converged ({plan.refinement.message}): the unrefined plan"))
    return _rows(rows)


def _margins(plan: PlanResponse) -> str:
    """The smallest distances to the given ranges and the keep-out circle ('' when none is given)."""
    m = plan.margins
    parts = [
        f"{name} {deg(value)}" for name, value in (("q1", m.q1_deg), ("q2", m.q2_deg)) if value is not None
    ]
    if m.keep_out_m is not None:
        parts.append(f"keep-out {m.keep_out_m:.4g} m")
    return ", ".join(parts) + " (smallest distance to each limit)" if parts else ""


def feasibility_summary(report: FeasibilityResponse) -> str:
    """The one-screen summary of a feasibility report: verdict, bounds and what one step reaches."""
    single = report.single_step
    bounds = report.bounds_deg
    delta = report.delta_theta0_deg
    b4 = f"[{single.b4_range[0]:.6g}, {single.b4_range[1]:.6g}]" if single.b4_range else "–"
    return _rows(
        [
            ("verdict", report.verdict),
            ("reason", report.reason),
            ("Δθ0 requested", deg(delta) if delta is not None else "free"),
            ("within bounds", "yes" if report.within_bounds else "no"),
            ("tight bounds", _span(bounds.tight) if bounds else "–"),
            ("paper bounds", _span(bounds.paper) if bounds else "–"),
            ("Δθ1, Δq2", f"{deg(report.delta_theta1_deg)}, {deg(report.delta_q2_deg)}"),
            ("one step θ0_fin", _span(single.theta0_final_range_deg)),
            ("feasible b4", b4),
            ("three steps", "feasible" if report.three_step.feasible else "not feasible"),
            ("cycles", _cycles(report)),
        ]
    )


def _cycles(report: FeasibilityResponse) -> str:
    multi = report.multi_step
    if multi.max_rotation_per_cycle_deg is None:
        return "not allowed"
    per = f"at most {deg(multi.max_rotation_per_cycle_deg, 2)} per cycle"
    return f"{multi.cycles} needed ({per})" if multi.cycles is not None else f"cannot reach ({per})"
