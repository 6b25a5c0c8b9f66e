"""``python -m app``: serve ``app.main:app`` with uvicorn on the host and port of the settings."""

from __future__ import annotations

import uvicorn

from app.settings import Settings


def main() -> None:
    """Run the service until interrupted (``FFPLAN_HOST``, ``FFPLAN_PORT``, ... override the defaults)."""
    settings = Settings()
    uvicorn.run(
        "app.main:app",
        host=settings.host,
        port=settings.port,
        log_level=settings.log_level,
        workers=settings.workers,
        server_header=False,
    )


if __name__ == "__main__":
    main()
