"""The FastAPI application: create_app() wires routers, settings and static files."""

from __future__ import annotations

from fastapi import FastAPI

from app.web.settings import Settings


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or Settings()
    app = FastAPI(title="termscope", version="0.1.0",
                  description="Robot-arm dynamics after Bejczy & Paul (1981).")
    app.state.settings = settings

    @app.get("/api/health")
    def health() -> dict[str, str]:
        return {"status": "ok"}

    return app
