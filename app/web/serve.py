"""`termscope serve`: uvicorn with the FastAPI app (settings from the environment)."""

from __future__ import annotations

import uvicorn

from app.web.main import create_app
from app.web.settings import Settings


def serve(host: str | None = None, port: int | None = None) -> None:
    settings = Settings()
    uvicorn.run(create_app(settings), host=host or settings.host,
                port=settings.port if port is None else port,
                limit_concurrency=None, timeout_keep_alive=5)
