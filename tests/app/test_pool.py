"""The solver threads (app.pool.SolverPool): answers, failures, the time limit and shut-down.

The routes await every solve through ``SolverPool.run``; these tests hold its one thread busy with an
event so that what queues behind it is known, not timed.
"""

from __future__ import annotations

import asyncio
import threading

import pytest

from app.errors import ApiProblem
from app.pool import SolverPool


def test_run_answers_and_raises_in_the_loop() -> None:
    pool = SolverPool(2, 30.0)

    async def main() -> None:
        assert await pool.run(lambda a, b: a + b, 2, b=3) == 5
        assert await pool.run(threading.current_thread) is not threading.current_thread()
        with pytest.raises(ValueError, match="bad"):
            await pool.run(lambda: (_ for _ in ()).throw(ValueError("bad")))

    try:
        asyncio.run(main())
    finally:
        pool.shutdown()


def test_a_call_queued_past_its_limit_is_answered_503_and_never_starts() -> None:
    pool = SolverPool(1, 0.2)
    release = threading.Event()
    running = threading.Event()
    started: list[str] = []

    def busy() -> str:
        started.append("busy")
        running.set()
        release.wait(10.0)
        return "busy"

    async def main() -> None:
        first = asyncio.ensure_future(pool.run(busy))
        await asyncio.sleep(0)
        assert await asyncio.to_thread(running.wait, 10.0)
        with pytest.raises(ApiProblem) as queued:
            await pool.run(started.append, "queued")
        assert queued.value.status == 503 and queued.value.code == "solver_timeout"
        with pytest.raises(ApiProblem):
            await first  # the running call outlived its limit too
        release.set()
        assert await pool.run(lambda: "next") == "next"  # the thread serves again

    try:
        asyncio.run(main())
    finally:
        release.set()
        pool.shutdown()
    assert started == ["busy"]


def test_shutdown_cancels_queued_calls_and_a_new_use_restarts_the_threads() -> None:
    pool = SolverPool(1, 30.0)
    release = threading.Event()
    running = threading.Event()

    def busy() -> str:
        running.set()
        release.wait(10.0)
        return "finished"

    async def main() -> None:
        first = asyncio.ensure_future(pool.run(busy))
        queued = asyncio.ensure_future(pool.run(lambda: "never"))
        await asyncio.sleep(0)
        assert await asyncio.to_thread(running.wait, 10.0)
        pool.shutdown()
        release.set()
        assert await first == "finished"  # the running call finishes in the background
        with pytest.raises(asyncio.CancelledError):
            await queued
        assert await pool.run(lambda: "again") == "again"

    try:
        asyncio.run(main())
    finally:
        release.set()
        pool.shutdown()


def test_warm_runs_once_in_every_thread() -> None:
    pool = SolverPool(3, 30.0)
    names: list[str] = []
    lock = threading.Lock()

    def record() -> None:
        with lock:
            names.append(threading.current_thread().name)

    try:
        pool.warm(record, timeout_s=10.0)
    finally:
        pool.shutdown()
    assert len(names) == 3 and len(set(names)) == 3
