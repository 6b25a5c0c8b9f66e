"""The worker threads that run solves, so that the event loop keeps answering (``/healthz``) meanwhile.

A fixed set of threads keeps the solver's per-thread caches (the feasibility LPs) warm; a wall-clock
limit per request turns a solve that takes too long into 503 ``solver_timeout``. Work whose answer
nobody will read stops: a call still queued at its deadline (or whose request was cancelled) does not
start, and the stages of a request check its deadline (:func:`check_deadline`, with
``SolverSettings.deadline``).

The threads take calls from one queue and hand each answer straight to the waiting request's asyncio
future (``loop.call_soon_threadsafe``): no ``concurrent.futures`` future, its locks and its callback
chain in between (``ThreadPoolExecutor`` with ``asyncio.wrap_future`` cost about 0.06 ms more per
request, measured in process).
"""

from __future__ import annotations

import asyncio
import logging
import queue
import threading
import time
from collections.abc import Callable
from typing import Any, ParamSpec, TypeVar

from app.errors import ApiProblem
from solver import SolverSettings

__all__ = ["SolverPool", "check_deadline", "past_deadline"]

P = ParamSpec("P")
T = TypeVar("T")

logger = logging.getLogger("ffplan.app")


class Job:
    """What a worker thread runs: a call that delivers its own answer, or is dropped unstarted."""

    def __init__(self, run: Callable[[], None], drop: Callable[[], None]) -> None:
        self.run = run
        self.drop = drop


def past_deadline(what: str) -> ApiProblem:
    """The 503 answer to a request whose time limit passed before ``what``."""
    return ApiProblem(503, "solver_timeout", f"the request's time limit passed before {what}")


def check_deadline(settings: SolverSettings | None, before: str) -> None:
    """Raise the 503 :func:`past_deadline` problem when the request's deadline has passed."""
    deadline = settings.deadline if settings is not None else None
    if deadline is not None and time.monotonic() > deadline:
        raise past_deadline(before)


def _settle(future: asyncio.Future[Any], value: object, error: BaseException | None) -> None:
    """Give ``future`` its answer, unless it is already done (cancelled: its request timed out)."""
    if future.done():
        return
    if error is not None:
        future.set_exception(error)
    else:
        future.set_result(value)


def _serve(jobs: queue.SimpleQueue[Job | None]) -> None:
    """A worker thread: run the queued jobs until the ``None`` that stops it."""
    while (job := jobs.get()) is not None:
        job.run()
        del job  # drop the finished call's arguments and answer before waiting for the next


class SolverPool:
    """``threads`` worker threads; :meth:`run` awaits a call in one of them within ``timeout_s``."""

    def __init__(self, threads: int, timeout_s: float) -> None:
        self.threads = threads
        self.timeout_s = timeout_s
        self._jobs: queue.SimpleQueue[Job | None] | None = None
        self._lock = threading.Lock()

    def _queue(self) -> queue.SimpleQueue[Job | None]:
        """The queue of the worker threads, started on first use (and again after :meth:`shutdown`)."""
        with self._lock:
            if self._jobs is None:
                self._jobs = queue.SimpleQueue()
                for i in range(self.threads):
                    threading.Thread(
                        target=_serve, args=(self._jobs,), name=f"ffplan-solve_{i}", daemon=True
                    ).start()
            return self._jobs

    def shutdown(self) -> None:
        """Stop the threads; queued calls are dropped (their requests cancelled), running ones finish
        in the background."""
        with self._lock:
            jobs, self._jobs = self._jobs, None
        if jobs is None:
            return
        while True:  # the threads stop at the first None they see, after the calls they are running
            try:
                job = jobs.get_nowait()
            except queue.Empty:
                break
            if job is not None:
                job.drop()
        for _ in range(self.threads):
            jobs.put(None)

    async def run(self, fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> T:
        """``fn(*args, **kwargs)`` in a worker thread; 503 ``solver_timeout`` past the wall-clock limit
        (and a call that waited in the queue until then does not start)."""
        loop = asyncio.get_running_loop()
        future: asyncio.Future[T] = loop.create_future()
        deadline = time.monotonic() + self.timeout_s

        def job() -> None:
            """The call, unless nobody waits for its answer any more; its answer goes to ``future``."""
            if future.cancelled():
                return
            value: object = None
            error: BaseException | None = None
            try:
                if time.monotonic() > deadline:
                    raise past_deadline("its solve started")
                value = fn(*args, **kwargs)
            except BaseException as exc:  # every failure is the request's answer, raised in the loop
                error = exc
            try:
                loop.call_soon_threadsafe(_settle, future, value, error)
            except RuntimeError:  # the loop has closed: nobody is waiting
                pass

        def drop() -> None:
            """Cancel the request of a call dropped unstarted by :meth:`shutdown`."""
            try:
                loop.call_soon_threadsafe(future.cancel)
            except RuntimeError:  # the loop has closed
                pass

        self._queue().put(Job(job, drop))
        try:
            async with asyncio.timeout(self.timeout_s):  # no extra task, unlike asyncio.wait_for
                return await future
        except TimeoutError:
            raise ApiProblem(
                503,
                "solver_timeout",
                f"the request was not solved within the service's limit of {self.timeout_s:g} s",
            ) from None

    def warm(self, fn: Callable[[], object], timeout_s: float = 120.0) -> None:
        """Call ``fn`` once in every worker thread (building the per-thread caches); failures are logged."""
        barrier = threading.Barrier(self.threads, timeout=timeout_s)
        done = threading.Semaphore(0)

        def job() -> None:
            """Wait until every thread holds a job (so each runs one), then warm this one."""
            try:
                try:
                    barrier.wait()
                except threading.BrokenBarrierError:
                    pass
                fn()
            except Exception:
                logger.warning("warm-up solve failed", exc_info=True)
            finally:
                done.release()

        jobs = self._queue()
        for _ in range(self.threads):
            jobs.put(Job(job, done.release))
        for _ in range(self.threads):
            if not done.acquire(timeout=timeout_s):
                logger.warning("warm-up solve did not finish within %g s", timeout_s)
                return
