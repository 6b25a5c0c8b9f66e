"""The worker threads that run solves, so that the event loop keeps answering (``/healthz``) meanwhile.

A fixed set of threads keeps the solver's per-thread caches (the feasibility LPs) warm; a wall-clock
limit per request turns a solve that takes too long into 503 ``solver_timeout``.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import ParamSpec, TypeVar

from app.errors import ApiProblem

__all__ = ["SolverPool"]

P = ParamSpec("P")
T = TypeVar("T")

logger = logging.getLogger("ffplan.app")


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
        """``fn(*args, **kwargs)`` in a worker thread; 503 ``solver_timeout`` past the wall-clock limit."""
        future = self.executor().submit(fn, *args, **kwargs)
        try:
            return await asyncio.wait_for(asyncio.wrap_future(future), self.timeout_s)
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
