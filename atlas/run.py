"""Running an atlas on Dask: chunks of cases mapped over the workers, each written by its worker.

The client sends each task the spec (as JSON) and a chunk index, nothing else; the worker rebuilds
the chunk's cases, asks the solver, writes the chunk's Parquet file and returns a few counts. So the
client's memory does not grow with the atlas, and a chunk lost with a dying worker is simply run again
by Dask (its file is written once, atomically, under its index's name). The output directory must be
visible to every worker (a shared file system on a multi-machine cluster).
"""

from __future__ import annotations

import os
import time
import uuid
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import pyarrow.parquet as pq
from distributed import Client, Future, LocalCluster, as_completed

from app.version import VERSION
from atlas.cases import Cases, build_cases, cases_for
from atlas.compute import chunk_table, outcome_column, schema_for
from atlas.spec import AtlasSpec, AtlasSpecError
from atlas.store import (
    chunk_path,
    existing_chunks,
    metadata_for,
    prepare,
    remove_temporaries,
    spec_digest,
    write_chunk,
)

__all__ = [
    "DEFAULT_MAX_CASES",
    "AtlasSummary",
    "ChunkResult",
    "Progress",
    "check_size",
    "local_client",
    "run_atlas",
    "run_chunk",
]

#: Largest atlas run without confirmation (``confirm=True``, ``ffplan atlas --yes``).
DEFAULT_MAX_CASES = 200_000


@dataclass(frozen=True)
class ChunkResult:
    """What a worker reports for one chunk: its index, case count, outcome counts, the task's wall time
    and the worker process's CPU time meanwhile [s], and whether it computed the chunk (False: the
    file was already there)."""

    index: int
    cases: int
    outcomes: dict[str, int]
    seconds: float
    cpu_seconds: float
    computed: bool


@dataclass(frozen=True)
class Progress:
    """Where a run stands: cases and chunks done (skipped ones included) of the totals, time [s]."""

    cases_done: int
    cases_total: int
    chunks_done: int
    chunks_total: int
    cases_run: int
    elapsed: float

    @property
    def rate(self) -> float:
        """Cases computed per second in this run (skipped chunks excluded)."""
        return self.cases_run / self.elapsed if self.elapsed > 0 else 0.0

    @property
    def eta(self) -> float:
        """Seconds left at the current rate (NaN before the first chunk)."""
        left = self.cases_total - self.cases_done
        return left / self.rate if self.rate > 0 else (0.0 if left == 0 else float("nan"))


@dataclass(frozen=True)
class AtlasSummary:
    """The outcome of a run: cases, chunks run and skipped, outcome counts, wall time [s], and the wall
    and CPU time [s] the workers' tasks spent on the chunks run (summed over the tasks)."""

    out: Path
    cases: int
    chunks: int
    chunks_run: int
    chunks_skipped: int
    outcome_column: str
    outcomes: dict[str, int] = field(default_factory=dict)
    wall_time: float = 0.0
    cases_run: int = 0
    task_cpu_time: float = 0.0
    task_time: float = 0.0

    @property
    def cases_per_second(self) -> float:
        """Cases computed per second of wall time in this run."""
        return self.cases_run / self.wall_time if self.wall_time > 0 else 0.0


def run_chunk(spec_json: str, index: int, out: str, version: str) -> ChunkResult:
    """Compute and write chunk ``index`` (the Dask task). A chunk already on disk is only counted."""
    started, cpu = time.perf_counter(), time.process_time()
    cases = cases_for(spec_json)
    column = outcome_column(cases)
    path = chunk_path(Path(out), index)
    computed = not path.exists()
    if computed:
        table = chunk_table(cases, cases.chunk_range(index))
        table = table.replace_schema_metadata(metadata_for(spec_json, version))
        write_chunk(Path(out), index, table)
    else:
        table = pq.read_table(path, columns=[column])
    counts = Counter(table.column(column).to_pylist())
    wall, cpu = time.perf_counter() - started, time.process_time() - cpu
    return ChunkResult(index, table.num_rows, dict(counts), wall, cpu, computed)


def check_size(cases: Cases, max_cases: int, confirm: bool) -> None:
    """Refuse an atlas of more than ``max_cases`` cases unless ``confirm``."""
    if cases.count > max_cases and not confirm:
        s, g, t = cases.shape
        raise AtlasSpecError(
            f"the atlas has {cases.count} cases ({s} starts × {g} goals × {t} attitude targets), more than "
            f"the maximum of {max_cases} run without confirmation; pass --yes (confirm=True) to run it"
        )


@contextmanager
def local_client(workers: int | None = None) -> Iterator[Client]:
    """A client of a new local cluster: ``workers`` single-threaded processes (default: one per core),
    on 127.0.0.1 only; closed on exit."""
    n = workers if workers is not None else os.cpu_count() or 1
    with (
        LocalCluster(
            n_workers=n,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address="127.0.0.1:0",  # its HTTP server on a free loopback port, never 8787
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def _counted(out: Path, column: str, indices: set[int]) -> Counter[str]:
    counts: Counter[str] = Counter()
    for index in sorted(indices):
        counts.update(pq.read_table(chunk_path(out, index), columns=[column]).column(column).to_pylist())
    return counts


def run_atlas(
    spec: AtlasSpec,
    out: Path | str,
    client: Client | None = None,
    *,
    workers: int | None = None,
    max_cases: int = DEFAULT_MAX_CASES,
    confirm: bool = False,
    progress: Callable[[Progress], None] | None = None,
) -> AtlasSummary:
    """Run the atlas of ``spec`` into the directory ``out``; returns the summary of the run.

    Every check of the spec (against the system, the size limit ``max_cases`` unless ``confirm``, the
    output directory) runs before any work starts and raises :class:`AtlasSpecError`. Chunks already
    in ``out`` (a rerun of the same spec) are skipped. Without ``client``, a local cluster of
    ``workers`` processes runs the chunks and is closed afterwards. ``progress`` is called after each
    chunk; an exception it raises (or an interrupt) cancels the chunks not yet finished and propagates.
    """
    out = Path(out)
    cases = build_cases(spec)
    check_size(cases, max_cases, confirm)
    spec_json = spec.canonical_json()
    prepare(out, spec_json, VERSION, schema_for(cases), cases.count, cases.chunks)
    if client is None:
        with local_client(workers) as local:
            return _run(cases, spec_json, out, local, progress)
    return _run(cases, spec_json, out, client, progress)


def _run(
    cases: Cases, spec_json: str, out: Path, client: Client, progress: Callable[[Progress], None] | None
) -> AtlasSummary:
    started = time.perf_counter()
    column = outcome_column(cases)
    done = existing_chunks(out) & set(range(cases.chunks))
    outcomes = _counted(out, column, done)
    todo = [i for i in range(cases.chunks) if i not in done]
    cases_done = sum(len(cases.chunk_range(i)) for i in done)
    cases_run = 0
    task_cpu = task_wall = 0.0
    chunks_done = len(done)
    # Keep a few chunks per worker in flight: enough to keep workers busy, few to cancel on interrupt.
    in_flight = max(2, 2 * len(client.scheduler_info(n_workers=-1).get("workers", {})) + 2)
    token = f"{spec_digest(spec_json)[:12]}-{uuid.uuid4().hex[:8]}"
    pending = iter(todo)

    live: set[Future[ChunkResult]] = set()

    def submit(index: int) -> Future[ChunkResult]:
        future = client.submit(run_chunk, spec_json, index, str(out), VERSION, key=f"atlas-{token}-{index}")
        live.add(future)
        return future

    queue = as_completed([submit(i) for _, i in zip(range(in_flight), pending, strict=False)])
    try:
        for future in queue:
            result: ChunkResult = future.result()
            live.discard(future)
            future.release()
            outcomes.update(result.outcomes)
            cases_done += result.cases
            cases_run += result.cases
            task_cpu += result.cpu_seconds
            task_wall += result.seconds
            chunks_done += 1
            following = next(pending, None)
            if following is not None:
                queue.add(submit(following))
            if progress is not None:
                elapsed = time.perf_counter() - started
                progress(Progress(cases_done, cases.count, chunks_done, cases.chunks, cases_run, elapsed))
    except BaseException:
        client.cancel(list(live))
        raise
    remove_temporaries(out)  # every chunk is written: what is left is from writes that were lost
    return AtlasSummary(
        out=out,
        cases=cases.count,
        chunks=cases.chunks,
        chunks_run=len(todo),
        chunks_skipped=len(done),
        outcome_column=column,
        outcomes=dict(sorted(outcomes.items())),
        wall_time=time.perf_counter() - started,
        cases_run=cases_run,
        task_cpu_time=task_cpu,
        task_time=task_wall,
    )
