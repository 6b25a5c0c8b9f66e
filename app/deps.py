"""Typed FastAPI dependencies: the settings and the solver pool of the running application.

They are ``async`` although they never await: FastAPI runs a plain ``def`` dependency in its thread
pool, a thread hop (hundreds of microseconds) per dependency and request.
"""

from __future__ import annotations

import time
from typing import Annotated

from fastapi import Depends, Request

from app.pool import SolverPool
from app.settings import Settings
from solver import SolverSettings

__all__ = [
    "PoolDep",
    "SettingsDep",
    "SolverSettingsDep",
    "get_pool",
    "get_settings",
    "get_solver_settings",
    "solve_context",
]


async def get_settings(request: Request) -> Settings:
    """The settings the application was created with."""
    settings: Settings = request.app.state.settings
    return settings


async def get_pool(request: Request) -> SolverPool:
    """The application's solver thread pool."""
    pool: SolverPool = request.app.state.pool
    return pool


async def get_solver_settings(settings: Annotated[Settings, Depends(get_settings)]) -> SolverSettings:
    """The solver options implied by the settings, with this request's deadline: its arrival plus
    ``request_timeout_s``; every stage of its work checks it."""
    return settings.solver_settings(deadline=time.monotonic() + settings.request_timeout_s)


SettingsDep = Annotated[Settings, Depends(get_settings)]
PoolDep = Annotated[SolverPool, Depends(get_pool)]
SolverSettingsDep = Annotated[SolverSettings, Depends(get_solver_settings)]


def solve_context(request: Request) -> tuple[SolverPool, SolverSettings]:
    """The pool and this request's solver settings (with its deadline), for the solving routes.

    A plain call rather than dependencies: FastAPI's dependency resolution costs about 0.1 ms per
    request, a tenth of the HTTP overhead this service aims at.
    """
    state = request.app.state
    settings: Settings = state.settings
    pool: SolverPool = state.pool
    return pool, settings.solver_settings(deadline=time.monotonic() + settings.request_timeout_s)
