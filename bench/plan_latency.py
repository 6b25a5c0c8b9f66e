"""In-process latency of solver.feasibility and solver.plan, next to the dense b4 scan in the same run.

Every latency is also given as a ratio to ``plan_fixed_b4`` (evaluate and sample one plan of a given
b4, no optimiser) measured in the same run, with the targets of issue 9: every objective with the
paper family <= 10x, feasibility <= 3x (also with θ0_fin free: ``feasibility_free_attitude``, whose
report carries the exact θ0_fin range), the (8, 4) family's min_peak_torque <= 100x. The mean IPOPT
iterations per request are printed too: unlike times, they do not depend on the machine's load. So does
the ``paired`` column less than the ratio of medians: each plan's time over that of the same request's
fixed_b4 plan timed right before it (the median of three runs: the first runs on the caches the previous
plan left cold, 0.74 ms against 0.57 ms on the (8, 4) family's requests, which made their paired ratio
flatter the plan by a quarter), the median over the requests (the machine's speed can drift by 10%
during a run, between the fixed_b4 row and the others).

Cases: the paper's examples A and B and a fixed seeded set of 100 random requests (random endpoints on
the Table 1 system, θ0_fin inside the single-step range so that every objective has a single-step
answer). The baseline is what the optimiser replaces: a dense scan of 2000 b4 values over the feasible
interval, each evaluated by the core (peak torque on the core's grid).

Multi-cycle rows: example A's arm with Δθ0 = 180° and 300° (beyond the tight bounds, so ``auto`` plans
cycles), each objective (min_time under |τ| <= (5, 2) N m), and min_torque_squared with ``refine``.

Joint-range rows (issue 12, target: a limited plan within 2x of the same plan without limits): the
same requests and objectives with a q2 range, each request's endpoint q2 hull widened by 10° on each
side within its branch (for example A exactly the issue's [20°, 100°]), so that it binds wherever the
unlimited step swings the elbow further; the same with a q1 range instead (``limited_q1_*``), each
request's endpoint q1 hull (the goal's at the window's centre) widened by 1° on each side, so that it
binds wherever the unlimited step's q1 goes more than 1° beyond its ends (or, in a window, θ0_fin more
than 1° outwards of the centre); and example A with θ0_fin in [-10°, 10°] and a binding q1 range
[-65°, 90°] (its unlimited min_peak_torque plan ends at q1 = -70°), the two timed alternately.
``ratio_limited_*`` are the medians over the same requests, limited over unlimited; ``*_paired`` the
median of per-request ratios (each limited request timed right after the same one without limits),
``*_paired_planned`` that over the requests the limited plan succeeds on; ``limited_failures`` and
``limited_q1_failures`` count refusals.

Run: ``.venv/bin/python bench/plan_latency.py [--requests 100] [--out bench/results/plan_latency.json]``.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np

import solver
from solver import JointConfig, Limits, Objective, SingleStepProblem, resolve_endpoints
from solver.segments import Trajectory

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import EXAMPLES, random_requests

TABLE1 = solver.System.table1()


def dense_scan(start: JointConfig, goal: JointConfig, n: int = 2000) -> float:
    """The baseline: best peak torque over n values of b4 across the LP's feasible interval."""
    s, g = resolve_endpoints(TABLE1, start, goal)
    rep = solver.feasibility(TABLE1, start, goal)
    assert rep.single_step.b4_range is not None
    prob = SingleStepProblem(TABLE1, s, g)
    best = math.inf
    for b4 in np.linspace(rep.single_step.b4_range.lo, rep.single_step.b4_range.hi, n):
        if prob.certificate(float(b4), g.theta0).satisfied:
            tau, _ = Trajectory((prob.segment(float(b4), g.theta0, 10.0),)).peaks()
            best = min(best, max(tau))
    return best


def timed(fn: Callable[[], object], repeat: int = 1) -> float:
    """Median wall time of fn over ``repeat`` calls [s]."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def summary(samples: list[float]) -> dict[str, float]:
    """Median and p95 in milliseconds."""
    arr = np.array(samples) * 1e3
    return {"median_ms": float(np.median(arr)), "p95_ms": float(np.percentile(arr, 95)), "n": int(arr.size)}


def main() -> None:
    """Run the benchmark, print a table, write JSON."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--requests", type=int, default=100)
    parser.add_argument("--scan-cases", type=int, default=10, help="random cases also timed with the scan")
    parser.add_argument("--cycle-repeats", type=int, default=15, help="timed runs per multi-cycle row")
    parser.add_argument(
        "--refine-repeats", type=int, default=3, help="timed runs per refined multi-cycle row"
    )
    parser.add_argument("--family-cases", type=int, default=20, help="random cases also planned with (8, 4)")
    parser.add_argument("--out", type=Path, default=Path("bench/results/plan_latency.json"))
    args = parser.parse_args()
    cases = list(EXAMPLES.values()) + random_requests(args.requests, seed=7)
    objectives: dict[str, dict[str, object]] = {
        "min_peak_torque": {"objective": Objective.MIN_PEAK_TORQUE},
        "min_torque_squared": {"objective": Objective.MIN_TORQUE_SQUARED},
        "min_time": {"objective": Objective.MIN_TIME, "limits": Limits(torque=(1.0, 1.0))},
    }
    objectives["min_peak_torque_window"] = {"objective": Objective.MIN_PEAK_TORQUE, "window": 0.1}
    objectives["family_8_4_min_peak_torque"] = {"objective": Objective.MIN_PEAK_TORQUE, "u_degree": 8,
                                                "w_extra": 4}  # fmt: skip
    family_cases = cases[: 2 + args.family_cases]

    def request(kw: dict[str, object], start: JointConfig, goal: JointConfig) -> dict[str, object]:
        out = dict(kw)
        half = out.pop("window", None)
        if isinstance(half, float):
            out["goal_attitude"] = solver.AttitudeWindow(goal.theta0 - half, goal.theta0 + half)
        return out

    b4s = []
    for start, goal in cases:  # warm up (builds every cached LP and NLP once) and the b4 of fixed_b4
        res = solver.plan(start, goal)
        assert res.plan is not None and res.plan.b4 is not None
        b4s.append(res.plan.b4)
    for start, goal in cases[:3]:
        solver.feasibility(TABLE1, start, goal)
        for kw in objectives.values():
            solver.plan(start, goal, **request(kw, start, goal))  # type: ignore[arg-type]
    fixed = [timed(partial(solver.plan, s, g, objective=Objective.FIXED_B4, b4=b4))
             for (s, g), b4 in zip(cases, b4s, strict=True)]  # fmt: skip
    feas = [timed(partial(solver.feasibility, TABLE1, s, g)) for s, g in cases]
    free = solver.AttitudeWindow.free()  # θ0_fin free: the report's exact θ0_fin range, both ends
    feas_free = [timed(partial(solver.feasibility, TABLE1, s, g, goal_attitude=free)) for s, g in cases]
    results: dict[str, object] = {
        "cases": len(cases),
        "plan_fixed_b4": summary(fixed),
        "feasibility": summary(feas),
        "feasibility_free_attitude": summary(feas_free),
    }
    failures = 0
    iterations: dict[str, float] = {}
    paired: dict[str, float] = {}
    for name, kw in objectives.items():
        lat, iters, ratios = [], [], []
        for (s, g), b4 in zip(family_cases if name.startswith("family") else cases, b4s, strict=False):
            # the same request's fixed_b4 plan right before: a ratio that a change of the machine's
            # speed during the run does not move
            floor = timed(partial(solver.plan, s, g, objective=Objective.FIXED_B4, b4=b4), repeat=3)
            t0 = time.perf_counter()
            res = solver.plan(s, g, **request(kw, s, g))  # type: ignore[arg-type]
            lat.append(time.perf_counter() - t0)
            ratios.append(lat[-1] / floor)
            failures += not res.success
            iters.append(res.solver.iterations if res.solver is not None else 0)
        results[f"plan_{name}"] = summary(lat)
        paired[f"plan_{name}"] = float(np.median(ratios))
        # IPOPT iterations per request: deterministic, so a change shows even on a busy machine
        iterations[f"plan_{name}"] = float(np.mean(iters))
    results["mean_ipopt_iterations"] = iterations
    results["paired_ratio_to_fixed_b4"] = paired
    scan = [timed(partial(dense_scan, s, g)) for s, g in cases[: 2 + args.scan_cases]]
    results["baseline_dense_scan"] = summary(scan)
    base = float(np.median(scan))
    plan_med = results["plan_min_peak_torque"]["median_ms"] / 1e3  # type: ignore[index]
    results["speedup_min_peak_torque_vs_scan"] = base / plan_med
    results["plan_failures"] = failures
    results.update(limited_rows(cases, family_cases, objectives, request, results))
    cycles, cycle_failures = multi_cycle_rows(args.cycle_repeats, args.refine_repeats)
    results.update(cycles)
    unit = results["plan_fixed_b4"]["median_ms"]  # type: ignore[index]
    targets = {"feasibility": 3.0, "feasibility_free_attitude": 3.0, "plan_family_8_4_min_peak_torque": 100.0}
    print(f"{'call':<34}{'median ms':>10}{'p95 ms':>9}{'n':>5}{'x fixed_b4':>11}{'target':>8}{'iters':>7}"
          f"{'paired':>8}")  # fmt: skip
    for key, val in list(results.items()):
        if isinstance(val, dict) and "median_ms" in val:
            ratio = val["median_ms"] / unit
            unlimited = key.startswith("plan_") and not key.startswith(("plan_limited", "plan_A_window"))
            target = targets.get(key, 10.0 if unlimited and key != "plan_fixed_b4" else math.nan)
            results[f"ratio_{key}"] = ratio
            its = iterations.get(key, math.nan)
            pair = paired.get(key, math.nan)
            print(f"{key:<34}{val['median_ms']:>10.2f}{val['p95_ms']:>9.2f}{val['n']:>5}{ratio:>11.1f}"
                  f"{target:>8.0f}{its:>7.1f}{pair:>8.1f}")  # fmt: skip
    print(f"plan(min_peak_torque) is {results['speedup_min_peak_torque_vs_scan']:.0f}x faster than the scan")
    for key, val in results.items():
        if key.startswith("ratio_limited_"):
            print(f"{key:<48}{val:>7.2f}  (target <= 2)")
    print(f"limited plans refused: q2 {results['limited_failures']}, q1 {results['limited_q1_failures']}")
    results["cycles_failures"] = cycle_failures
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2))
    print(f"failed multi-cycle plans per row: {cycle_failures}")
    print(f"failed plans: {failures}; written to {args.out}")


def q2_hull_range(
    start: JointConfig, goal: JointConfig, widen: float = math.radians(10.0)
) -> tuple[float, float]:
    """The endpoints' q2 hull widened by ``widen`` [rad] on each side, within their elbow branch."""
    q_a, q_b = start.theta2 - start.theta1, goal.theta2 - goal.theta1
    lo, hi = min(q_a, q_b) - widen, max(q_a, q_b) + widen
    return (max(lo, 0.0), min(hi, math.pi)) if q_a > 0.0 else (max(lo, -math.pi), min(hi, 0.0))


def q1_hull_range(
    start: JointConfig, goal: JointConfig, widen: float = math.radians(1.0)
) -> tuple[float, float]:
    """The endpoints' q1 hull (the goal's at its θ0, a window's centre) widened by ``widen`` [rad]."""
    q_a, q_b = start.theta1 - start.theta0, goal.theta1 - goal.theta0
    return min(q_a, q_b) - widen, max(q_a, q_b) + widen


def limited_rows(
    cases: list[tuple[JointConfig, JointConfig]],
    family_cases: list[tuple[JointConfig, JointConfig]],
    objectives: dict[str, dict[str, object]],
    request: Callable[[dict[str, object], JointConfig, JointConfig], dict[str, object]],
    results: dict[str, object],
) -> dict[str, object]:
    """The joint-range rows (see the module docstring) and their ratios to the unlimited rows."""
    out: dict[str, object] = {}
    failed = {"q2": 0, "q1": 0}

    def limited(kw: dict[str, object], s: JointConfig, g: JointConfig, kind: str) -> dict[str, object]:
        req = request(kw, s, g)
        base = req.get("limits")
        torque = base.torque if isinstance(base, Limits) else None
        if kind == "q2":
            req["limits"] = Limits(torque=torque, q2=q2_hull_range(s, g))
        else:
            req["limits"] = Limits(torque=torque, q1=q1_hull_range(s, g))
        return req

    for kind, tag in (("q2", ""), ("q1", "q1_")):
        for name, kw in objectives.items():
            group = family_cases if name.startswith("family") else cases
            for s, g in group[:3]:  # warm up the limited NLPs
                solver.plan(s, g, **limited(kw, s, g, kind))  # type: ignore[arg-type]
            lat, pairs, kept = [], [], []
            for s, g in group:  # each limited request right after the same one without limits
                free_s = timed(partial(solver.plan, s, g, **request(kw, s, g)))  # type: ignore[arg-type]
                t0 = time.perf_counter()
                res = solver.plan(s, g, **limited(kw, s, g, kind))  # type: ignore[arg-type]
                lat.append(time.perf_counter() - t0)
                pairs.append(lat[-1] / free_s)
                if res.success:
                    kept.append(pairs[-1])
                failed[kind] += not res.success
            row = f"limited_{tag}{name}"
            out[f"plan_{row}"] = summary(lat)
            free = results[f"plan_{name}"]["median_ms"]  # type: ignore[index]
            out[f"ratio_{row}"] = out[f"plan_{row}"]["median_ms"] / free  # type: ignore[index]
            # per request, limited over unlimited (interleaved): all requests, and those a plan keeps
            out[f"ratio_{row}_paired"] = float(np.median(pairs))
            out[f"ratio_{row}_paired_planned"] = float(np.median(kept)) if kept else math.nan
    start, goal = EXAMPLES["A"]
    window = solver.AttitudeWindow(math.radians(-10.0), math.radians(10.0))
    q1 = Limits(q1=(math.radians(-65.0), math.radians(90.0)))
    calls = {tag: partial(solver.plan, start, goal, goal_attitude=window, limits=lim)
             for tag, lim in (("free", Limits()), ("q1", q1))}  # fmt: skip
    times: dict[str, list[float]] = {tag: [] for tag in calls}
    for call in calls.values():
        call()
        failed["q1"] += not call().success
    for _ in range(15):  # interleaved: each q1 plan right after the free one
        for tag, call in calls.items():
            times[tag].append(timed(call))
    for tag in calls:
        out[f"plan_A_window_{tag}"] = summary(times[tag])
    out["ratio_limited_A_window_q1"] = (
        out["plan_A_window_q1"]["median_ms"] / out["plan_A_window_free"]["median_ms"]  # type: ignore[index]
    )
    out["ratio_limited_A_window_q1_paired"] = float(
        np.median(np.asarray(times["q1"]) / np.asarray(times["free"]))
    )
    out["limited_failures"] = failed["q2"]
    out["limited_q1_failures"] = failed["q1"]
    return out


def multi_cycle_rows(repeats: int, refine_repeats: int) -> tuple[dict[str, object], dict[str, int]]:
    """Latency of multi-cycle plans (example A's arm, Δθ0 = 180° and 300°, each objective and refine)
    and the failures per row (a refinement that fails keeps the stop-and-go plan: counted here)."""
    start, goal = EXAMPLES["A"]
    variants: dict[str, dict[str, object]] = {
        "min_peak_torque": {"objective": Objective.MIN_PEAK_TORQUE},
        "min_torque_squared": {"objective": Objective.MIN_TORQUE_SQUARED},
        "min_time": {"objective": Objective.MIN_TIME, "limits": Limits(torque=(5.0, 2.0))},
        "min_torque_squared_refine": {"objective": Objective.MIN_TORQUE_SQUARED, "refine": True},
    }
    out: dict[str, object] = {}
    failed: dict[str, int] = {}
    for delta in (180.0, 300.0):
        far = JointConfig(start.theta0 + math.radians(delta), goal.theta1, goal.theta2)
        for name, kw in variants.items():
            solver.plan(start, far, **kw)  # type: ignore[arg-type]  # warm up (the collocation NLP)
            lat = []
            for _ in range(refine_repeats if "refine" in name else repeats):
                t0 = time.perf_counter()
                res = solver.plan(start, far, **kw)  # type: ignore[arg-type]
                lat.append(time.perf_counter() - t0)
                ok = res.success and res.plan is not None and res.plan.method is solver.Method.MULTI_STEP
                ok = ok and (res.refinement is None or res.refinement.converged)
                key = f"{delta:.0f}deg_{name}"
                failed[key] = failed.get(key, 0) + (not ok)
            out[f"cycles_{delta:.0f}deg_{name}"] = summary(lat)
    return out, failed


if __name__ == "__main__":
    main()
