"""GET /healthz."""

from __future__ import annotations

from fastapi import APIRouter

from app.version import VERSION
from schemas import Health

__all__ = ["router"]

router = APIRouter(tags=["health"])


@router.get("/healthz", operation_id="health", summary="Liveness", response_model=Health)
async def health() -> Health:
    """Answers at once from the event loop, also while solves run in the worker threads."""
    return Health(status="ok", version=VERSION)
