"""How close to the true optimum: the paper's family, the richer families and the free-form refinement.

For examples A and B and a fixed seeded set of random requests (Table 1 system, T = 10 s, objective
min ∫(τ1² + τ2²) dt, θ0_fin fixed inside the single-step range), one run measures:

- the paper's family (``solver.plan``, quartic u, quintic w),
- the richer families (``solver.plan`` with ``u_degree``, ``w_extra``; (8, 4) is the largest and,
  the families being nested, the best; (6, 2) is shown as a middle one),
- the refinement (``solver.refine.refine``, warm-started from the (8, 4) plan),

each as its cost (∫τ² on the core's dense grid, :meth:`Trajectory.effort`) over the reference optimum
(``FINE`` below, as ``tests/solver/reference_optimum.py``: the same collocation on a fine mesh, IPOPT
to 1e-12), next to
median wall times: ``total`` is the whole call (endpoints, feasibility, paper warm start, NLP, certificate,
sampling), ``nlp`` IPOPT's time inside it. The refinement's total includes its warm start (the (8, 4)
plan). Each time is the median of ``--repeats`` calls after a warm-up (the NLPs are built once, before
timing). Targets (issue 6): a richer-family plan within 10% of the optimum in <= 20 ms median; the
refinement within 1% in <= 500 ms median.

Run: ``.venv/bin/python bench/optimality.py [--requests 20] [--repeats 3]``; prints a table and writes
``bench/results/optimality.json``.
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
from typing import Any, TypeVar

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

import solver  # noqa: E402
from solver import JointConfig, Objective, resolve_endpoints  # noqa: E402
from solver.families import FamilyShape  # noqa: E402
from solver.refine import RefineSettings, refine  # noqa: E402
from solver.segments import Trajectory  # noqa: E402

#: The reference mesh (as tests/solver/reference_optimum.py): 160 intervals of 4 Radau points, IPOPT to
#: 1e-12; bench/ does not import from tests/.
FINE = RefineSettings(intervals=160, degree=4, tol=1e-12, max_iter=500, max_cpu_time=120.0)

sys.path.insert(0, str(Path(__file__).resolve().parent))
from cases import EXAMPLES, random_requests  # noqa: E402

TABLE1 = solver.System.table1()
DURATION = 10.0
BEST = FamilyShape(8, 4)
MIDDLE = FamilyShape(6, 2)
T = TypeVar("T")


def timed(call: Callable[[], T], repeats: int) -> tuple[list[T], float]:
    """The results of ``repeats`` timed calls (after one untimed call) and their median wall time [s]."""
    call()
    results, times = [], []
    for _ in range(repeats):
        began = time.perf_counter()
        results.append(call())
        times.append(time.perf_counter() - began)
    return results, statistics.median(times)


def measure(name: str, start: JointConfig, goal: JointConfig, repeats: int) -> dict[str, Any]:
    """One request: costs (ratios to the reference optimum) and times of every method."""
    s, g = resolve_endpoints(TABLE1, start, goal)
    row: dict[str, Any] = {"case": name}
    papers, t_paper = timed(lambda: solver.plan(s, g, objective=Objective.MIN_TORQUE_SQUARED), repeats)
    paper = papers[-1]
    if paper.plan is None:
        return {**row, "status": paper.status.value}
    row["paper"] = {
        "cost": paper.plan.trajectory.effort(),
        "total_s": t_paper,
        "nlp_s": statistics.median(p.solver.solve_time for p in papers),
    }
    best_traj: Trajectory | None = None
    for label, shape in (("middle", MIDDLE), ("best", BEST)):
        call = partial(
            solver.plan,
            s,
            g,
            objective=Objective.MIN_TORQUE_SQUARED,
            u_degree=shape.u_degree,
            w_extra=shape.w_extra,
        )
        families, t_total = timed(call, repeats)  # the request path: solver.plan with a richer family
        result = families[-1]
        if result.plan is None:
            row[label] = {"status": result.status.value}
            continue
        row[label] = {
            "shape": [shape.u_degree, shape.w_extra],
            "cost": result.plan.trajectory.effort(),
            "total_s": t_total,
            "nlp_s": statistics.median(r.solver.solve_time for r in families),
            "iterations": result.solver.iterations,
        }
        if label == "best":
            best_traj = result.plan.trajectory
            t_best = t_total
    if best_traj is None:
        return row
    warm = best_traj
    outs, t_refine = timed(lambda: refine(TABLE1, s, g, warm, duration=DURATION), repeats)
    out = outs[-1]
    if out.segment is None:
        row["refined"] = {"status": out.status.value}
        return row
    refined = Trajectory((out.segment,))
    row["refined"] = {
        "cost": refined.effort(),
        "nlp_cost": out.cost,
        "total_s": t_refine + t_best,
        "refine_s": t_refine,
        "nlp_s": statistics.median(o.stats.solve_time for o in outs),
        "iterations": out.stats.iterations,
        "certificate_ok": bool(out.certificate and out.certificate.satisfied),
    }
    began = time.perf_counter()
    ref = refine(TABLE1, s, g, refined, duration=DURATION, settings=FINE)
    row["reference"] = {"cost": ref.cost, "status": ref.status.value, "solve_s": time.perf_counter() - began}
    for label in ("paper", "middle", "best", "refined"):
        if "cost" in row.get(label, {}):
            row[label]["ratio"] = row[label]["cost"] / ref.cost
    return row


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """Medians and extremes of the ratios and times per method, over the requests with a reference."""
    done = [row for row in rows if "reference" in row and row["reference"]["status"] == "ok"]
    out: dict[str, Any] = {"requests": len(rows), "with_reference": len(done)}
    for label in ("paper", "middle", "best", "refined"):
        ratios = [row[label]["ratio"] for row in done if "ratio" in row.get(label, {})]
        totals = [row[label]["total_s"] for row in done if "total_s" in row.get(label, {})]
        nlps = [row[label]["nlp_s"] for row in done if "nlp_s" in row.get(label, {})]
        if not ratios:
            continue
        out[label] = {
            "ratio_median": statistics.median(ratios),
            "ratio_max": max(ratios),
            "ratio_min": min(ratios),
            "within_10pct": sum(q <= 1.10 for q in ratios),
            "within_1pct": sum(q <= 1.01 for q in ratios),
            "total_ms_median": 1e3 * statistics.median(totals),
            "nlp_ms_median": 1e3 * statistics.median(nlps),
            "n": len(ratios),
        }
    refine_only = [row["refined"]["refine_s"] for row in done if "refine_s" in row.get("refined", {})]
    if refine_only:
        out["refined"]["refine_only_ms_median"] = 1e3 * statistics.median(refine_only)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--requests", type=int, default=20)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results" / "optimality.json")
    args = parser.parse_args()
    cases = [(name, *pair) for name, pair in EXAMPLES.items()]
    cases += [(f"R{i:02d}", *pair) for i, pair in enumerate(random_requests(args.requests, seed=6))]
    measure("warm-up", *EXAMPLES["A"], repeats=1)  # builds every NLP before anything is timed
    began = time.perf_counter()
    rows = [measure(name, start, goal, args.repeats) for name, start, goal in cases]
    summary = summarise(rows)
    summary["wall_s"] = time.perf_counter() - began
    header = (
        f"{'case':6} {'paper':>8} {'(6,2)':>8} {'(8,4)':>8} {'refined':>8}   {'ms: paper':>9} {'(8,4)':>7} "
    )
    print(header + f"{'(8,4) nlp':>9} {'refine':>7}   optimum")
    for row in rows:
        if "reference" not in row:
            print(f"{row['case']:6} skipped: {row.get('status', 'no plan')}")
            continue

        def q(label: str, row: dict[str, Any] = row) -> str:
            return f"{row[label]['ratio']:8.4f}" if "ratio" in row.get(label, {}) else f"{'-':>8}"

        def ms(label: str, key: str, row: dict[str, Any] = row) -> float:
            return 1e3 * float(row.get(label, {}).get(key, math.nan))

        print(f"{row['case']:6} {q('paper')} {q('middle')} {q('best')} {q('refined')}   "
              f"{ms('paper', 'total_s'):9.1f} {ms('best', 'total_s'):7.1f} {ms('best', 'nlp_s'):9.1f} "
              f"{ms('refined', 'refine_s'):7.1f}   {row['reference']['cost']:.6g}")  # fmt: skip
    print()
    for label in ("paper", "middle", "best", "refined"):
        s = summary.get(label)
        if s is None:
            continue
        counts = f"within 10%: {s['within_10pct']}/{s['n']}, within 1%: {s['within_1pct']}/{s['n']}"
        print(f"{label:8} cost/optimum median {s['ratio_median']:.4f} (range {s['ratio_min']:.4f}-"
              f"{s['ratio_max']:.4f}; {counts}); median time {s['total_ms_median']:.1f} ms "
              f"(IPOPT {s['nlp_ms_median']:.1f} ms)")  # fmt: skip
    if "refined" in summary:
        print(f"refined: the refinement alone {summary['refined']['refine_only_ms_median']:.1f} ms median "
              "(the total above includes its (8, 4) warm start)")  # fmt: skip
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"summary": summary, "rows": rows}, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
