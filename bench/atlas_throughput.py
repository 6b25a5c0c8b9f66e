"""Atlas throughput on Dask against a serial loop in one process, and the client's memory on a long run.

Feasibility cases: the start disc of the Table 1 workspace (an end-effector grid, points outside the
annulus dropped) × one goal × ten Δθ0 targets from −100° to 80°, so every verdict occurs. The baseline is
the loop a user would write: ``solver.feasibility`` (or ``solver.plan``) for each case, in this process,
on a uniform sample of the same cases (``--serial-cases``). The Dask runs are ``atlas.run_atlas`` on a
``LocalCluster`` of 1 and of 2 single-threaded worker processes, each warmed by a tiny atlas first (the
serial loop is warmed likewise). Reported: cases per second, the Dask overhead per case with one worker
(target <= 10% of the serial cost), the speed-up with two workers (target >= 1.7x), and the client
process's resident memory during a ``--memory-cases`` run (target: flat).

Run: ``.venv/bin/python bench/atlas_throughput.py [--cases 100000] [--plan-cases 2000]
[--memory-cases 1000000]`` (results also in ``bench/results/atlas.json``). Timings on a shared machine
are noisy: compare ratios.
(Not ``bench/atlas.py``: a script of that name would shadow the ``atlas`` package it measures.)
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

import solver
from atlas import AtlasSpec, Progress, build_cases, local_client, run_atlas
from atlas.cases import Cases
from atlas.run import run_chunk


def rss_mb() -> float:
    """This process's resident memory now [MB] (Linux: /proc/self/statm)."""
    pages = int(Path("/proc/self/statm").read_text().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def disc_to_one_goal(n: int) -> dict[str, Any]:
    """Start and goal sets: an n × n grid over the workspace disc (points outside dropped) to one goal."""
    square = {"lo": -1.85, "hi": 1.85, "n": n}
    start = {"kind": "end_effector_grid", "x_m": square, "y_m": square, "elbow": "positive"}
    return {
        "start": start | {"skip_outside": True},
        "goal": {"kind": "joint_grid", "theta1_deg": -60.0, "theta2_deg": 30.0},
    }


def feasibility_spec(cases: int, chunk_size: int) -> AtlasSpec:
    """About ``cases`` feasibility cases (the grid is rounded up; the report gives the exact count)."""
    per_start = 10
    n = max(2, math.ceil(math.sqrt(cases / per_start / 0.78)))  # the disc keeps ~78% of the square
    body = {
        **disc_to_one_goal(n),
        "attitude": {"kind": "delta", "delta_theta0_deg": {"lo": -100.0, "hi": 80.0, "n": per_start}},
        "chunk_size": chunk_size,
    }
    return AtlasSpec.model_validate(body)


def plan_spec(cases: int, chunk_size: int) -> AtlasSpec:
    """About ``cases`` plan cases (min_peak_torque, 10 s) with a ±20° window on the final attitude."""
    n = max(2, math.ceil(math.sqrt(cases / 0.78)))
    body = {
        **disc_to_one_goal(n),
        "attitude": {"kind": "window", "delta_theta0_window_deg": [-20.0, 20.0]},
        "compute": {"kind": "plan", "objective": "min_peak_torque", "duration_s": 10.0},
        "chunk_size": chunk_size,
    }
    return AtlasSpec.model_validate(body)


def serial(cases: Cases, sample: int) -> dict[str, float]:
    """The loop a user would write, on a uniform sample of the cases: seconds per case."""
    compute = cases.spec.compute
    plan = compute.kind == "plan"

    def one(index: int) -> None:
        case = cases.case(index)
        try:
            if plan:
                solver.plan(case.start, case.goal, system=cases.system, duration=10.0,
                            objective=solver.Objective.MIN_PEAK_TORQUE, goal_attitude=case.window,
                            samples=2)  # fmt: skip
            else:
                solver.feasibility(cases.system, case.start, case.goal, goal_attitude=case.window)
        except solver.InputError:
            pass

    for i in range(min(20, cases.count)):  # warm-up: imports, LP and NLP construction
        one(i)
    # A seeded random sample: a stride could fall on a few of the attitude targets only.
    rng = np.random.default_rng(20261216)
    indices = sorted(int(i) for i in rng.choice(cases.count, size=sample, replace=False))
    started, cpu = time.perf_counter(), time.process_time()
    for i in indices:
        one(i)
    seconds, cpu = time.perf_counter() - started, time.process_time() - cpu
    n = len(indices)
    return {
        "cases": n,
        "seconds": seconds,
        "per_case_ms": 1e3 * seconds / n,
        "cpu_per_case_ms": 1e3 * cpu / n,
    }


def in_process(cases: Cases, repeats: int = 3) -> float:
    """CPU per case of a worker's chunk path (``run_chunk``: cases, solver, rows, Parquet) over the
    serial loop, on the same cases, alternating, in this process: the atlas's own cost, without Dask."""
    spec_json = cases.spec.canonical_json()
    index = cases.chunks // 2
    chunk = cases.chunk_range(index)
    serial_cpu = path_cpu = 0.0
    for _ in range(repeats):
        cpu = time.process_time()
        for i in chunk:
            c = cases.case(i)
            try:
                if cases.spec.compute.kind == "plan":
                    solver.plan(c.start, c.goal, system=cases.system, duration=10.0, goal_attitude=c.window,
                                objective=solver.Objective.MIN_PEAK_TORQUE, samples=2)  # fmt: skip
                else:
                    solver.feasibility(cases.system, c.start, c.goal, goal_attitude=c.window)
            except solver.InputError:
                pass
        serial_cpu += time.process_time() - cpu
        with tempfile.TemporaryDirectory() as tmp:
            cpu = time.process_time()
            run_chunk(spec_json, index, tmp, "bench")
            path_cpu += time.process_time() - cpu
    return path_cpu / serial_cpu - 1.0


def _warm(client: Any, spec: AtlasSpec) -> None:
    """A tiny atlas of the same kind, so that every worker has imported and built its solvers."""
    body = spec.model_dump(mode="json") | {"chunk_size": 5}
    body["start"] = body["start"] | {"x_m": {"lo": 0.5, "hi": 1.5, "n": 4}, "y_m": [0.0, 0.5, 1.0]}
    with tempfile.TemporaryDirectory() as tmp:
        run_atlas(AtlasSpec.model_validate(body), Path(tmp) / "warm", client, confirm=True)


def on_dask(spec: AtlasSpec, workers: int) -> dict[str, Any]:
    """``run_atlas`` on a fresh local cluster of ``workers`` processes (warmed first)."""
    with local_client(workers) as client, tempfile.TemporaryDirectory() as tmp:
        _warm(client, spec)
        summary = run_atlas(spec, Path(tmp) / "atlas", client, confirm=True)
    return {
        "workers": workers,
        "cases": summary.cases,
        "chunks": summary.chunks,
        "seconds": summary.wall_time,
        "per_case_ms": 1e3 * summary.wall_time / summary.cases,
        "cases_per_s": summary.cases_per_second,
        "task_cpu_per_case_ms": 1e3 * summary.task_cpu_time / summary.cases,
        "scheduling_overhead": summary.wall_time * workers / summary.task_time - 1.0,
        "outcomes": summary.outcomes,
    }


def memory_run(cases: int, workers: int, chunk_size: int) -> dict[str, Any]:
    """The client process's resident memory [MB] through a long run (sampled after every chunk)."""
    spec = feasibility_spec(cases, chunk_size)
    samples: list[tuple[int, float]] = []

    def sample(p: Progress) -> None:
        samples.append((p.cases_done, rss_mb()))
        if len(samples) % max(1, p.chunks_total // 10) == 0:
            print(f"  memory run: {p.cases_done}/{p.cases_total} cases, {p.elapsed:.0f} s, "
                  f"client RSS {samples[-1][1]:.1f} MB", flush=True)  # fmt: skip

    with local_client(workers) as client, tempfile.TemporaryDirectory() as tmp:
        _warm(client, spec)
        before = rss_mb()
        summary = run_atlas(spec, Path(tmp) / "atlas", client, confirm=True, progress=sample)
    tenth = max(1, len(samples) // 10)
    early = max(rss for _, rss in samples[:tenth])
    return {
        "cases": summary.cases,
        "chunks": summary.chunks,
        "seconds": summary.wall_time,
        "cases_per_s": summary.cases_per_second,
        "rss_before_mb": before,
        "rss_max_first_tenth_mb": early,
        "rss_max_mb": max(rss for _, rss in samples),
        "rss_end_mb": samples[-1][1],
        "growth_after_first_tenth_mb": max(rss for _, rss in samples) - early,
    }


def main() -> int:
    """Run the benchmark and print its table."""
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--cases", type=int, default=100_000, help="feasibility cases (default 100000; 0 skips)"
    )
    parser.add_argument("--serial-cases", type=int, default=20_000, help="serial sample (default 20000)")
    parser.add_argument("--plan-cases", type=int, default=2000, help="plan cases (default 2000; 0 skips)")
    parser.add_argument("--memory-cases", type=int, default=1_000_000, help="memory run; 0 skips it")
    parser.add_argument("--chunk-size", type=int, default=2000, help="cases per chunk (default 2000)")
    parser.add_argument("--out", type=Path, default=Path("bench/results/atlas.json"))
    args = parser.parse_args()
    report: dict[str, Any] = {"cpu_count": os.cpu_count(), "load_average_start": os.getloadavg()}
    for kind, make, count in (
        ("feasibility", feasibility_spec, args.cases),
        ("plan", plan_spec, args.plan_cases),
    ):
        if count <= 0:
            continue
        spec = make(count, args.chunk_size if kind == "feasibility" else max(50, args.chunk_size // 10))
        cases = build_cases(spec)
        base = serial(cases, min(args.serial_cases, cases.count))
        one, two = on_dask(spec, 1), on_dask(spec, 2)
        report[kind] = {
            "cases": cases.count,
            "serial": base,
            "dask_1": one,
            "dask_2": two,
            "overhead_1_worker": one["per_case_ms"] / base["per_case_ms"] - 1.0,
            "atlas_path_overhead_in_process": in_process(cases),
            "cpu_overhead_per_case": one["task_cpu_per_case_ms"] / base["cpu_per_case_ms"] - 1.0,
            "speedup_2_workers_vs_serial": base["per_case_ms"] / two["per_case_ms"],
            "speedup_2_vs_1_worker": one["seconds"] / two["seconds"],
        }
        r = report[kind]
        print(f"{kind}: {cases.count} cases (chunks of {spec.chunk_size}); serial sample {base['cases']}")
        print(f"  serial       {base['per_case_ms']:.3f} ms/case  {1e3 / base['per_case_ms']:8.1f} cases/s"
              f"  (CPU {base['cpu_per_case_ms']:.3f} ms/case)")  # fmt: skip
        for name, d in (("dask 1 worker", one), ("dask 2 workers", two)):
            rate = f"{d['per_case_ms']:.3f} ms/case  {d['cases_per_s']:8.1f} cases/s"
            cpu = f"task CPU {d['task_cpu_per_case_ms']:.3f} ms/case"
            print(f"  {name:<15}{rate}  ({d['seconds']:.1f} s; {cpu})")
        print(
            f"  overhead, 1 worker: {100 * r['overhead_1_worker']:+.1f}% of the serial cost (target <= 10%); "
            f"task CPU over serial CPU per case {100 * r['cpu_overhead_per_case']:+.1f}%"
        )
        print(
            f"  chunk path in process (same cases, CPU): {100 * r['atlas_path_overhead_in_process']:+.1f}%; "
            f"Dask scheduling (wall × workers over the tasks' wall): 1 worker "
            f"{100 * one['scheduling_overhead']:+.1f}%, 2 workers {100 * two['scheduling_overhead']:+.1f}%"
        )
        print(f"  speed-up, 2 workers: {r['speedup_2_workers_vs_serial']:.2f}x serial, "
              f"{r['speedup_2_vs_1_worker']:.2f}x one worker (target >= 1.7x)")  # fmt: skip
    if args.memory_cases > 0:
        m = memory_run(args.memory_cases, 2, args.chunk_size)
        report["memory"] = m
        print(f"memory: {m['cases']} cases in {m['chunks']} chunks, {m['seconds']:.0f} s")
        print(
            f"  client RSS before {m['rss_before_mb']:.0f} MB, max over the first tenth "
            f"{m['rss_max_first_tenth_mb']:.0f} MB, max {m['rss_max_mb']:.0f} MB, "
            f"end {m['rss_end_mb']:.0f} MB "
            f"(growth after the first tenth {m['growth_after_first_tenth_mb']:+.1f} MB)"
        )
    report["load_average_end"] = os.getloadavg()
    start, end = report["load_average_start"], report["load_average_end"]
    print(f"load average (1, 5, 15 min) at the start {start}, at the end {end}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2) + "\n", encoding="utf-8")
    print(f"written to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
