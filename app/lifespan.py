"""Start-up and shut-down of the application: warm the solver threads, then stop them."""

from __future__ import annotations

import sys
from collections.abc import AsyncIterator
from contextlib import asynccontextmanager

from fastapi import FastAPI

from app import mapping
from app.pool import SolverPool
from app.settings import Settings
from schemas import FeasibilityRequest, PlanRequest
from schemas.examples import FEASIBILITY_EXAMPLES, PLAN_EXAMPLES

__all__ = ["lifespan", "warm_up"]


def warm_up(settings: Settings) -> None:
    """Solve example A once (feasibility and plan): builds this thread's LPs and the cached NLP."""
    solver_settings = settings.solver_settings()
    mapping.feasibility(
        FeasibilityRequest.model_validate(FEASIBILITY_EXAMPLES["A"]["value"]), solver_settings
    )
    mapping.plan(PlanRequest.model_validate(PLAN_EXAMPLES["A_min_peak_torque"]["value"]), solver_settings)


@asynccontextmanager
async def lifespan(app: FastAPI) -> AsyncIterator[None]:
    """Set the thread switch interval, warm every worker thread (when the settings say so) before
    serving; stop the pool afterwards."""
    settings: Settings = app.state.settings
    pool: SolverPool = app.state.pool
    sys.setswitchinterval(settings.switch_interval_s)
    if settings.warmup:
        pool.warm(lambda: warm_up(settings))
    try:
        yield
    finally:
        pool.shutdown()
