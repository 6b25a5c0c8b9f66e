"""The ASGI application ``app.main:app``: assembled from the settings, the routers and the handlers."""

from __future__ import annotations

from fastapi import FastAPI

from app.errors import install_handlers
from app.lifespan import lifespan
from app.middleware import BodySizeLimitMiddleware, UnexpectedErrorMiddleware
from app.openapi import install_openapi
from app.pool import SolverPool
from app.routes import feasibility, figures, health, page, plan, systems
from app.settings import Settings
from app.version import VERSION

__all__ = ["app", "create_app"]

DESCRIPTION = """\
Smooth motion planning for a planar free-floating space robot (a base and a two-link arm) using the
arm's motors only. Angles are in degrees, lengths in metres, times in seconds, torques in N m: every
field carries its unit in its name. Errors are RFC 9457 problem details (`application/problem+json`)
with a machine-readable `code`.
"""


def create_app(settings: Settings | None = None) -> FastAPI:
    """A new application configured by ``settings`` (default: from the environment, ``FFPLAN_*``)."""
    settings = settings if settings is not None else Settings()
    app = FastAPI(
        title="ffplan",
        version=VERSION,
        summary="Motion planning for free-floating space robots",
        description=DESCRIPTION,
        lifespan=lifespan,
        docs_url="/docs",
        redoc_url=None,
        openapi_url="/openapi.json",
    )
    app.state.settings = settings
    app.state.pool = SolverPool(settings.threads, settings.request_timeout_s)
    install_handlers(app)
    for module in (plan, figures, feasibility, systems, health, page):
        app.include_router(module.router)
    app.add_middleware(BodySizeLimitMiddleware, max_body_bytes=settings.max_body_bytes)
    app.add_middleware(UnexpectedErrorMiddleware)  # outermost of ours: answers what escapes the rest
    install_openapi(app)
    return app


app = create_app()
