"""Service settings (pydantic-settings): every field is overridable by an ``FFPLAN_``-prefixed variable."""

from __future__ import annotations

import os
from typing import Literal

from pydantic import Field
from pydantic_settings import BaseSettings, SettingsConfigDict

from solver import SolverSettings

__all__ = ["Settings"]


def _default_threads() -> int:
    return max(1, min(8, os.cpu_count() or 2))


def _default_workers() -> int:
    """One process per core (up to 4): a process serves one solve at a time under the GIL."""
    return max(1, min(4, os.cpu_count() or 1))


class Settings(BaseSettings):
    """Where the service listens and how hard it works; e.g. ``FFPLAN_PORT=9000``."""

    model_config = SettingsConfigDict(env_prefix="FFPLAN_", extra="ignore", frozen=True)

    host: str = Field(default="127.0.0.1", description="Interface to listen on.")
    port: int = Field(default=8000, ge=0, le=65535, description="TCP port to listen on (0: any free port).")
    max_body_bytes: int = Field(
        default=1_048_576, ge=1, description="Largest accepted request body [bytes]; larger ones get 413."
    )
    solver_time_limit_s: float = Field(
        default=2.0, gt=0.0, le=600.0, description="CPU time limit of each numerical (IPOPT) solve [s]."
    )
    request_timeout_s: float = Field(
        default=60.0,
        gt=0.0,
        le=3600.0,
        description="Wall-clock limit of one solve request, queueing included [s]; "
        "beyond it: 503 solver_timeout.",
    )
    workers: int = Field(
        default_factory=_default_workers,
        ge=1,
        le=32,
        description="uvicorn worker processes (python -m app; default: one per core, up to 4); each has "
        "its own threads.",
    )
    threads: int = Field(
        default_factory=_default_threads, ge=1, le=64, description="Worker threads for solves."
    )
    warmup: bool = Field(default=True, description="Solve a small request in each worker thread at startup.")
    switch_interval_s: float = Field(
        default=0.0005,
        gt=0.0,
        le=0.1,
        description="Python's thread switch interval [s] (sys.setswitchinterval): shorter hands a finished "
        "solve back to the event loop sooner (the default 5 ms adds up to milliseconds per request).",
    )
    log_level: Literal["critical", "error", "warning", "info", "debug"] = Field(
        default="info", description="uvicorn's log level."
    )

    def solver_settings(self, deadline: float | None = None) -> SolverSettings:
        """The solver options these settings imply: the CPU time limit of each solve and, for a request,
        its ``deadline`` (a ``time.monotonic()`` instant bounding all of its work)."""
        return SolverSettings(max_cpu_time=self.solver_time_limit_s, deadline=deadline)
