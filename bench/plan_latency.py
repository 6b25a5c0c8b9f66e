"""In-process latency of solver.feasibility and solver.plan, next to the dense b4 scan in the same run.

Every latency is also given as a ratio to ``plan_fixed_b4`` (evaluate and sample one plan of a given
b4, no optimiser) measured in the same run, with the targets of issue 9: every objective with the
paper family <= 10x, feasibility <= 3x (also with θ0_fin free: ``feasibility_free_attitude``, whose
report carries the exact θ0_fin range), the (8, 4) family's min_peak_torque <= 100x. The mean IPOPT
iterations per request are printed too: unlike times, they do not depend on the machine's load.

Cases: the paper's examples A and B and a fixed seeded set of 100 random requests (random endpoints on
the Table 1 system, θ0_fin inside the single-step range so that every objective has a single-step
answer). The baseline is what the optimiser replaces: a dense scan of 2000 b4 values over the feasible
interval, each evaluated by the core (peak torque on the core's grid).

Multi-cycle rows: example A's arm with Δθ0 = 180° and 300° (beyond the tight bounds, so ``auto`` plans
cycles), each objective (min_time under |τ| <= (5, 2) N m), and min_torque_squared with ``refine``.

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
    objectives = {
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
    for name, kw in objectives.items():
        lat, iters = [], []
        for s, g in family_cases if name.startswith("family") else cases:
            t0 = time.perf_counter()
            res = solver.plan(s, g, **request(kw, s, g))  # type: ignore[arg-type]
            lat.append(time.perf_counter() - t0)
            failures += not res.success
            iters.append(res.solver.iterations if res.solver is not None else 0)
        results[f"plan_{name}"] = summary(lat)
        # IPOPT iterations per request: deterministic, so a change shows even on a busy machine
        iterations[f"plan_{name}"] = float(np.mean(iters))
    results["mean_ipopt_iterations"] = iterations
    scan = [timed(partial(dense_scan, s, g)) for s, g in cases[: 2 + args.scan_cases]]
    results["baseline_dense_scan"] = summary(scan)
    base = float(np.median(scan))
    plan_med = results["plan_min_peak_torque"]["median_ms"] / 1e3  # type: ignore[index]
    results["speedup_min_peak_torque_vs_scan"] = base / plan_med
    results["plan_failures"] = failures
    cycles, cycle_failures = multi_cycle_rows(args.cycle_repeats, args.refine_repeats)
    results.update(cycles)
    unit = results["plan_fixed_b4"]["median_ms"]  # type: ignore[index]
    targets = {"feasibility": 3.0, "feasibility_free_attitude": 3.0, "plan_family_8_4_min_peak_torque": 100.0}
    print(f"{'call':<34}{'median ms':>10}{'p95 ms':>9}{'n':>5}{'x fixed_b4':>11}{'target':>8}{'iters':>7}")
    for key, val in list(results.items()):
        if isinstance(val, dict) and "median_ms" in val:
            ratio = val["median_ms"] / unit
            target = targets.get(
                key, 10.0 if key.startswith("plan_") and key != "plan_fixed_b4" else math.nan
            )
            results[f"ratio_{key}"] = ratio
            its = iterations.get(key, math.nan)
            print(f"{key:<34}{val['median_ms']:>10.2f}{val['p95_ms']:>9.2f}{val['n']:>5}{ratio:>11.1f}"
                  f"{target:>8.0f}{its:>7.1f}")  # fmt: skip
    print(f"plan(min_peak_torque) is {results['speedup_min_peak_torque_vs_scan']:.0f}x faster than the scan")
    results["cycles_failures"] = cycle_failures
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2))
    print(f"failed multi-cycle plans per row: {cycle_failures}")
    print(f"failed plans: {failures}; written to {args.out}")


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
