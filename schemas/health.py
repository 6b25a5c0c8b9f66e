"""GET /healthz: liveness."""

from __future__ import annotations

from typing import Literal

from pydantic import Field

from schemas._base import ResponseModel

__all__ = ["Health"]


class Health(ResponseModel):
    """The service is up and its event loop answers."""

    status: Literal["ok"] = Field(description='Always "ok".')
    version: str = Field(description="The service version.")
