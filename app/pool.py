"""The worker threads that run solves, so that the event loop keeps answering (``/healthz``) meanwhile.

A fixed set of threads keeps the solver's per-thread caches (the feasibility LPs) warm; a wall-clock
limit per request turns a solve that takes too long into 503 ``solver_timeout``. Work whose answer
nobody will read stops: a call still queued at its deadline does not start, and the stages of a
request check its deadline (:func:`check_deadline`, with ``SolverSettings.deadline``).
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import ParamSpec, TypeVar

from app.errors import ApiProblem
from solver import SolverSettings

__all__ = ["SolverPool", "check_deadline", "past_deadline"]

P = ParamSpec("P")
T = TypeVar("T")

logger = logging.getLogger("ffplan.app")


def past_deadline(what: str) -> ApiProblem:
    """The 503 answer to a request whose time limit passed before ``what``."""
    return ApiProblem(503, "solver_timeout", f"the request's time limit passed before {what}")


def check_deadline(settings: SolverSettings | None, before: str) -> None:
    """Raise the 503 :func:`past_deadline` problem when the request's deadline has passed."""
    deadline = settings.deadline if settings is not None else None
    if deadline is not None and time.monotonic() > deadline:
        raise past_deadline(before)


class SolverPool:
    """``threads`` worker threads; :meth:`run` awaits a call in one of them within ``timeout_s``."""

    def __init__(self, threads: int, timeout_s: float) -> None:
        self.threads = threads
        self.timeout_s = timeout_s
        self._executor: ThreadPoolExecutor | None = None
        self._lock = threading.Lock()

    def executor(self) -> ThreadPoolExecutor:
        """The executor, started on first use (and again after :meth:`shutdown`)."""
        with self._lock:
            if self._executor is None:
                self._executor = ThreadPoolExecutor(
                    max_workers=self.threads, thread_name_prefix="ffplan-solve"
                )
            return self._executor

    def shutdown(self) -> None:
        """Stop the threads; queued calls are cancelled, running ones finish in the background."""
        with self._lock:
            executor, self._executor = self._executor, None
        if executor is not None:
            executor.shutdown(wait=False, cancel_futures=True)

    async def run(self, fn: Callable[P, T], *args: P.args, **kwargs: P.kwargs) -> T:
        """``fn(*args, **kwargs)`` in a worker thread; 503 ``solver_timeout`` past the wall-clock limit
        (and a call that waited in the queue until then does not start)."""
        deadline = time.monotonic() + self.timeout_s

        def task() -> T:
            """The call, unless nobody waits for its answer any more."""
            if time.monotonic() > deadline:
                raise past_deadline("its solve started")
            return fn(*args, **kwargs)

        future = self.executor().submit(task)
        try:
            async with asyncio.timeout(self.timeout_s):  # no extra task, unlike asyncio.wait_for
                return await asyncio.wrap_future(future)
        except TimeoutError:
            future.cancel()
            raise ApiProblem(
                503,
                "solver_timeout",
                f"the request was not solved within the service's limit of {self.timeout_s:g} s",
            ) from None

    def warm(self, fn: Callable[[], object], timeout_s: float = 120.0) -> None:
        """Call ``fn`` once in every worker thread (building the per-thread caches); failures are logged."""
        barrier = threading.Barrier(self.threads, timeout=timeout_s)

        def task() -> None:
            """Wait until every thread holds a task (so each runs one), then warm this one."""
            try:
                barrier.wait()
            except threading.BrokenBarrierError:
                pass
            fn()

        futures = [self.executor().submit(task) for _ in range(self.threads)]
        for f in futures:
            try:
                f.result(timeout=timeout_s)
            except Exception:
                logger.warning("warm-up solve failed", exc_info=True)
