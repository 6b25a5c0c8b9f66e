"""Atlases run on a two-worker local cluster: every row is the solver's own answer for that case, every
case is written exactly once (a killed worker, an interrupted run), and a rerun runs only what is missing."""

from __future__ import annotations

import json
import math
import os
import signal
import time
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from distributed import Client

import solver
from app.version import VERSION
from atlas import AtlasSpecError, Progress, build_cases, load, load_dataset, run_atlas
from atlas.store import existing_chunks
from tests.atlas.conftest import FEASIBILITY_SPEC, PLAN_SPEC, case_inputs, spec_of

TOL = 1e-9


def _close(a: float, b: float) -> bool:
    return (math.isnan(a) and math.isnan(b)) or a == b or abs(a - b) <= TOL


def _check_every_case_once(frame: pd.DataFrame, count: int) -> None:
    assert frame["case"].tolist() == list(range(count))


@pytest.fixture(scope="module")
def feasibility_atlas(client: Client, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Any]:
    """The feasibility atlas, run once, uninterrupted."""
    out = tmp_path_factory.mktemp("atlas") / "feasibility"
    summary = run_atlas(spec_of(FEASIBILITY_SPEC), out, client)
    return out, summary


def test_feasibility_rows_equal_the_solver_alone(feasibility_atlas: tuple[Path, Any]) -> None:
    out, summary = feasibility_atlas
    frame = load(out)
    cases = build_cases(spec_of(FEASIBILITY_SPEC))
    _check_every_case_once(frame, cases.count)
    assert summary.cases == cases.count == len(frame)
    assert summary.chunks_run == summary.chunks == math.ceil(cases.count / 16)
    assert sum(summary.outcomes.values()) == cases.count
    assert summary.outcomes == frame["verdict"].value_counts().to_dict()
    assert len(set(frame["verdict"])) >= 2, "the sample should hold more than one verdict"
    rng = np.random.default_rng(20261216)
    system = solver.System.table1()
    for index in rng.choice(len(frame), size=30, replace=False):
        row = frame.iloc[int(index)]
        start, goal, window = case_inputs(row)
        report = solver.feasibility(system, start, goal, goal_attitude=window)
        assert row.verdict == report.verdict.value
        assert bool(row.within_bounds) == report.within_bounds
        d = math.degrees
        expected = {
            "tight_lo_deg": d(report.bounds.tight.lo),
            "tight_hi_deg": d(report.bounds.tight.hi),
            "paper_lo_deg": d(report.bounds.paper.lo),
            "paper_hi_deg": d(report.bounds.paper.hi),
            "delta_theta1_deg": d(report.delta_theta1),
            "delta_q2_deg": d(report.delta_q2),
        }
        t, b = report.single_step.theta0_final_range, report.single_step.b4_range
        expected |= {
            "theta0_fin_lo_deg": d(t.lo) if t else math.nan,
            "theta0_fin_hi_deg": d(t.hi) if t else math.nan,
            "b4_lo": b.lo if b else math.nan,
            "b4_hi": b.hi if b else math.nan,
        }
        for name, value in expected.items():
            assert _close(float(row[name]), value), (int(row.case), name, row[name], value)


def test_dataset_metadata_holds_the_spec_and_version(feasibility_atlas: tuple[Path, Any]) -> None:
    out, _ = feasibility_atlas
    spec = spec_of(FEASIBILITY_SPEC)
    files = sorted(out.glob("chunk-*.parquet"))
    meta = pq.read_schema(files[0]).metadata
    assert json.loads(meta[b"ffplan.atlas.spec"]) == json.loads(spec.canonical_json())
    assert meta[b"ffplan.version"].decode() == VERSION
    manifest = json.loads((out / "_atlas.json").read_text())
    assert manifest["ffplan_version"] == VERSION and manifest["cases"] == build_cases(spec).count
    assert load_dataset(out).count_rows() == manifest["cases"]


def test_plan_rows_equal_the_solver_alone(client: Client, tmp_path: Path) -> None:
    spec = spec_of(PLAN_SPEC)
    summary = run_atlas(spec, tmp_path / "plan", client)
    frame = load(tmp_path / "plan")
    _check_every_case_once(frame, 8)
    assert summary.outcome_column == "status"
    assert "ok" in summary.outcomes
    for row in frame.itertuples():
        start, goal, window = case_inputs(row)
        result = solver.plan(start, goal, duration=10.0, objective=solver.Objective.MIN_PEAK_TORQUE,
                             goal_attitude=window, samples=201)  # fmt: skip
        assert row.status == result.status.value
        if not result.success:
            assert math.isnan(row.peak_torque_nm)
            continue
        p = result.plan
        assert p is not None
        assert row.method == p.method.value
        for name, value in {
            "peak_tau1_nm": p.peak_torque[0],
            "peak_tau2_nm": p.peak_torque[1],
            "peak_torque_nm": max(p.peak_torque),
            "effort_n2m2s": p.effort,
            "theta0_fin_deg": math.degrees(p.theta0_final),
            "duration_s": p.duration,
            "b4": p.b4 if p.b4 is not None else math.nan,
        }.items():
            assert _close(float(getattr(row, name)), value), (row.case, name, getattr(row, name), value)


def test_a_worker_killed_mid_run_loses_and_duplicates_nothing(client: Client, tmp_path: Path) -> None:
    spec = spec_of(FEASIBILITY_SPEC | {"chunk_size": 8})
    killed: list[int] = []

    def kill_a_busy_worker(progress: Progress) -> None:
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if busy:
            pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)

    summary = run_atlas(spec, tmp_path / "killed", client, progress=kill_a_busy_worker)
    assert killed, "no worker was busy when the first chunks finished"
    count = build_cases(spec).count
    frame = load(tmp_path / "killed")
    _check_every_case_once(frame, count)
    assert summary.cases == count and sum(summary.outcomes.values()) == count
    assert sorted(existing_chunks(tmp_path / "killed")) == list(range(summary.chunks))
    # A write cut short by the kill leaves only a hidden temporary file, removed at the end of the run.
    assert not [p for p in (tmp_path / "killed").iterdir() if p.name.endswith(".tmp")]
    client.wait_for_workers(2, timeout=60)  # the nanny restarts it: later tests have both again


class _Stop(Exception):
    """Raised by the progress callback to interrupt a run."""


def _executing(dask_worker: Any) -> int:
    return len(dask_worker.state.executing)


def _quiet(client: Client, timeout: float = 60.0) -> None:
    """Wait until no worker runs a task: a cancelled chunk already started still finishes (whole)."""
    deadline = time.monotonic() + timeout
    while any(client.processing().values()) or any(client.run(_executing).values()):
        assert time.monotonic() < deadline, "the cluster did not go quiet"
        time.sleep(0.1)


def test_an_interrupted_run_resumes_with_only_the_missing_chunks(
    client: Client, tmp_path: Path, feasibility_atlas: tuple[Path, Any]
) -> None:
    spec = spec_of(FEASIBILITY_SPEC)
    out = tmp_path / "resumed"

    def stop_after_three(progress: Progress) -> None:
        if progress.chunks_done >= 3:
            raise _Stop

    with pytest.raises(_Stop):
        run_atlas(spec, out, client, progress=stop_after_three)
    _quiet(client)
    written = existing_chunks(out)
    total = build_cases(spec).chunks
    assert 3 <= len(written) < total
    summary = run_atlas(spec, out, client)
    assert summary.chunks_skipped == len(written)
    assert summary.chunks_run == total - len(written)
    assert summary.cases_run == sum(
        len(build_cases(spec).chunk_range(i)) for i in range(total) if i not in written
    )
    resumed, uninterrupted = load(out), load(feasibility_atlas[0])
    pd.testing.assert_frame_equal(resumed, uninterrupted, check_exact=False, rtol=1e-12, atol=1e-12)
    again = run_atlas(spec, out, client)  # nothing left to run
    assert (again.chunks_run, again.chunks_skipped) == (0, total)
    assert again.outcomes == summary.outcomes


def test_another_spec_is_refused_in_an_existing_atlas(feasibility_atlas: tuple[Path, Any]) -> None:
    out, _ = feasibility_atlas
    before = sorted(out.iterdir())
    other = spec_of(FEASIBILITY_SPEC | {"chunk_size": 32})
    with pytest.raises(AtlasSpecError, match="another spec"):
        run_atlas(other, out)
    assert sorted(out.iterdir()) == before
